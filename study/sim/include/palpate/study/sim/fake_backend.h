#pragma once

// A deterministic stand-in for the real trial backend, for tests, dry runs of a study file and
// crash drills (`palpate study run --backend fake`). It produces plausible data of the right
// shapes, NOT the paper's method:
//   capture  the object's mesh sampled (seeded), placed in the trial's pose, points facing a
//            camera above the front of the table kept, 1 mm noise; or a file capture as is;
//   pool     `pool_size` grasps around seeded surface points (approach against the normal,
//            tilted up to 30 degrees, random closing direction, width 10-50 mm, random scores);
//   select   the 3 pool grasps nearest to each of 1-3 seeded "salient" points (n_a 3-9);
//   probe    a seeded Gaussian pressure blob with a position-dependent ripple on each pad, faults
//            with probability `fault_rate`;
//   compare  nearest reference grasp by origin distance; geodesic and jaw-symmetric angles;
//            phi is reported as the geodesic angle (stand-in; core's eq. 3 comes with the real
//            backend), cosine of the two probes' concatenated pressure images (stand-in for VFH),
//            entropy = log2(1 + taxels above 1 kPa) averaged over the pads (stand-in for GLCM).
// Settings from the study's backend_params: fake_latency_ms (sleep per step and probe, >= 0),
// fake_fault_rate ([0, 1]), fake_pool_size (>= 10), fake_cloud_points (>= 100).

#include <map>
#include <memory>
#include <string>

#include "palpate/study/backend_registry.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

struct FakeBackendParams {
  double latency_ms = 0.0;   // sleep per step / probe (ms), >= 0, so crash drills hit every step
  double fault_rate = 0.05;  // probability that a probe faults, [0, 1]
  int pool_size = 240;       // grasps per pool, >= 10 (the paper's pools have > 200)
  int cloud_points = 3000;   // mesh samples before visibility culling, >= 100
};
// The fake_* keys of backend_params with their ranges, as the backend registry declares them.
const std::vector<BackendParamSpec>& fakeBackendParamSpecs();
// Reads the fake_* keys of a study's backend_params; throws palpate::Error on bad values.
FakeBackendParams fakeBackendParams(const nlohmann::json& backend_params);

class FakeTrialBackend : public TrialBackend {
 public:
  explicit FakeTrialBackend(const FakeBackendParams& params = {});
  std::string name() const override { return "fake"; }
  nlohmann::json provenance() const override;
  CaptureResult capture(const CaptureRequest& request) override;
  GraspPool computePool(const CaptureResult& capture, std::uint64_t seed) override;
  AlgorithmSelection selectAlgorithm(const CaptureResult& capture, const GraspPool& pool) override;
  ProbeResult probe(const CaptureResult& capture, const Grasp& grasp, std::uint64_t seed) override;
  std::vector<MatchMetrics> compare(const std::vector<Grasp>& reference,
                                    const std::vector<ProbeResult>& reference_probes,
                                    const std::vector<Grasp>& compared,
                                    const std::vector<ProbeResult>& compared_probes) override;

 private:
  void sleep() const;
  FakeBackendParams params_;
  std::map<std::string, std::shared_ptr<const Mesh>> meshes_;
};

}  // namespace palpate::study

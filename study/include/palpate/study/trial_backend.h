#pragma once

// What the protocol engine needs from perception, grasping, the robot and the metrics, as one
// small interface (docs/architecture.md "Data flow of one trial"). The real implementation is a thin adapter
// over core (prepareScene, computeSaliency, tactilePoses, generateGraspPool, selectTactileGrasps,
// computeTrialMetrics, compareTactile) and hardware (camera, arm, gripper, pads, probe); the fake
// one (fake_backend.h) produces plausible synthetic data for tests and dry runs.
//
// Every call must be deterministic for the same inputs (and seed): after a crash the engine redoes
// the step that was not committed and expects the same answer, so that a resumed study equals an
// uninterrupted one. A failing device is not an exception: probe() reports a fault in its result.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/tactile_data.h"
#include "palpate/core/types.h"
#include "palpate/study/study_definition.h"

namespace palpate::study {

struct CaptureRequest {
  const ObjectSpec* object = nullptr;        // what is on the table
  int object_index = 0;                      // into StudyDefinition::objects
  int trial_index = 0;                       // 0-based
  Pose base_from_object = Pose::Identity();  // where it was placed (objectPose())
  std::uint64_t seed = 0;                    // capture noise / simulator seed
  int attempt = 0;                           // 0, then 1, 2, ... after "redo capture"
  // A folder of the store for this attempt's raw files (a real camera's capture.pcd and
  // camera.json); the backend creates it if it writes any. "" = keep none.
  std::string record_dir;
};

struct CaptureResult {
  CloudPtr cloud;  // the object of interest, base frame, Z up (after prepareScene), normals if any
  // Per point of `cloud`, its cell in the camera's depth grid (gridCells of the object's indices
  // into an organized capture); empty when the capture was not organized. The view draws the
  // object as a surface over it (docs/architecture.md "The object's depth grid").
  CloudGrid grid;
  Pose base_from_camera = Pose::Identity();
  std::string source;  // human-readable: "sim:025_mug.ply", "file:...", "camera"
};

// The algorithm's picks (paper III-C): pool grasp ids and, per id, why (tactile pose ids and phi),
// as JSON for provenance. n_a = grasp_ids.size().
struct AlgorithmSelection {
  std::vector<int> grasp_ids;
  nlohmann::json details = nlohmann::json::object();
};

// One executed grasp: core's probe model (palpate/core/tactile_data.h), the same record the
// hardware fills and the metrics read. `ok` false: the device faulted, `fault` says why and
// `fault_step` where; the pads are then no tactile data.
using ProbeResult = ProbeObservation;

// One grasp of a compared set matched to its nearest reference grasp (paper IV, Table I, Fig. 7).
// Missing values (a faulted probe, a pad that touched nothing) are NaN with a reason.
struct MatchMetrics {
  int grasp_id = -1;            // the compared grasp (algorithm / control / other participant)
  int reference_grasp_id = -1;  // its nearest reference (human) grasp
  double position_error_m = 0.0;
  double orientation_error_phi = 0.0;  // eq. 3 (rad)
  double orientation_error_geodesic_rad = 0.0;
  double orientation_error_jaw_symmetric_rad = 0.0;
  double cosine_similarity = 0.0;       // eq. 4 of the two probes' VFH descriptors
  double entropy_bits = 0.0;            // eq. 5-6, the compared grasp's probe (mean of its pads)
  double reference_entropy_bits = 0.0;  // the reference grasp's probe
  std::string missing_reason;
};

// One trial's execution step: the grasps still to probe, in order (the subject's picks first,
// then each condition's; a grasp in several sets once), with what a runner needs to know.
struct ExecutionRequest {
  std::string study_id;  // the store's id (SessionStore::studyId)
  std::int64_t trial_id = 0;
  std::string participant, object;
  int trial_index = 0;                     // 0-based
  const CaptureResult* capture = nullptr;  // the trial's capture
  struct Item {
    Grasp grasp;
    std::uint64_t seed = 0;               // the probe's seed (trial seed and grasp id)
    std::vector<std::string> conditions;  // "human" and the conditions whose set has it
    bool done = false;                    // already probed (in the store)
  };
  std::vector<Item> items;   // every grasp of the trial, in execution order
  std::string exchange_dir;  // a folder of the store for this trial's files (created)
};

class TrialBackend {
 public:
  virtual ~TrialBackend() = default;

  // "fake", "sim", "real": stored with every session.
  virtual std::string name() const = 0;
  // Free-form description of the backend's configuration, stored for provenance.
  virtual nlohmann::json provenance() const { return nlohmann::json::object(); }

  // Places the object (simulator) or asks the experimenter to (real robot), captures, segments.
  // Throws palpate::Error when no object is found (the engine records it; redo the capture).
  virtual CaptureResult capture(const CaptureRequest& request) = 0;

  // The grasp pool on the captured object, ids unique. `seed` is the trial's pool seed.
  virtual GraspPool computePool(const CaptureResult& capture, std::uint64_t seed) = 0;

  // The algorithm's set: saliency -> tactile poses -> selection on the pool.
  virtual AlgorithmSelection selectAlgorithm(const CaptureResult& capture,
                                             const GraspPool& pool) = 0;

  // Executes one grasp (approach, close, squeeze, release, retreat) and records the pads.
  // `seed` is derived from the trial seed and the grasp id.
  virtual ProbeResult probe(const CaptureResult& capture, const Grasp& grasp,
                            std::uint64_t seed) = 0;

  // The execution step: probes the items not done, in order, handing each result to `commit`
  // (which stores it) as soon as it is there. Returns false when `stop` was set before the end.
  // The default calls probe() item by item; a backend whose arm is driven from outside (the
  // external backend) overrides it to hand the whole plan over at once.
  virtual bool execute(const ExecutionRequest& request,
                       const std::function<void(const ProbeResult&)>& commit,
                       const std::atomic<bool>* stop) {
    for (const auto& item : request.items) {
      if (item.done) continue;
      if (stop && stop->load()) return false;
      ProbeResult r = probe(*request.capture, item.grasp, item.seed);
      r.grasp_id = item.grasp.id;
      commit(r);
    }
    return true;
  }

  // Matches every grasp of `compared` to its nearest `reference` grasp (by origin distance, ties
  // by phi) and compares their probes (given by grasp id; a grasp may have a faulted probe).
  // The real backend calls core's computeTrialMetrics + compareTactile.
  virtual std::vector<MatchMetrics> compare(const std::vector<Grasp>& reference,
                                            const std::vector<ProbeResult>& reference_probes,
                                            const std::vector<Grasp>& compared,
                                            const std::vector<ProbeResult>& compared_probes) = 0;
};

}  // namespace palpate::study

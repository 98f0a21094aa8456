#pragma once

// The "sim" trial backend: the real pipeline of core (prepareScene, computeSaliency,
// tactilePoses, generateGraspPool with Gen3 reachability, selectTactileGrasps,
// computeTrialMetrics, compareTactile) on the simulated robot of hardware (the wrist depth camera
// ray-casting the object's mesh on the table, Gen3 + Hand-E + two tactile pads executing the
// probe). Only the devices are simulated; every number the study reports is computed by the same
// code a real run uses.
//
// Frames: the study's base frame is the robot base and the simulator's world (the table top is
// z = 0, centred on the base; study.pose_randomization.table_centre_m says where objects go).
// Deterministic: the same request (object, trial, seed, attempt) gives the same capture, pool,
// selection and probes, so a resumed study equals an uninterrupted one.
//
// Faults for drills and tests (backend_params, all optional):
//   sim_faults:            # explicit faults
//     - {object: mug, trial: 1, kind: arm_abort, grasp_id: 3}   # probe faults; no grasp_id =
//                                                                # every probe of that trial
//     - {object: apple, trial: 2, kind: camera_empty}            # first capture attempt only
//   sim_fault_rate: 0.05   # each probe faults with this probability (by its seed) ...
//   sim_fault_kinds: [arm_abort, gripper_timeout]               # ... with a kind from this list
// Kinds: arm_abort, emergency_stop, pose_not_reached, outside_workspace, gripper_fault,
// gripper_timeout, tactile_dropout, tactile_saturation (the arrays stuck at full scale on every
// taxel after the tare; probes); camera_empty (capture).

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "palpate/core/hand_geometry.h"
#include "palpate/core/scene.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/mesh_bvh.h"
#include "palpate/hardware/sim/sim_camera.h"
#include "palpate/core/method_params.h"
#include "palpate/study/analysis_settings.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

enum class SimFaultKind {
  kArmAbort,
  kEmergencyStop,
  kPoseNotReached,
  kOutsideWorkspace,
  kGripperFault,
  kGripperTimeout,
  kTactileDropout,
  kTactileSaturation,
  kCameraEmpty,
};
const char* toString(SimFaultKind kind);
SimFaultKind simFaultKindFromString(const std::string& text);  // throws palpate::Error

struct SimFault {
  std::string object;  // ObjectSpec::name
  int trial = 1;       // 1-based, as the study's exports count trials
  SimFaultKind kind = SimFaultKind::kArmAbort;
  int grasp_id = -1;   // -1: every probe of that trial
};

struct SimBackendParams {
  MethodParams method;
  AnalysisSettings analysis;  // def.analysis: how compare measures the probes
  HandGeometry hand = robotiqHandE();
  ScenePrep scene;              // base_from_camera is set per capture
  hw::ProbeParams probe;
  double camera_distance = 0.35;  // m, horizontal offset of the camera from the object towards
                                  // the robot base
  double camera_height = 0.40;    // m above the table
  double table_length = 1.6, table_depth = 1.6;  // m, the table around the base
  std::vector<SimFault> faults;
  double fault_rate = 0.0;  // [0, 1]
  std::vector<SimFaultKind> fault_kinds{SimFaultKind::kArmAbort, SimFaultKind::kGripperTimeout,
                                        SimFaultKind::kTactileDropout};
};

// Method params from def.method, hand from def.hand_geometry, faults from def.backend_params.
// Throws palpate::Error naming the bad key.
SimBackendParams simBackendParams(const StudyDefinition& def);

class SimTrialBackend final : public TrialBackend {
 public:
  SimTrialBackend(const StudyDefinition& def, SimBackendParams params);

  std::string name() const override { return "sim"; }
  nlohmann::json provenance() const override;
  CaptureResult capture(const CaptureRequest& request) override;
  GraspPool computePool(const CaptureResult& capture, std::uint64_t seed) override;
  AlgorithmSelection selectAlgorithm(const CaptureResult& capture,
                                     const GraspPool& pool) override;
  ProbeResult probe(const CaptureResult& capture, const Grasp& grasp,
                    std::uint64_t seed) override;
  std::vector<MatchMetrics> compare(const std::vector<Grasp>& reference,
                                    const std::vector<ProbeResult>& reference_probes,
                                    const std::vector<Grasp>& compared,
                                    const std::vector<ProbeResult>& compared_probes) override;

  const SimBackendParams& params() const { return params_; }

  // What a capture's `source` encodes (object, trial, the object's pose in the base frame), so
  // that a probe after a restart finds the same object where it was captured.
  struct SourceInfo {
    int object_index = 0;
    int trial_index = 0;
    Pose base_from_object = Pose::Identity();
  };
  static std::string encodeSource(const std::string& mesh_name, const SourceInfo& info);
  static SourceInfo decodeSource(const std::string& source);  // throws palpate::Error

 private:
  std::shared_ptr<const hw::MeshBvh> mesh(int object_index);
  // The configured fault of this object and trial: the capture fault, or the probe fault for
  // that grasp (a fault without a grasp id hits every probe of the trial).
  const SimFault* faultFor(const SourceInfo& where, bool capture, int grasp_id = -1) const;

  StudyDefinition def_;
  SimBackendParams params_;
  std::mutex mutex_;
  std::map<int, std::shared_ptr<const hw::MeshBvh>> meshes_;
};

}  // namespace palpate::study

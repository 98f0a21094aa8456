#pragma once

// Palpate's files, read and written in one place (docs/architecture.md "File formats"). Every
// command and the GUI call these; nothing else parses or formats them. Coordinates are metres in
// the base frame; quaternions are [w, x, y, z]; JSON is written with two-space indent and a final
// newline. Readers throw palpate::Error naming the file, the entry and the remedy.
//
//   pool.json, pool.csv   grasp_pool_io.h (saveGraspPool / loadGraspPool)
//   tactile_poses.json    a list of {id, origin ("region" | "supervoxel"), source_label, position,
//                         quaternion_wxyz, approach, radius}
//   selection.json        {software_version, inputs, params, n_a, grasp_ids, selected
//                         [{id, chosen_by [{tactile_pose_id, rank, distance_m, phi_rad,
//                         geodesic_rad, jaw_symmetric_rad}]}], tactile_poses [{tactile_pose_id,
//                         radius_m, candidates, chosen_ids}], grasps (pool-style)}
//   grasp sets            a list of pool-style grasps, {"grasps": [...]} (pool.json,
//                         selection.json), or {"grasp_ids": [...]} looked up in a pool
//   summary.json          a run's summary: segment (sceneSummaryJson), saliency and batch
//                         (saliencyRunJson below) with the command's own inputs added
//   plan.json             the execution plan of a trial for an external runner
//                         (docs/external_runner.md)
//   probe files           one executed grasp, "palpate probe 1" (below): what an external runner
//                         writes, what `palpate probe` writes, what `compare --probes` and
//                         `study import-probes` read; the one probe-file layout
//   camera.json           camera_file.h (writeCameraFile / readCameraFile): the camera model

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/method_params.h"
#include "palpate/core/saliency.h"
#include "palpate/core/scene.h"
#include "palpate/core/selection.h"
#include "palpate/core/tactile_data.h"
#include "palpate/core/types.h"

namespace palpate {

// --- JSON files ---------------------------------------------------------------------------------
// Creates the folder (and its parents) when missing and checks that it takes a new file
// (safe_files.h checkWritableFolder); throws palpate::Error with the reason when it cannot.
void ensureDirectory(const std::string& dir);
// Pretty JSON (indent 2) and a newline, written atomically (safe_files.h writeTextAtomically):
// throws palpate::Error with the reason (disk full, permission) and leaves no partial file.
void writeJsonFile(const std::string& path, const nlohmann::json& value);
// The one JSON parser of Palpate's input files (docs/robustness.md "Mechanisms"): nesting past
// kJsonMaxDepth levels and a key given twice in one object are refused before any value is built,
// and no message holds the text's bytes.
inline constexpr int kJsonMaxDepth = 64;
struct JsonText {
  nlohmann::json value;  // null when `problem` is set
  // Why the text is refused, to follow a file's name: "is not valid JSON (parse error at line 3,
  // column 7: ...)", "is nested too deep: ...", "gives the key 'id' twice in one object ...".
  std::string problem;
  bool refused_shape = false;  // complete JSON refused for its depth or a repeated key
};
JsonText parseJsonText(const std::string& text);
// parseJsonText, throwing palpate::Error "WHAT file 'PATH' PROBLEM".
nlohmann::json parseJsonOrThrow(const std::string& text, const std::string& what,
                                const std::string& path);
// Reads a regular file of bounded size (safe_files.h readRegularFile) and parses it; throws
// palpate::Error naming the `what` file when it cannot be read or is not accepted JSON.
nlohmann::json readJsonFile(const std::string& path, const std::string& what);
// The value of a JSON integer in [lo, hi]; nullopt for anything else. A float (1e300), a value
// out of range (4294967297) or another type is never cast, so it cannot wrap onto a valid id.
std::optional<std::int64_t> jsonInteger(const nlohmann::json& j, std::int64_t lo, std::int64_t hi);

nlohmann::json vectorJson(const Eigen::Vector3d& v);
nlohmann::json vectorJson(const Eigen::Vector4d& v);
nlohmann::json matrixJson(const Pose& pose);                 // row-major 16 numbers
nlohmann::json quaternionJson(const Eigen::Quaterniond& q);  // [w, x, y, z]

// --- Tactile poses ------------------------------------------------------------------------------
nlohmann::json tactilePosesJson(const std::vector<TactilePose>& poses);
void saveTactilePoses(const std::string& path, const std::vector<TactilePose>& poses);
// Accepts the list, or it under "tactile_poses" or "poses". Each pose needs id, position,
// quaternion_wxyz (unit) and radius (m); origin is optional.
std::vector<TactilePose> loadTactilePoses(const std::string& path);

// --- Grasps and selections ----------------------------------------------------------------------
// One grasp, pool-style: id, position, quaternion_wxyz, approach, closing, axis, width, score,
// antipodal, reachable.
nlohmann::json graspJson(const Grasp& g);
// `pool` is the pool the selection was made on; `inputs` are recorded as given.
nlohmann::json selectionJson(const Selection& selection, const GraspPool& pool,
                             const SelectionParams& params, const nlohmann::json& inputs);
void saveSelection(const std::string& path, const Selection& selection, const GraspPool& pool,
                   const SelectionParams& params, const nlohmann::json& inputs);
// The "grasp_ids" of a selection.json.
std::vector<int> loadSelectionIds(const std::string& path);
// A grasp set (see above): frames and widths. `pool_path` ("" = none) resolves a file that lists
// only grasp_ids; `what` names the set in messages ("human grasp").
std::vector<Grasp> loadGraspSet(const std::string& path, const std::string& pool_path,
                                const std::string& what);

// --- Run summaries -----------------------------------------------------------------------------
// The scene of `palpate segment`: table plane and inliers, the points kept by each filter, the
// objects (index, points, centroid, extent and `object_files[i]`, the file written for object i,
// when given), the object of interest and the stage timings (ms).
nlohmann::json sceneSummaryJson(const Scene& scene, const std::vector<std::string>& object_files);
// The saliency map of one object with its tactile poses: points, regions (large / small, edge
// points, each region's points, area and flag), voxels, supervoxels, salient points, the number
// of tactile poses, the stage timings (ms; "poses" is the tactile poses' time and "total"
// includes it) and the saliency parameters ("params", saliencySummaryJson of method_params.h).
nlohmann::json saliencyRunJson(const SaliencyMap& map, std::size_t tactile_poses, double poses_ms,
                               const SaliencyParams& params);

// --- CSV ---------------------------------------------------------------------------------------
// One RFC 4180 field: control characters escaped (printableText of safe_files.h), then quoted
// (with doubled quotes) when it holds a comma, a quote or \n. Every CSV export writes through it.
std::string csvField(const std::string& text);

// --- Grasp-id lists -----------------------------------------------------------------------------
// One id ("12"); throws palpate::Error naming `what` when it is not a whole number.
int parseGraspId(const std::string& token, const std::string& what);
// "3,7,12" (commas and/or spaces). Throws palpate::Error naming `what` for a token that is not an
// id, and for a list with no id at all ("", ",,,").
std::vector<int> parseGraspIdList(const std::string& text, const std::string& what);

// --- The external runner's files (docs/external_runner.md) --------------------------------------
// Palpate writes plan.json (what to execute, in which order), the runner writes one probe file
// per grasp (what the pads measured). Reading validates everything and throws palpate::Error
// naming the file, the field and the remedy.
// Version 2 (docs/external_runner.md "Format versions"): the plan and every probe file carry the
// study's id, a probe file says its pressure unit ("kPa"), pressures above the pad's full scale
// are refused, probes_dir is absolute, and a fault can be at the "pre_grasp" step.
inline constexpr const char* kPlanFormat = "palpate plan 2";
inline constexpr const char* kProbeFormat = "palpate probe 2";
// The one pressure unit of probe files; any other is refused with its conversion to kPa named.
inline constexpr const char* kProbePressureUnit = "kPa";
// Pressures up to full scale (PadGeometry::max_pressure_kpa) times this are accepted (a sensor
// reads a little over its nominal range); anything above is not a reading of the pad.
inline constexpr double kPressureOverrangeFactor = 1.05;

struct PlannedGrasp {
  int order = 0;                                // execution order, 0-based
  int grasp_id = -1;                            // pool id; the probe file names it
  std::vector<std::string> conditions;          // "human", "algorithm", "random", "top_ranked"
  Pose base_from_grasp = Pose::Identity();      // grasp frame (x approach, y closing, z axis)
  Pose base_from_pre_grasp = Pose::Identity();  // backed off along -approach; approach from here
  Pose base_from_retreat = Pose::Identity();    // where to go after releasing
  double width_m = 0.0;                         // planned opening between the pads at the grasp (m)
  double open_width_m = 0.0;                    // opening for the approach (m)
  double squeeze_m = 0.0;                       // further closing after contact (m)
  double force_n = 0.0;                         // gripper force limit of the squeeze (N)
  std::uint64_t seed = 0;  // for simulated runners only; a real runner ignores it
};

struct ExecutionPlan {
  std::string study_id;   // the store's id (SessionStore::studyId): every probe file repeats it
  std::string trial_key;  // "T<id>": what every probe file repeats as trial_id
  std::int64_t trial = 0;
  std::string participant, object;
  int trial_index = 0;  // 0-based
  std::string capture_source;
  Pose base_from_camera = Pose::Identity();
  std::vector<PlannedGrasp> grasps;  // in execution order
  std::string probes_dir;            // where the runner writes its probe files (absolute)
  int frames = 10;                   // tactile frames to record per pad at the squeeze
};

// One recorded frame of one pad: rows x cols of PadGeometry (10 x 18), tared kPa.
struct PadFrame {
  double t_s = 0.0;  // seconds on the runner's clock
  Eigen::MatrixXd pressure_kpa = Eigen::MatrixXd::Zero(PadGeometry{}.rows, PadGeometry{}.cols);
};

// A probe file, the one file layout of an executed grasp (docs/external_runner.md "Probe
// files"): core's probe model (grasp_id, ok, fault, fault_step, width_m = the squeezed width), the
// frames each pad recorded, and optionally the device's own detail. The reader leaves
// observation.pads empty: a pad's observation (mean frame, contact points) is derived from its
// frames by hardware's tactile model (hw::observationOf in hardware/probe.h), the same for every
// writer.
struct ProbeFile {
  std::string path;      // where it was read from
  std::string study_id;  // the plan's study_id; "" for a probe run outside a study
  std::string trial_id;  // "T<id>" of the plan; "" for a probe run outside a study
  ProbeObservation observation;
  std::array<std::vector<PadFrame>, 2> frames;  // finger 0 and finger 1
  // "device": free-form detail of the writer (timings, poses, fault codes, image files), kept
  // verbatim and never read by Palpate; null when absent.
  nlohmann::json device;
};

// Writes plan.json atomically (a temporary file renamed). Throws palpate::Error on failure.
void writeExecutionPlan(const std::string& path, const ExecutionPlan& plan);
ExecutionPlan readExecutionPlan(const std::string& path);

// Writes the file atomically (a temporary file renamed). Throws palpate::Error on failure.
void writeProbeFile(const std::string& path, const ProbeFile& probe);
// Reads and validates one probe file (format, study and trial id, grasp id, outcome, fault step,
// width, pressure unit "kPa", both pads, 10 x 18 finite kPa frames, tared (>= -1 kPa) and at most
// kPressureOverrangeFactor x full scale, with timestamps that do not decrease). The trial id must
// be `expected_trial_id` and the study id `expected_study_id`; any is accepted when nullopt (a
// probe read outside a study: `palpate compare --probes`).
ProbeFile readProbeFile(const std::string& path,
                        const std::optional<std::string>& expected_trial_id,
                        const std::optional<std::string>& expected_study_id = std::nullopt);

// The probe files of one folder against a plan (readProbeFolder).
struct ProbeFolder {
  std::vector<ProbeFile> files;       // for planned grasps not already stored, in plan order
  std::vector<int> missing;           // planned grasps (not stored) without a file
  std::vector<int> already_stored;    // valid files of grasps in `stored`: not imported again
  std::vector<std::string> unparsed;  // *.json files that are not (yet) complete JSON
};

// Reads every *.json file of `dir` as a probe file of this trial: each must be valid, for a
// grasp of the plan or of `stored` (the trial's grasps whose probes are in the store), each grasp
// at most once. A file that is not complete JSON goes to `unparsed` when `tolerate_unparsed`
// (a runner may be writing it), else it throws. Nothing is partial: one bad file throws
// palpate::Error naming it and the field. A missing folder is an empty one.
ProbeFolder readProbeFolder(const std::string& dir, const ExecutionPlan& plan,
                            const std::vector<int>& stored, bool tolerate_unparsed);

// The file name a runner should use for a grasp: "probe_<grasp_id>.json".
std::string probeFileName(int grasp_id);

}  // namespace palpate

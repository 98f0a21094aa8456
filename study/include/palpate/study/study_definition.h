#pragma once

// A study definition (docs/method.md "Study protocol", paper IV): the human-edited YAML file that
// says which objects are presented, how often, to whom, on which robot backend and with which
// method parameters. Loading validates everything before anything is written anywhere; a mistake
// throws palpate::Error naming the file, the line and the field.

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "palpate/core/types.h"

namespace palpate::study {

// The conditions a trial compares with the human subject's picks. Each picks exactly n_a grasps
// from the same pool, n_a being the size of the algorithm's set (paper III-C).
enum class Condition {
  kAlgorithm,  // the paper's tactile grasps (selection, through TrialBackend)
  kRandom,  // n_a grasps drawn uniformly without replacement from the pool (seeded): chance level
  kTopRanked,  // the n_a pool grasps of lowest ranking cost (what GPD alone would execute)
};
const char* toString(Condition condition);            // "algorithm" | "random" | "top_ranked"
Condition conditionFromString(const std::string& s);  // throws palpate::Error
const std::vector<Condition>& allConditions();

// What a study's subjects do (docs/method.md "Annotation task"): pick grasps (the paper's
// protocol) and/or paint where touching would tell them the most (annotation_task.h).
enum class Task { kGrasps, kAnnotation };
const char* toString(Task task);            // "grasps" | "annotation"
Task taskFromString(const std::string& s);  // throws palpate::Error

enum class Backend { kSim, kReal };
const char* toString(Backend backend);  // "sim" | "real"

enum class Counterbalance {
  kNone,                 // every participant sees the objects in file order
  kBalancedLatinSquare,  // Williams design: each object in each position and each ordered pair
                         // of neighbours equally often (exactly for even counts; with an odd count
                         // participants n..2n-1 get the mirrored rows)
};
const char* toString(Counterbalance c);  // "none" | "balanced_latin_square"

struct ObjectSpec {
  std::string name;          // unique, used in exports
  std::string abbreviation;  // Table I column header (paper: ap, box, kb, ...); defaults to name
  std::string mesh;          // absolute path of the model mesh (simulator), "" when none
  // Where the cloud comes from: "sim" (rendered from the mesh), "camera" (the real wrist camera)
  // or "file:PATH" (a recorded capture, PATH absolute after loading).
  std::string capture = "sim";
};

// Object placement before each trial (paper IV: "presented ... in a random pose configuration").
// The pose of (object, trial) depends on the study seed only, so every participant is shown the
// object in the same pose and their picks are comparable in the base frame.
struct PoseRandomization {
  Eigen::Vector3d table_centre_m{0.0, -0.45, 0.0};  // nominal object position, base frame (m)
  double x_range_m = 0.05;                          // uniform offset in [-x, +x] (m), >= 0
  double y_range_m = 0.05;                          // uniform offset in [-y, +y] (m), >= 0
  double yaw_range_deg = 180.0;  // uniform yaw about Z in [-yaw, +yaw] (degrees), [0, 180]
};

struct ParticipantSpec {
  std::string id;      // pseudonymous code only (letters, digits, '-', '_'; 1-32 chars)
  bool pilot = false;  // rehearsal data: excluded from analyses unless asked
  // "human" (picks in the GUI) or "scripted" (headless). A scripted participant is always
  // recorded as such, whatever runs it.
  std::string kind = "human";
  // scripted only: "policy", "annotate:RULE" (annotation trials, saliency_scores.h's rules) or an
  // absolute path to a pick file
  std::string script;
  // Explicit object order (names); empty = from the counterbalancing scheme.
  std::vector<std::string> object_order;
};

// Operational settings: how a run behaves, not what the study is. The `operation:` section of
// the study file is left out of the study's identity (definitionHash), so it may change after the
// store exists, and `study run/resume --wait-s/--poll-s` override it. Unset = the backend's own
// setting (backend_params.external) or default.
struct OperationSettings {
  std::optional<double> wait_s;  // external runner: how long a run waits for probe files (s)
  std::optional<double> poll_s;  // how often it looks (s)
};
// The problem with an operational setting's value ("" when fine): wait_s in [0, 86400], poll_s
// in (0, 60].
std::string operationSettingProblem(const std::string& key, double value);

struct StudyDefinition {
  std::string source_path;  // the YAML file, absolute
  std::string source_text;  // its bytes, stored in the session store for provenance
  int format = 1;           // `palpate_study:` key, the file format version
  std::string title;
  std::uint64_t seed = 1;
  bool pilot = false;  // the whole study is a rehearsal
  Backend backend = Backend::kSim;
  std::string hand_geometry;  // absolute path of the hand geometry file, "" = built-in Hand-E
  int trials_per_object = 2;  // paper: 2
  PoseRandomization pose;
  Counterbalance counterbalance = Counterbalance::kBalancedLatinSquare;
  std::vector<Condition> conditions{Condition::kAlgorithm, Condition::kRandom,
                                    Condition::kTopRanked};
  std::vector<ObjectSpec> objects;
  std::vector<ParticipantSpec> participants;
  // `tasks:`, in the order each participant does them; [grasps] when the file has no such key.
  std::vector<Task> tasks{Task::kGrasps};
  bool hasTask(Task task) const;
  // The method's parameters (saliency, poses, pool, selection), opaque here: passed to the backend
  // and stored verbatim for provenance. YAML mapping converted to JSON.
  nlohmann::json method = nlohmann::json::object();
  // How stored probes are measured (GLCM, descriptor; analysis_settings.h), as written; {} =
  // core's defaults. Validated when loaded.
  nlohmann::json analysis = nlohmann::json::object();
  // Backend-specific settings (e.g. the fake backend's latency), also stored.
  nlohmann::json backend_params = nlohmann::json::object();
  // The study file's line (1-based) of each top-level key of backend_params, for messages
  // (checkBackendParams of backend_registry.h).
  std::map<std::string, int> backend_params_lines;
  // The wrist camera a study captures from (camera_settings.h; docs/camera.md "In a study
  // file"), as written in the file (validated when loaded); {} when the study has none.
  nlohmann::json camera = nlohmann::json::object();
  OperationSettings operation;  // the `operation:` section (not part of the identity)
};

// Loads and validates a study file. Paths inside it are relative to the file's folder. Throws
// palpate::Error "FILE:LINE: field 'F': problem; remedy" for: YAML syntax, unknown keys, missing
// title/objects/participants, an unknown or duplicate object, trials_per_object < 1, a mesh or
// capture file that does not exist, a duplicate or non-pseudonymous participant id, an unknown
// condition, backend or counterbalancing scheme, a scripted participant without a script.
StudyDefinition loadStudyDefinition(const std::string& path);
// Same, from text (`path` is used for messages and to resolve relative paths).
StudyDefinition parseStudyDefinition(const std::string& text, const std::string& path);

// Object presentation order (indices into def.objects) for participant `index` (0-based).
std::vector<int> objectOrder(const StudyDefinition& def, int participant_index);

// Balanced Latin square row `row` for n items (Williams 1949): row 0 = 0, 1, n-1, 2, n-2, ...,
// row r = row 0 + r (mod n); for odd n, rows n..2n-1 are rows 0..n-1 reversed.
std::vector<int> balancedLatinSquareRow(int n, int row);

// Seeds: mixes the study seed with small integers (splitmix64), so every derived stream is
// independent and reproducible.
std::uint64_t deriveSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> parts);

// base_from_object of (object, trial): upright at table height, offset and yawed as configured.
Pose objectPose(const StudyDefinition& def, int object_index, int trial_index);

// A hash of the definition text (FNV-1a 64, hex), to detect that a study file changed after
// its store was created. The top-level `operation:` block (its line, the indented, blank and
// comment lines after it) is left out: operational settings do not change the study.
std::string definitionHash(const std::string& text);
// The text definitionHash hashes: `text` without its top-level `operation:` block.
std::string identityText(const std::string& text);

}  // namespace palpate::study

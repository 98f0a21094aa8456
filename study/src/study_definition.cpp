#include "palpate/study/study_definition.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "palpate/core/error.h"
#include "palpate/core/method_params.h"
#include "palpate/core/saliency_scores.h"
#include "palpate/study/analysis_settings.h"
#include "palpate/study/camera_settings.h"
#include "study_util.h"

namespace palpate::study {

const char* toString(Condition condition) {
  switch (condition) {
    case Condition::kAlgorithm:
      return "algorithm";
    case Condition::kRandom:
      return "random";
    case Condition::kTopRanked:
      return "top_ranked";
  }
  return "unknown";
}

const std::vector<Condition>& allConditions() {
  static const std::vector<Condition> all{Condition::kAlgorithm, Condition::kRandom,
                                          Condition::kTopRanked};
  return all;
}

Condition conditionFromString(const std::string& s) {
  for (Condition c : allConditions()) {
    if (s == toString(c)) return c;
  }
  throw Error("unknown condition '" + s + "': use algorithm, random or top_ranked");
}

const char* toString(Backend backend) { return backend == Backend::kSim ? "sim" : "real"; }

const char* toString(Counterbalance c) {
  return c == Counterbalance::kNone ? "none" : "balanced_latin_square";
}

const char* toString(Task task) { return task == Task::kGrasps ? "grasps" : "annotation"; }

Task taskFromString(const std::string& s) {
  if (s == "grasps") return Task::kGrasps;
  if (s == "annotation") return Task::kAnnotation;
  throw Error("unknown task '" + s + "': use grasps or annotation");
}

bool StudyDefinition::hasTask(Task task) const {
  return std::find(tasks.begin(), tasks.end(), task) != tasks.end();
}

namespace {

namespace fs = std::filesystem;

// Validation context: every message starts with "FILE:LINE: field 'NAME'".
class Checker {
 public:
  explicit Checker(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& problem) const {
    std::ostringstream os;
    os << path_;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": field '" << field << "': " << problem;
    throw Error(os.str());
  }

  // Rejects keys not in `allowed` (a typo must not silently fall back to a default).
  void onlyKeys(const YAML::Node& map, const std::string& where,
                std::initializer_list<const char*> allowed) const {
    for (const auto& kv : map) {
      const std::string key = keyName(kv.first, where);
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(kv.first, where.empty() ? key : where + "." + key,
             "unknown key; the keys allowed here are: " + list);
      }
    }
  }

  // A mapping key as text. YAML allows lists and mappings as keys ("? [a, b]"); converting one
  // to a string threw YAML::TypedBadConversion out of the loader (found by fuzzing).
  std::string keyName(const YAML::Node& key, const std::string& where) const {
    if (!key.IsScalar()) {
      fail(key, where.empty() ? "(top level)" : where,
           "a key must be a plain name, not a list or a mapping (a '?' complex key?)");
    }
    return key.Scalar();
  }

  template <typename T>
  T scalar(const YAML::Node& node, const std::string& field, const char* type_name) const {
    if (!node.IsScalar()) fail(node, field, std::string("expected ") + type_name);
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      fail(node, field, "'" + node.Scalar() + "' is not " + type_name);
    }
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    return scalar<std::string>(node, field, "a string");
  }

  // Resolves a path relative to the study file's folder and requires the file to exist.
  std::string existingFile(const YAML::Node& node, const std::string& field,
                           const std::string& what) const {
    const std::string value = text(node, field);
    fs::path p(value);
    if (p.is_relative()) p = fs::path(path_).parent_path() / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      fail(node, field,
           what + " '" + value + "' not found (looked for " + p.string() +
               "); paths are relative to the study file's folder");
    }
    return fs::absolute(p).string();
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Limits of a study file's YAML (docs/robustness.md): a study file is a few levels deep and its
// anchors are shorthands, so the tree a reader walks, aliases expanded, stays near the size of the
// text. An alias bomb (each level aliasing the previous one several times) would expand
// exponentially in every later walk, so the expanded size is bounded by the text's length.
constexpr int kMaxDepth = 32;
std::size_t expandedNodeLimit(const std::string& text) { return 4096 + 16 * text.size(); }

std::size_t firstInvalidUtf8(const std::string& text);

// Refuses a key or scalar value that is not UTF-8 once yaml-cpp has decoded it: the text was
// checked, but yaml-cpp can turn a NUL byte and its neighbour into a byte that is not UTF-8
// (found by fuzzing: "\x05\x00_" came out as "\x05\xa0"), and the definition is stored as JSON.
void checkDecodedUtf8(const Checker& c, const YAML::Node& scalar, const std::string& field) {
  if (firstInvalidUtf8(scalar.Scalar()) != std::string::npos) {
    c.fail(scalar, field.empty() ? "(top level)" : field,
           "a key or value is not UTF-8 text once read (a NUL or other control byte in the "
           "file?); remove the stray byte");
  }
}

// Walks the whole tree once, aliases expanded, before anything else reads it: refuses a tree
// deeper than kMaxDepth, larger than `limit` nodes, a mapping with a key given twice (YAML
// forbids it; yaml-cpp would silently use the first), or a key or value that is not UTF-8.
void checkTree(const Checker& c, const YAML::Node& node, const std::string& field, int depth,
               std::size_t& visited, std::size_t limit) {
  if (node.IsScalar()) checkDecodedUtf8(c, node, field);
  if (++visited > limit) {
    c.fail(node, field.empty() ? "(top level)" : field,
           "the file expands to more than " + std::to_string(limit) +
               " YAML nodes (aliases '*name' repeated inside each other?); a study file of " +
               "this length holds at most that many: write the values out instead of nesting " +
               "aliases");
  }
  if (depth > kMaxDepth) {
    c.fail(node, field.empty() ? "(top level)" : field,
           "nested more than " + std::to_string(kMaxDepth) +
               " levels deep; a study file needs a few (see resources/studies/sample_study.yaml)");
  }
  if (node.IsSequence()) {
    for (const auto& item : node) checkTree(c, item, field, depth + 1, visited, limit);
  } else if (node.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : node) {
      const std::string key = c.keyName(kv.first, field);
      checkDecodedUtf8(c, kv.first, field);
      const std::string child = field.empty() ? key : field + "." + key;
      if (!keys.insert(key).second) {
        c.fail(kv.first, child, "the key is given twice in one mapping; keep one of them");
      }
      checkTree(c, kv.second, child, depth + 1, visited, limit);
    }
  }
}

nlohmann::json yamlToJson(const Checker& c, const YAML::Node& node, const std::string& field) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& item : node) a.push_back(yamlToJson(c, item, field));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : node) {
        const std::string key = c.keyName(kv.first, field);
        o[key] = yamlToJson(c, kv.second, field + "." + key);
      }
      return o;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (node.Tag() == "!") return s;  // quoted: keep it a string
      if (s == "true" || s == "True") return true;
      if (s == "false" || s == "False") return false;
      if (s == "null" || s == "~") return nullptr;
      try {
        std::size_t used = 0;
        const long long i = std::stoll(s, &used);
        if (used == s.size()) return i;
      } catch (const std::exception&) {
      }
      try {
        std::size_t used = 0;
        const double d = std::stod(s, &used);
        if (used == s.size()) return d;
      } catch (const std::exception&) {
      }
      return s;
    }
  }
  return nullptr;
}

Eigen::Vector3d vector3(const Checker& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence() || node.size() != 3) c.fail(node, field, "expected [x, y, z] in metres");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    v[i] = c.scalar<double>(node[i], field, "a number");
    if (!std::isfinite(v[i])) c.fail(node, field, "must be finite");
  }
  return v;
}

void parsePose(const Checker& c, const YAML::Node& node, PoseRandomization& pose) {
  if (!node.IsMap()) c.fail(node, "pose_randomization", "expected a mapping");
  c.onlyKeys(node, "pose_randomization",
             {"table_centre_m", "x_range_m", "y_range_m", "yaw_range_deg"});
  if (node["table_centre_m"]) {
    pose.table_centre_m = vector3(c, node["table_centre_m"], "pose_randomization.table_centre_m");
  }
  auto range = [&](const char* key, double& out, double max) {
    if (!node[key]) return;
    const std::string field = std::string("pose_randomization.") + key;
    out = c.scalar<double>(node[key], field, "a number");
    if (!(out >= 0.0 && out <= max)) {
      std::ostringstream os;
      os << "must be in [0, " << max << "], got " << out;
      c.fail(node[key], field, os.str());
    }
  };
  range("x_range_m", pose.x_range_m, 1.0);
  range("y_range_m", pose.y_range_m, 1.0);
  range("yaw_range_deg", pose.yaw_range_deg, 180.0);
}

OperationSettings parseOperation(const Checker& c, const YAML::Node& node) {
  if (!node.IsMap()) c.fail(node, "operation", "expected a mapping (wait_s, poll_s)");
  c.onlyKeys(node, "operation", {"wait_s", "poll_s"});
  OperationSettings op;
  for (const char* key : {"wait_s", "poll_s"}) {
    if (!node[key]) continue;
    const std::string field = std::string("operation.") + key;
    const double v = c.scalar<double>(node[key], field, "a number of seconds");
    if (const std::string bad = operationSettingProblem(key, v); !bad.empty()) {
      c.fail(node[key], field, bad);
    }
    (std::string(key) == "wait_s" ? op.wait_s : op.poll_s) = v;
  }
  return op;
}

// The analysis section (analysis_settings.h), validated here for every command; an error names
// the key with its line when the key is in the file.
void parseAnalysis(const Checker& c, const YAML::Node& node, StudyDefinition& def) {
  if (!node.IsMap()) c.fail(node, "analysis", "expected a mapping (glcm, descriptor)");
  def.analysis = yamlToJson(c, node, "analysis");
  try {
    analysisSettingsFromJson(def.analysis);
  } catch (const Error& e) {
    c.fail(node, "analysis", e.what());
  }
}

ObjectSpec parseObject(const Checker& c, const YAML::Node& node, std::size_t i) {
  const std::string where = "objects[" + std::to_string(i) + "]";
  if (!node.IsMap()) c.fail(node, where, "expected a mapping with name, mesh, capture");
  c.onlyKeys(node, where, {"name", "abbreviation", "mesh", "capture"});
  ObjectSpec o;
  if (!node["name"]) c.fail(node, where + ".name", "missing; every object needs a unique name");
  o.name = c.text(node["name"], where + ".name");
  if (o.name.empty()) c.fail(node["name"], where + ".name", "must not be empty");
  o.abbreviation =
      node["abbreviation"] ? c.text(node["abbreviation"], where + ".abbreviation") : o.name;
  if (node["mesh"]) {
    o.mesh = c.existingFile(node["mesh"], where + ".mesh", "mesh");
    std::string ext = fs::path(o.mesh).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (ext != ".ply" && ext != ".obj") {
      c.fail(node["mesh"], where + ".mesh",
             "'" + c.text(node["mesh"], where + ".mesh") +
                 "' is not a mesh file: give a .ply or .obj triangle mesh");
    }
  }
  if (node["capture"]) {
    const std::string cap = c.text(node["capture"], where + ".capture");
    if (cap == "sim" || cap == "camera") {
      o.capture = cap;
    } else if (cap.rfind("file:", 0) == 0) {
      fs::path file(cap.substr(5));
      if (file.is_relative()) file = fs::path(c.path()).parent_path() / file;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) {
        c.fail(node["capture"], where + ".capture",
               "capture file '" + cap.substr(5) + "' not found (looked for " +
                   file.lexically_normal().string() +
                   "); paths are relative to the study file's folder");
      }
      o.capture = "file:" + fs::absolute(file).lexically_normal().string();
    } else {
      c.fail(node["capture"], where + ".capture",
             "'" + cap + "' is not a capture source; use sim, camera or file:PATH");
    }
  }
  if (o.capture == "sim" && o.mesh.empty()) {
    c.fail(node, where + ".mesh",
           "missing; object '" + o.name + "' is captured in the simulator, which needs its mesh");
  }
  return o;
}

// `tasks: [grasps, annotation]`: a non-empty list of distinct tasks.
std::vector<Task> parseTasks(const Checker& c, const YAML::Node& n) {
  if (!n.IsSequence() || n.size() == 0) {
    c.fail(n, "tasks", "expected a non-empty list such as [grasps, annotation]");
  }
  std::vector<Task> tasks;
  for (const auto& item : n) {
    const std::string name = c.text(item, "tasks");
    Task task = Task::kGrasps;
    try {
      task = taskFromString(name);
    } catch (const Error& e) {
      c.fail(item, "tasks", e.what());
    }
    if (std::find(tasks.begin(), tasks.end(), task) != tasks.end()) {
      c.fail(item, "tasks", std::string("'") + toString(task) + "' is listed twice");
    }
    tasks.push_back(task);
  }
  return tasks;
}

ParticipantSpec parseParticipant(const Checker& c, const YAML::Node& node, std::size_t i) {
  const std::string where = "participants[" + std::to_string(i) + "]";
  ParticipantSpec p;
  if (node.IsScalar()) {
    p.id = node.Scalar();
  } else {
    if (!node.IsMap()) c.fail(node, where, "expected an id or a mapping with id");
    c.onlyKeys(node, where, {"id", "pilot", "kind", "script", "object_order"});
    if (!node["id"]) c.fail(node, where + ".id", "missing; give a pseudonymous code such as P01");
    p.id = c.text(node["id"], where + ".id");
    if (node["pilot"]) p.pilot = c.scalar<bool>(node["pilot"], where + ".pilot", "true or false");
    if (node["kind"]) {
      p.kind = c.text(node["kind"], where + ".kind");
      if (p.kind != "human" && p.kind != "scripted") {
        c.fail(node["kind"], where + ".kind", "'" + p.kind + "' must be human or scripted");
      }
    }
    if (node["script"]) {
      const std::string s = c.text(node["script"], where + ".script");
      if (s.rfind("annotate:", 0) == 0) {
        try {
          annotationRuleFromString(s.substr(9));
        } catch (const Error& e) {
          c.fail(node["script"], where + ".script", e.what());
        }
        p.script = s;
      } else {
        p.script =
            s == "policy" ? s : c.existingFile(node["script"], where + ".script", "pick file");
      }
    }
    if (p.kind == "scripted" && p.script.empty()) {
      c.fail(node, where + ".script", "missing; a scripted participant needs 'policy' or a file");
    }
    if (node["object_order"]) {
      const YAML::Node& order = node["object_order"];
      if (!order.IsSequence()) c.fail(order, where + ".object_order", "expected a list of names");
      for (const auto& n : order) p.object_order.push_back(c.text(n, where + ".object_order"));
    }
  }
  static const std::regex kPseudonym("[A-Za-z0-9_-]{1,32}");
  if (!std::regex_match(p.id, kPseudonym)) {
    c.fail(node, where + ".id",
           "'" + p.id +
               "' is not a pseudonymous code: use 1-32 letters, digits, '-' or '_' "
               "(never a name or an e-mail address)");
  }
  return p;
}

// The byte offset of the first byte that is not part of well-formed UTF-8 (RFC 3629: no overlong
// forms, no surrogates, nothing above U+10FFFF), or npos. The definition is stored and exported as
// JSON, which holds UTF-8 only, so a file in another encoding is refused here with its position.
std::size_t firstInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char b = s[i];
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (b < 0x80) {
      ++i;
      continue;
    } else if (b >= 0xC2 && b <= 0xDF) {
      len = 2;
    } else if (b >= 0xE0 && b <= 0xEF) {
      len = 3;
      if (b == 0xE0) lo = 0xA0;  // overlong
      if (b == 0xED) hi = 0x9F;  // surrogates
    } else if (b >= 0xF0 && b <= 0xF4) {
      len = 4;
      if (b == 0xF0) lo = 0x90;  // overlong
      if (b == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + len > n || s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::string::npos;
}

// A study file is UTF-8 text; the first stray byte is named with its line and column.
void checkUtf8(const std::string& text, const std::string& path) {
  if (const std::size_t bad = firstInvalidUtf8(text); bad != std::string::npos) {
    const std::size_t line =
        1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + bad, '\n'));
    const std::size_t newline = bad == 0 ? std::string::npos : text.rfind('\n', bad - 1);
    const std::size_t column = newline == std::string::npos ? bad + 1 : bad - newline;
    throw Error(path + ":" + std::to_string(line) + ": byte " + std::to_string(bad) + " (column " +
                std::to_string(column) +
                ") is not UTF-8 text; a study file must be UTF-8: save it as UTF-8 in your editor "
                "(e.g. iconv -f latin1 -t utf-8) or remove the stray byte");
  }
}

// The file's YAML tree; syntax errors and nesting bombs as errors naming the line.
YAML::Node loadYaml(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ": nested more than " +
                std::to_string(e.depth() - 1) +
                " levels deep (YAML's limit); a study file needs a few levels (see "
                "resources/studies/sample_study.yaml)");
  } catch (const YAML::ParserException& e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  return root;
}

// palpate_study, title, seed, pilot and backend.
void parseHeader(const Checker& c, const YAML::Node& root, StudyDefinition& def) {
  if (!root["palpate_study"]) {
    c.fail(root, "palpate_study", "missing; start the file with 'palpate_study: 1'");
  }
  def.format = c.scalar<int>(root["palpate_study"], "palpate_study", "an integer");
  if (def.format != 1) {
    c.fail(root["palpate_study"], "palpate_study",
           "format " + std::to_string(def.format) + " is not supported; this palpate reads 1");
  }
  if (!root["title"]) c.fail(root, "title", "missing");
  def.title = c.text(root["title"], "title");
  if (root["seed"]) {
    const long long s = c.scalar<long long>(root["seed"], "seed", "an integer");
    if (s < 0) c.fail(root["seed"], "seed", "must be >= 0");
    def.seed = static_cast<std::uint64_t>(s);
  }
  if (root["pilot"]) def.pilot = c.scalar<bool>(root["pilot"], "pilot", "true or false");
  if (root["backend"]) {
    const std::string b = c.text(root["backend"], "backend");
    if (b == "sim") {
      def.backend = Backend::kSim;
    } else if (b == "real") {
      def.backend = Backend::kReal;
    } else {
      c.fail(root["backend"], "backend", "'" + b + "' must be sim or real");
    }
  }
}

// backend_params (kept as JSON, each key's line for later messages) and camera (checked by
// cameraSettings, its message pointed at the key it names).
void parseDevices(const Checker& c, const YAML::Node& root, StudyDefinition& def) {
  if (root["backend_params"]) {
    if (!root["backend_params"].IsMap())
      c.fail(root["backend_params"], "backend_params", "expected a mapping");
    def.backend_params = yamlToJson(c, root["backend_params"], "backend_params");
    for (const auto& kv : root["backend_params"]) {
      def.backend_params_lines[kv.first.Scalar()] = kv.first.Mark().line + 1;
    }
  }
  if (root["camera"]) {
    if (!root["camera"].IsMap()) c.fail(root["camera"], "camera", "expected a mapping (host, ...)");
    def.camera = yamlToJson(c, root["camera"], "camera");
    try {
      cameraSettings(def.camera, def.source_path);
    } catch (const Error& e) {
      // "field 'camera.KEY': ..." with the line of that key when there is one.
      std::string msg = e.what();
      const std::string prefix = "field '";
      std::string field = "camera";
      if (msg.rfind(prefix, 0) == 0) {
        const auto end = msg.find("': ");
        field = msg.substr(prefix.size(), end - prefix.size());
        msg = msg.substr(end + 3);
      }
      const auto dot = field.find('.');
      const YAML::Node key =
          dot == std::string::npos
              ? root["camera"]
              : root["camera"][field.substr(dot + 1, field.find('.', dot + 1) - dot - 1)];
      c.fail(key.IsDefined() ? key : root["camera"], field, msg);
    }
  }
}

// trials_per_object, pose_randomization and counterbalance.
void parseTrialSettings(const Checker& c, const YAML::Node& root, StudyDefinition& def) {
  if (root["trials_per_object"]) {
    def.trials_per_object =
        c.scalar<int>(root["trials_per_object"], "trials_per_object", "an integer");
    if (def.trials_per_object < 1 || def.trials_per_object > 100) {
      c.fail(root["trials_per_object"], "trials_per_object",
             "must be in [1, 100], got " + std::to_string(def.trials_per_object) +
                 " (the paper uses 2)");
    }
  }
  if (root["pose_randomization"]) parsePose(c, root["pose_randomization"], def.pose);
  if (root["counterbalance"]) {
    const std::string s = c.text(root["counterbalance"], "counterbalance");
    if (s == "none") {
      def.counterbalance = Counterbalance::kNone;
    } else if (s == "balanced_latin_square") {
      def.counterbalance = Counterbalance::kBalancedLatinSquare;
    } else {
      c.fail(root["counterbalance"], "counterbalance",
             "'" + s + "' must be none or balanced_latin_square");
    }
  }
}

// conditions: known, unique, algorithm among them (it fixes n_a).
void parseConditions(const Checker& c, const YAML::Node& root, const std::string& path,
                     StudyDefinition& def) {
  if (root["conditions"]) {
    const YAML::Node& n = root["conditions"];
    if (!n.IsSequence() || n.size() == 0) {
      c.fail(n, "conditions", "expected a non-empty list such as [algorithm, random, top_ranked]");
    }
    def.conditions.clear();
    for (const auto& item : n) {
      const std::string s = c.text(item, "conditions");
      try {
        const Condition cond = conditionFromString(s);
        if (std::find(def.conditions.begin(), def.conditions.end(), cond) != def.conditions.end()) {
          c.fail(item, "conditions", "'" + s + "' is listed twice");
        }
        def.conditions.push_back(cond);
      } catch (const Error& e) {
        if (std::string(e.what()).rfind(path, 0) == 0) throw;
        c.fail(item, "conditions", e.what());
      }
    }
    if (def.conditions.front() != Condition::kAlgorithm &&
        std::find(def.conditions.begin(), def.conditions.end(), Condition::kAlgorithm) ==
            def.conditions.end()) {
      c.fail(n, "conditions", "must include algorithm: it fixes n_a for the other conditions");
    }
  }
}

// objects: each parsed, names and abbreviations unique. Returns the names.
std::set<std::string> parseObjects(const Checker& c, const YAML::Node& root, StudyDefinition& def) {
  const YAML::Node& objects = root["objects"];
  if (!objects || !objects.IsSequence() || objects.size() == 0) {
    c.fail(objects ? objects : root, "objects", "expected a non-empty list of objects");
  }
  std::set<std::string> names, abbreviations;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    ObjectSpec o = parseObject(c, objects[i], i);
    if (!names.insert(o.name).second) {
      c.fail(objects[i]["name"], "objects[" + std::to_string(i) + "].name",
             "duplicate object '" + o.name + "'; names must be unique");
    }
    if (!abbreviations.insert(o.abbreviation).second) {
      c.fail(objects[i], "objects[" + std::to_string(i) + "].abbreviation",
             "duplicate abbreviation '" + o.abbreviation + "'; Table I columns must differ");
    }
    def.objects.push_back(std::move(o));
  }

  return names;
}

// participants: each parsed, ids unique, an object_order a permutation of the objects.
void parseParticipants(const Checker& c, const YAML::Node& root, const std::set<std::string>& names,
                       StudyDefinition& def) {
  const YAML::Node& participants = root["participants"];
  if (!participants || !participants.IsSequence() || participants.size() == 0) {
    c.fail(participants ? participants : root, "participants",
           "expected a non-empty list of pseudonymous ids");
  }
  std::set<std::string> ids;
  for (std::size_t i = 0; i < participants.size(); ++i) {
    ParticipantSpec p = parseParticipant(c, participants[i], i);
    const std::string where = "participants[" + std::to_string(i) + "]";
    if (!ids.insert(p.id).second) {
      c.fail(participants[i], where + ".id", "duplicate participant '" + p.id + "'");
    }
    if (!p.object_order.empty()) {
      std::set<std::string> seen;
      for (const auto& name : p.object_order) {
        if (!names.count(name)) {
          c.fail(participants[i]["object_order"], where + ".object_order",
                 "unknown object '" + name + "'; it is not in 'objects'");
        }
        if (!seen.insert(name).second) {
          c.fail(participants[i]["object_order"], where + ".object_order",
                 "object '" + name + "' is listed twice");
        }
      }
      if (seen.size() != names.size()) {
        c.fail(participants[i]["object_order"], where + ".object_order",
               "must list every object exactly once (" + std::to_string(names.size()) + ")");
      }
    }
    def.participants.push_back(std::move(p));
  }
}

}  // namespace

StudyDefinition parseStudyDefinition(const std::string& text, const std::string& path) {
  const Checker c(path);
  checkUtf8(text, path);
  const YAML::Node root = loadYaml(text, path);
  if (!root.IsMap()) c.fail(root, "(top level)", "a study file is a YAML mapping");
  std::size_t visited = 0;
  checkTree(c, root, "", 0, visited, expandedNodeLimit(text));
  c.onlyKeys(root, "",
             {"palpate_study", "title", "seed", "pilot", "backend", "backend_params", "camera",
              "hand", "trials_per_object", "pose_randomization", "counterbalance", "conditions",
              "objects", "participants", "method", "operation", "tasks", "analysis"});
  StudyDefinition def;
  def.source_path = fs::absolute(path).lexically_normal().string();
  def.source_text = text;
  parseHeader(c, root, def);
  if (root["operation"]) def.operation = parseOperation(c, root["operation"]);
  parseDevices(c, root, def);
  if (root["hand"]) def.hand_geometry = c.existingFile(root["hand"], "hand", "hand geometry file");
  parseTrialSettings(c, root, def);
  parseConditions(c, root, path, def);
  if (root["tasks"]) def.tasks = parseTasks(c, root["tasks"]);
  if (root["method"]) {
    if (!root["method"].IsMap()) c.fail(root["method"], "method", "expected a mapping");
    def.method = yamlToJson(c, root["method"], "method");
  }
  // Validated here, for every backend and for 'study new', not only when a sim run uses them.
  try {
    methodParamsFromJson(def.method);
  } catch (const Error& e) {
    c.fail(root["method"] ? root["method"] : root, "method", e.what());
  }
  if (root["analysis"]) parseAnalysis(c, root["analysis"], def);

  const std::set<std::string> names = parseObjects(c, root, def);
  parseParticipants(c, root, names, def);
  return def;
}

StudyDefinition loadStudyDefinition(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw Error("study file '" + path +
                "' not found; create one (see "
                "resources/studies/sample_study.yaml)");
  }
  return parseStudyDefinition(detail::readFile(path), path);
}

std::string operationSettingProblem(const std::string& key, double value) {
  if (key == "wait_s" && !(value >= 0 && value <= 86400)) {
    return "must be a number of seconds in [0, 86400] (0 = do not wait)";
  }
  if (key == "poll_s" && !(value > 0 && value <= 60)) {
    return "must be a number of seconds in (0, 60]";
  }
  return "";
}

std::string identityText(const std::string& text) {
  std::string out;
  bool in_block = false;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    const bool continues =
        line.empty() || line[0] == ' ' || line[0] == '\t' || line[0] == '#' || line[0] == '\r';
    const bool starts = line.rfind("operation", 0) == 0 &&
                        line.find_first_not_of(" \t", 9) != std::string::npos &&
                        line[line.find_first_not_of(" \t", 9)] == ':';
    if (starts) {
      in_block = true;
    } else if (!(in_block && continues)) {
      in_block = false;
      out += text.substr(at, std::min(end + 1, text.size()) - at);
    }
    at = end + 1;
  }
  return out;
}

std::string definitionHash(const std::string& text) {
  const std::string identity = identityText(text);
  return detail::hex64(detail::fnv1a64(identity.data(), identity.size()));
}

}  // namespace palpate::study

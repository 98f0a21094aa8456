// The JSON file helpers of file_formats.h, apart from the formats themselves so that a reader of
// one small file (camera_file.h) links without the rest.

#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"

namespace palpate {

using nlohmann::json;

void ensureDirectory(const std::string& dir) { createWritableFolder(dir, "output"); }

void writeJsonFile(const std::string& path, const json& value) {
  writeTextAtomically(path, value.dump(2) + "\n");
}

namespace {

// A SAX pass over the text that builds nothing: it stops at the first object or array nested past
// kJsonMaxDepth and at the first key given twice in one object, and records where ('a.b[3]').
class JsonShapeCheck : public nlohmann::json_sax<json> {
 public:
  std::string problem;  // "" while the shape is fine
  std::string syntax;   // the parser's own message, without the bytes it read
  bool refused_shape = false;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(true); }
  bool start_array(std::size_t) override { return open(false); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      return refuse("gives the key " + shortKey(k) + " twice in one object" + where(true) +
                    "; keep one of them");
    }
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    syntax = withoutEcho(e.what());
    return false;
  }

 private:
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;
  };
  std::vector<Frame> frames_;

  // The key as a message may show it: control characters escaped (dump()), cut after 40 bytes.
  static std::string keyText(const std::string& k) {
    const std::string d = json(k.size() > 40 ? k.substr(0, 40) : k).dump();
    return d.substr(1, d.size() - 2) + (k.size() > 40 ? "..." : "");
  }
  static std::string shortKey(const std::string& k) { return "'" + keyText(k) + "'"; }
  // " (under 'device.a[2]')": the path to the current value (its first 6 levels), or to the
  // object that holds it with `parent_only`.
  std::string where(bool parent_only) const {
    std::string path;
    const std::size_t n = parent_only && !frames_.empty() ? frames_.size() - 1 : frames_.size();
    for (std::size_t i = 0; i < n && i < 6; ++i) {
      const Frame& f = frames_[i];
      if (f.object) {
        path += (path.empty() ? "" : ".") + keyText(f.key);
      } else {
        path += "[" + std::to_string(f.index) + "]";
      }
    }
    if (n > 6) path += "...";
    return path.empty() ? " (at the top level)" : " (under '" + path + "')";
  }
  bool refuse(const std::string& why) {
    problem = why;
    refused_shape = true;
    return false;
  }
  bool value() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    return true;
  }
  bool open(bool object) {
    if (frames_.size() >= static_cast<std::size_t>(kJsonMaxDepth)) {
      return refuse("is nested too deep: more than " + std::to_string(kJsonMaxDepth) + " levels" +
                    where(false) +
                    "; Palpate's JSON files nest a few levels, so this is not one of them");
    }
    frames_.push_back(Frame{object, {}, {}, 0});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return value();
  }
  // nlohmann's message ends in "; last read: '<bytes of the file>'": cut that, so that no file's
  // bytes are echoed (docs/robustness.md), and drop the exception's id.
  static std::string withoutEcho(std::string m) {
    const auto echo = m.find("; last read:");
    if (echo != std::string::npos) m.resize(echo);
    const auto id = m.find("] ");
    if (m.rfind("[json.exception.", 0) == 0 && id != std::string::npos) m.erase(0, id + 2);
    return m;
  }
};

// A hint for text that is not UTF-8 JSON at all: a UTF-16 file starts with a byte-order mark or
// holds NUL bytes between its characters.
std::string encodingHint(const std::string& text) {
  const std::string head = text.substr(0, 64);
  const bool bom16 = head.size() >= 2 && ((head[0] == '\xff' && head[1] == '\xfe') ||
                                          (head[0] == '\xfe' && head[1] == '\xff'));
  if (bom16 || head.find('\0') != std::string::npos) {
    return "; the file looks like UTF-16 (or binary): save it as UTF-8";
  }
  return "";
}

}  // namespace

JsonText parseJsonText(const std::string& text) {
  JsonText out;
  JsonShapeCheck check;
  if (!json::sax_parse(text, &check)) {
    out.refused_shape = check.refused_shape;
    out.problem = check.refused_shape
                      ? check.problem
                      : "is not valid JSON (" + check.syntax + ")" + encodingHint(text);
    return out;
  }
  // The shape is bounded now, so building the document cannot recurse without end.
  out.value = json::parse(text);
  return out;
}

json parseJsonOrThrow(const std::string& text, const std::string& what, const std::string& path) {
  JsonText parsed = parseJsonText(text);
  if (!parsed.problem.empty()) {
    throw Error(what + " file '" + path + "' " + parsed.problem + "; nothing was read from it");
  }
  return std::move(parsed.value);
}

json readJsonFile(const std::string& path, const std::string& what) {
  return parseJsonOrThrow(readInputFile(path, what, jsonInputBoundBytes()), what, path);
}

std::optional<std::int64_t> jsonInteger(const json& j, std::int64_t lo, std::int64_t hi) {
  if (!j.is_number_integer()) return std::nullopt;
  // A parsed non-negative integer is unsigned in nlohmann::json, a negative one signed.
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) return std::nullopt;
    const auto v = static_cast<std::int64_t>(u);
    return v >= lo ? std::optional<std::int64_t>(v) : std::nullopt;
  }
  const std::int64_t v = j.get<std::int64_t>();
  return v >= lo && v <= hi ? std::optional<std::int64_t>(v) : std::nullopt;
}

json vectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json vectorJson(const Eigen::Vector4d& v) { return {v[0], v[1], v[2], v[3]}; }

json matrixJson(const Pose& pose) {
  json m = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.push_back(pose.matrix()(r, c));
  return m;
}

json quaternionJson(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

}  // namespace palpate

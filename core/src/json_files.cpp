// The JSON file helpers of file_formats.h, apart from the formats themselves so that a reader of
// one small file (camera_file.h) links without the rest.

#include <filesystem>
#include <fstream>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"

namespace palpate {

using nlohmann::json;

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error("cannot create the output folder '" + dir + "': " + ec.message());
  }
}

void writeJsonFile(const std::string& path, const json& value) {
  std::ofstream out(path);
  out << value.dump(2) << "\n";
  if (!out) throw Error("cannot write '" + path + "' (disk full or no permission?)");
}

json readJsonFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open the " + what + " file '" + path + "'");
  try {
    json j;
    in >> j;
    return j;
  } catch (const json::exception& e) {
    throw Error(what + " file '" + path + "' is not valid JSON: " + e.what());
  }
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

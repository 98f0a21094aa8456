#include "palpate/core/camera_file.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/scene.h"

namespace palpate {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "palpate camera 1";
constexpr const char* kRemedy =
    "write it as the camera.json of 'palpate capture' does (docs/camera.md \"The camera file\")";

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

[[noreturn]] void fail(const std::string& what, const std::string& field,
                       const std::string& problem) {
  throw Error(what + ": field '" + field + "': " + problem + "; " + kRemedy);
}

void onlyKeys(const json& j, const std::string& what, const std::string& where,
              std::initializer_list<const char*> known, std::initializer_list<const char*> extra) {
  for (const auto& item : j.items()) {
    const auto is = [&](const char* k) { return item.key() == k; };
    if (std::any_of(known.begin(), known.end(), is) || std::any_of(extra.begin(), extra.end(), is))
      continue;
    std::string list;
    for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
    for (const char* k : extra) list += std::string(", ") + k;
    fail(what, where.empty() ? item.key() : where + "." + item.key(),
         "unknown key (known: " + list + ")");
  }
}

double number(const json& j, const char* key, const std::string& what, const std::string& where) {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!j.contains(key)) fail(what, field, "missing");
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    fail(what, field, "'" + v.dump() + "' is not a finite number");
  }
  return v.get<double>();
}

int wholeNumber(const json& j, const char* key, const std::string& what, const std::string& where) {
  const double v = number(j, key, what, where);
  if (v != std::floor(v) || v < 1 || v > 1e6) {
    fail(what, where.empty() ? key : where + "." + key,
         num(v) + " is not a whole number in [1, 1000000]");
  }
  return static_cast<int>(v);
}

Eigen::Vector3d vector3(const json& j, const char* key, const std::string& what) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3 ||
      !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); })) {
    fail(what, key, "'" + v.dump() + "' is not [x, y, z] (m)");
  }
  Eigen::Vector3d out(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!out.allFinite()) fail(what, key, "not finite");
  return out;
}

// Validation messages of the structs name the field as WHAT.FIELD; the readers pass a `what`
// that ends in the file and the JSON object.
void check(bool ok, const std::string& what, const std::string& field, const std::string& value,
           const std::string& range) {
  if (!ok) throw Error(what + ": " + field + " = " + value + " is invalid; " + range);
}

}  // namespace

bool CameraIntrinsics::hasDistortion() const {
  return std::any_of(distortion.begin(), distortion.end(), [](double d) { return d != 0.0; });
}

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const {
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (hasDistortion()) {
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  return {fx * x + cx, fy * y + cy};
}

Eigen::Vector2d CameraIntrinsics::ray(double u, double v) const {
  const double xd = (u - cx) / fx, yd = (v - cy) / fy;
  if (!hasDistortion()) return {xd, yd};
  const auto& [k1, k2, p1, p2, k3] = distortion;
  double x = xd, y = yd;
  // Fixed point of x = (xd - tangential(x, y)) / radial(x, y); converges for the mild
  // distortion of a calibrated lens (|residual| < 1e-12 within 20 steps).
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

void validateIntrinsics(const CameraIntrinsics& k, const std::string& what) {
  check(k.width > 0 && k.width <= 100000, what, "width", std::to_string(k.width),
        "give the image width in pixels (> 0)");
  check(k.height > 0 && k.height <= 100000, what, "height", std::to_string(k.height),
        "give the image height in pixels (> 0)");
  // A focal length (px) fits the image it belongs to: between 1/20 and 20 times the image's
  // larger side (a field of view of about 3 to 170 degrees); fx and fy within a factor 2 of each
  // other (near-square pixels); the principal point inside the image.
  const double side = std::max(k.width, k.height);
  const std::string focal = "a focal length of a " + std::to_string(k.width) + " x " +
                            std::to_string(k.height) + " image is in [" + num(side / 20) + ", " +
                            num(side * 20) + "] px (a field of view of about 3 to 170 degrees)";
  check(std::isfinite(k.fx) && k.fx >= side / 20 && k.fx <= side * 20, what, "fx", num(k.fx),
        focal);
  check(std::isfinite(k.fy) && k.fy >= side / 20 && k.fy <= side * 20, what, "fy", num(k.fy),
        focal);
  check(k.fy <= 2 * k.fx && k.fx <= 2 * k.fy, what, "fy", num(k.fy),
        "fx and fy differ by less than a factor 2 (fx = " + num(k.fx) + ")");
  check(std::isfinite(k.cx) && k.cx >= 0 && k.cx <= k.width, what, "cx", num(k.cx),
        "the principal point lies inside the image: cx in [0, " + std::to_string(k.width) + "]");
  check(std::isfinite(k.cy) && k.cy >= 0 && k.cy <= k.height, what, "cy", num(k.cy),
        "the principal point lies inside the image: cy in [0, " + std::to_string(k.height) + "]");
  for (std::size_t i = 0; i < k.distortion.size(); ++i) {
    const double d = k.distortion[i];
    check(std::isfinite(d) && std::abs(d) <= 10, what, "distortion[" + std::to_string(i) + "]",
          num(d), "Brown-Conrady coefficients k1, k2, p1, p2, k3 are finite, |c| <= 10");
  }
}

CameraIntrinsics kinovaDepthIntrinsics() {
  CameraIntrinsics k;
  k.width = 480;
  k.height = 270;
  k.fx = k.fy = 360.013;
  k.cx = 243.872;
  k.cy = 137.922;
  return k;
}

CameraIntrinsics kinovaColorIntrinsics() {
  CameraIntrinsics k;
  k.width = 1280;
  k.height = 720;
  k.fx = 1297.673;
  k.fy = 1298.631;
  k.cx = 620.914;
  k.cy = 238.280;
  return k;
}

void validateCalibration(const CameraCalibration& c, const std::string& what) {
  validateIntrinsics(c.depth, what + ": depth");
  validateIntrinsics(c.color, what + ": color");
  check(c.depth_in_color.allFinite() && c.depth_in_color.norm() < 1.0, what, "depth_in_color_m",
        "[" + num(c.depth_in_color.x()) + ", " + num(c.depth_in_color.y()) + ", " +
            num(c.depth_in_color.z()) + "]",
        "the offset of the depth frame in the colour frame is finite and under 1 m");
  check(std::isfinite(c.min_range) && c.min_range >= 0, what, "min_range_m", num(c.min_range),
        "the nearest depth return is >= 0 m");
  check(std::isfinite(c.max_range) && c.max_range > c.min_range, what, "max_range_m",
        num(c.max_range), "the farthest depth return is finite and > min_range_m");
}

json cameraIntrinsicsJson(const CameraIntrinsics& k) {
  return {{"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"distortion", json(std::vector<double>(k.distortion.begin(), k.distortion.end()))}};
}

CameraIntrinsics cameraIntrinsicsFromJson(const json& j, const std::string& what,
                                          const std::string& field,
                                          std::initializer_list<const char*> extra) {
  if (!j.is_object()) {
    fail(what, field,
         "'" + j.dump() +
             "' is not a mapping of width, height, fx, fy, cx, cy (and "
             "distortion)");
  }
  onlyKeys(j, what, field, {"width", "height", "fx", "fy", "cx", "cy", "distortion"}, extra);
  CameraIntrinsics k;
  k.width = wholeNumber(j, "width", what, field);
  k.height = wholeNumber(j, "height", what, field);
  k.fx = number(j, "fx", what, field);
  k.fy = number(j, "fy", what, field);
  k.cx = number(j, "cx", what, field);
  k.cy = number(j, "cy", what, field);
  if (j.contains("distortion")) {
    const json& d = j.at("distortion");
    if (d.is_string() && d.get<std::string>() == "none") {
      k.distortion.fill(0.0);
    } else if (d.is_array() && d.size() == 5 &&
               std::all_of(d.begin(), d.end(), [](const json& x) { return x.is_number(); })) {
      for (std::size_t i = 0; i < 5; ++i) k.distortion[i] = d[i].get<double>();
    } else {
      fail(what, field + ".distortion",
           "'" + d.dump() +
               "' is not the 5 Brown-Conrady coefficients [k1, k2, p1, p2, k3] or "
               "\"none\"");
    }
  }
  try {
    validateIntrinsics(k, what + ": " + field);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; " + kRemedy);
  }
  return k;
}

json cameraFileJson(const CameraFile& f) {
  const CameraCalibration& c = f.calibration;
  json depth = cameraIntrinsicsJson(c.depth);
  depth["min_range_m"] = c.min_range;
  depth["max_range_m"] = c.max_range;
  json stamps = {{"clock", "steady, seconds"}};
  stamps["depth_s"] = f.depth_stamp_s ? json(*f.depth_stamp_s) : json(nullptr);
  stamps["color_s"] = f.color_stamp_s ? json(*f.color_stamp_s) : json(nullptr);
  stamps["color_minus_depth_s"] = f.depth_stamp_s && f.color_stamp_s
                                      ? json(*f.color_stamp_s - *f.depth_stamp_s)
                                      : json(nullptr);
  return {
      {"format", kFormat},
      {"software", f.software},
      {"depth", depth},
      {"color", cameraIntrinsicsJson(c.color)},
      {"depth_in_color_m", vectorJson(c.depth_in_color)},
      {"color_url", f.color_url},
      {"depth_url", f.depth_url},
      {"frames", f.frames},
      {"frame", "depth sensor, optical (x right, y down, z forward), metres"},
      {"base_from_camera", f.base_from_camera ? matrixJson(*f.base_from_camera) : json(nullptr)},
      {"stamps", stamps},
      {"points", f.points},
      {"finite_points", f.finite_points}};
}

void writeCameraFile(const std::string& path, const CameraFile& file) {
  validateCalibration(file.calibration, "camera file '" + path + "'");
  if (file.base_from_camera) validatePose(*file.base_from_camera, "camera file base_from_camera");
  writeJsonFile(path, cameraFileJson(file));  // atomic: a temporary file renamed
}

CameraFile cameraFileFromJson(const json& j, const std::string& what) {
  if (!j.is_object()) {
    throw Error(what + " is not a JSON object; " + std::string(kRemedy));
  }
  onlyKeys(j, what, "",
           {"format", "software", "depth", "color", "depth_in_color_m", "color_url", "depth_url",
            "frames", "frame", "base_from_camera", "stamps", "points", "finite_points"},
           {});
  CameraFile f;
  if (j.contains("format") &&
      !(j.at("format").is_string() && j.at("format").get<std::string>() == kFormat)) {
    fail(what, "format", "'" + j.at("format").dump() + "' is not \"" + kFormat + "\"");
  }
  const auto text = [&](const char* key) -> std::string {
    if (!j.contains(key)) return {};
    if (!j.at(key).is_string()) fail(what, key, "'" + j.at(key).dump() + "' is not text");
    return j.at(key).get<std::string>();
  };
  f.software = text("software");
  f.color_url = text("color_url");
  f.depth_url = text("depth_url");
  if (j.contains("depth")) {
    const json& d = j.at("depth");
    f.calibration.depth =
        cameraIntrinsicsFromJson(d, what, "depth", {"min_range_m", "max_range_m"});
    if (d.contains("min_range_m"))
      f.calibration.min_range = number(d, "min_range_m", what, "depth");
    if (d.contains("max_range_m"))
      f.calibration.max_range = number(d, "max_range_m", what, "depth");
  }
  if (j.contains("color")) {
    f.calibration.color = cameraIntrinsicsFromJson(j.at("color"), what, "color");
  }
  if (j.contains("depth_in_color_m")) {
    f.calibration.depth_in_color = vector3(j, "depth_in_color_m", what);
  }
  try {
    validateCalibration(f.calibration, what);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; " + kRemedy);
  }
  if (j.contains("frames")) f.frames = wholeNumber(j, "frames", what, "");
  if (j.contains("base_from_camera") && !j.at("base_from_camera").is_null()) {
    const json& m = j.at("base_from_camera");
    if (!m.is_array() || m.size() != 16 ||
        !std::all_of(m.begin(), m.end(), [](const json& x) { return x.is_number(); })) {
      fail(what, "base_from_camera", "not null or 16 numbers (a row-major 4 x 4 matrix, metres)");
    }
    Pose p;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p.matrix()(r, c) = m[4 * r + c].get<double>();
    try {
      validatePose(p, what + ": field 'base_from_camera'");
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + "; " + kRemedy);
    }
    f.base_from_camera = p;
  }
  if (j.contains("stamps")) {
    const json& s = j.at("stamps");
    if (!s.is_object()) fail(what, "stamps", "not a mapping");
    onlyKeys(s, what, "stamps", {"clock", "depth_s", "color_s", "color_minus_depth_s"}, {});
    for (const auto& [key, out] :
         {std::pair<const char*, std::optional<double>*>{"depth_s", &f.depth_stamp_s},
          {"color_s", &f.color_stamp_s}}) {
      if (s.contains(key) && !s.at(key).is_null()) *out = number(s, key, what, "stamps");
    }
  }
  for (const auto& [key, out] : {std::pair<const char*, std::size_t*>{"points", &f.points},
                                 {"finite_points", &f.finite_points}}) {
    if (!j.contains(key)) continue;
    const double v = number(j, key, what, "");
    if (v < 0 || v != std::floor(v)) fail(what, key, num(v) + " is not a count");
    *out = static_cast<std::size_t>(v);
  }
  return f;
}

CameraFile readCameraFile(const std::string& path) {
  return cameraFileFromJson(readJsonFile(path, "camera"), "camera file '" + path + "'");
}

}  // namespace palpate

#include "palpate/study/camera_settings.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "palpate/core/camera_file.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/scene.h"

namespace palpate::study {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kKeys[] = {
    "host",   "color_url",        "depth_url",        "calibration", "depth",
    "color",  "depth_in_color_m", "base_from_camera", "arm_pose",    "wrist_extrinsics",
    "frames", "timeout_s",        "sync_tolerance_s", "latency_ms",  "transport",
    nullptr};

[[noreturn]] void fail(const std::string& key, const std::string& problem) {
  throw Error("field 'camera" + (key.empty() ? std::string() : "." + key) + "': " + problem);
}

std::string pathIn(const json& v, const std::string& key, const std::string& study_path) {
  if (!v.is_string() || v.get<std::string>().empty()) fail(key, "expected a file path");
  fs::path p(v.get<std::string>());
  if (p.is_relative()) p = fs::path(study_path).parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    fail(key, "'" + v.get<std::string>() + "' not found (looked for " + p.string() +
                  "); paths are relative to the study file's folder");
  }
  return fs::absolute(p).string();
}

// 16 numbers inline, or a pose file (core's loadPose: text or JSON, a camera.json too).
Pose pose(const json& v, const std::string& key, const std::string& study_path) {
  try {
    if (v.is_string()) return loadPose(pathIn(v, key, study_path));
    if (!v.is_array() || v.size() != 16 ||
        !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); })) {
      fail(key, "expected 16 numbers (a row-major 4 x 4 matrix, metres) or a pose file");
    }
    Pose p;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p.matrix()(r, c) = v[4 * r + c].get<double>();
    validatePose(p, "field 'camera." + key + "'");
    return p;
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind("field 'camera", 0) == 0) throw;
    fail(key, what);
  }
}

double number(const json& v, const std::string& key) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "expected a number");
  return v.get<double>();
}

// The two RTSP streams: from host (the arm's standard paths) or color_url and depth_url.
void streamUrls(const json& section, hw::KinovaCameraParams& p) {
  const bool host = section.contains("host");
  const bool urls = section.contains("color_url") || section.contains("depth_url");
  if (host == urls) {
    fail("host",
         host ? "give host or color_url and depth_url, not both"
              : "missing; give the arm's camera (host: rtsp://192.168.1.10), or color_url and "
                "depth_url");
  }
  try {
    if (host) {
      if (!section.at("host").is_string()) fail("host", "expected rtsp://HOST[:PORT]");
      const auto h = hw::kinovaCameraParams(section.at("host").get<std::string>());
      p.color_url = h.color_url;
      p.depth_url = h.depth_url;
    } else {
      for (const char* key : {"color_url", "depth_url"}) {
        if (!section.contains(key) || !section.at(key).is_string()) {
          fail(key, "missing; give both color_url and depth_url (rtsp://HOST[:PORT]/PATH)");
        }
      }
      p.color_url = section.at("color_url").get<std::string>();
      p.depth_url = section.at("depth_url").get<std::string>();
    }
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind("field 'camera", 0) == 0) throw;
    fail(host ? "host" : "color_url", what);
  }
}

}  // namespace

hw::KinovaCameraParams cameraSettings(const json& section, const std::string& study_path) {
  if (!section.is_object()) fail("", "expected a mapping (host, calibration, ...)");
  for (const auto& item : section.items()) {
    bool known = false;
    std::string list;
    for (const char* const* k = kKeys; *k; ++k) {
      known = known || item.key() == *k;
      list += std::string(list.empty() ? "" : ", ") + *k;
    }
    if (!known) fail(item.key(), "unknown key; the keys allowed here are: " + list);
  }
  hw::KinovaCameraParams p;
  streamUrls(section, p);
  if (section.contains("calibration")) {
    const std::string file = pathIn(section.at("calibration"), "calibration", study_path);
    try {
      p.calibration = readCameraFile(file).calibration;
    } catch (const Error& e) {
      fail("calibration", e.what());
    }
  }
  // Inline overrides, each stream whole (a partial stream would mix two calibrations).
  const std::string what = "the study's camera section";
  try {
    if (section.contains("depth")) {
      const json& d = section.at("depth");
      p.calibration.depth =
          cameraIntrinsicsFromJson(d, what, "depth", {"min_range_m", "max_range_m"});
      if (d.contains("min_range_m"))
        p.calibration.min_range = number(d.at("min_range_m"), "depth.min_range_m");
      if (d.contains("max_range_m"))
        p.calibration.max_range = number(d.at("max_range_m"), "depth.max_range_m");
    }
    if (section.contains("color")) {
      p.calibration.color = cameraIntrinsicsFromJson(section.at("color"), what, "color");
    }
  } catch (const Error& e) {
    const std::string m = e.what();
    if (m.rfind("field 'camera", 0) == 0) throw;
    fail(section.contains("depth") && m.find("'depth") != std::string::npos ? "depth" : "color", m);
  }
  if (section.contains("depth_in_color_m")) {
    const json& v = section.at("depth_in_color_m");
    if (!v.is_array() || v.size() != 3 ||
        !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); })) {
      fail("depth_in_color_m",
           "expected [x, y, z] (m), the depth frame's origin in the colour frame");
    }
    p.calibration.depth_in_color =
        Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  const bool direct = section.contains("base_from_camera");
  const bool arm = section.contains("arm_pose"), wrist = section.contains("wrist_extrinsics");
  if (direct && (arm || wrist)) {
    fail("base_from_camera", "give base_from_camera, or arm_pose and wrist_extrinsics, not both");
  }
  if (arm != wrist) {
    fail(arm ? "wrist_extrinsics" : "arm_pose",
         "missing; arm_pose and wrist_extrinsics go together (base_from_camera = arm_pose x "
         "wrist_extrinsics)");
  }
  if (direct)
    p.base_from_camera = pose(section.at("base_from_camera"), "base_from_camera", study_path);
  if (arm) {
    p.base_from_camera = pose(section.at("arm_pose"), "arm_pose", study_path) *
                         pose(section.at("wrist_extrinsics"), "wrist_extrinsics", study_path);
  }
  if (section.contains("frames")) {
    const json& v = section.at("frames");
    const auto frames = palpate::jsonInteger(v, 1, 100);
    if (!frames) fail("frames", "expected a whole number of depth frames, 1 to 100");
    p.frames = static_cast<int>(*frames);
  }
  if (section.contains("timeout_s")) p.timeout_s = number(section.at("timeout_s"), "timeout_s");
  if (section.contains("sync_tolerance_s")) {
    p.sync_tolerance_s = number(section.at("sync_tolerance_s"), "sync_tolerance_s");
  }
  if (section.contains("latency_ms")) {
    const json& v = section.at("latency_ms");
    const auto latency = palpate::jsonInteger(v, 0, 10'000);
    if (!latency) fail("latency_ms", "expected a whole number of milliseconds, 0 to 10000");
    p.latency_ms = static_cast<int>(*latency);
  }
  if (section.contains("transport")) {
    if (!section.at("transport").is_string()) fail("transport", "expected auto, tcp or udp");
    p.transport = section.at("transport").get<std::string>();
  }
  try {
    p.validate();
  } catch (const Error& e) {
    fail("", e.what());
  }
  return p;
}

}  // namespace palpate::study

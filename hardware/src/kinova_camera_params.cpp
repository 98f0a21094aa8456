// The Kinova camera's parameters (kinova_camera.h), apart from its GStreamer driver so that a
// reader of camera settings (a study file's camera section) links without GStreamer.

#include <cmath>
#include <string>
#include <utility>

#include "palpate/core/error.h"
#include "palpate/core/scene.h"
#include "palpate/hardware/kinova_camera.h"

namespace palpate::hw {

void KinovaCameraParams::validate() const {
  auto bad = [](const std::string& field, const std::string& value, const std::string& range) {
    return Error("kinova camera: " + field + " = " + value + " is invalid; " + range);
  };
  for (const auto& [field, url] :
       {std::pair<const char*, const std::string&>{"color_url", color_url},
        {"depth_url", depth_url}}) {
    if (url.rfind("rtsp://", 0) != 0 || url.size() <= 7) {
      throw bad(field, "'" + url + "'", "give an rtsp://HOST[:PORT]/PATH URL");
    }
  }
  if (!(timeout_s > 0 && timeout_s <= 600)) {
    throw bad("timeout_s", std::to_string(timeout_s), "it must be in (0, 600] s");
  }
  if (!(sync_tolerance_s > 0 && sync_tolerance_s <= 10)) {
    throw bad("sync_tolerance_s", std::to_string(sync_tolerance_s), "it must be in (0, 10] s");
  }
  if (frames < 1 || frames > 100) {
    throw bad("frames", std::to_string(frames), "average 1 to 100 depth frames");
  }
  if (latency_ms < 0 || latency_ms > 10000) {
    throw bad("latency_ms", std::to_string(latency_ms), "it must be in [0, 10000] ms");
  }
  if (transport != "auto" && transport != "tcp" && transport != "udp") {
    throw bad("transport", "'" + transport + "'", "use auto, tcp or udp");
  }
  validateCalibration(calibration, "kinova camera: calibration");
  if (base_from_camera) validatePose(*base_from_camera, "kinova camera: base_from_camera");
}

KinovaCameraParams kinovaCameraParams(const std::string& host) {
  std::string h = host;
  if (h.rfind("rtsp://", 0) == 0) h = h.substr(7);
  while (!h.empty() && h.back() == '/') h.pop_back();
  if (h.empty() || h.find("://") != std::string::npos || h.find('/') != std::string::npos) {
    throw Error("kinova camera: '" + host +
                "' is not a camera host; give rtsp://HOST[:PORT] (the arm's IP address, e.g. "
                "rtsp://192.168.1.10)");
  }
  KinovaCameraParams p;
  p.color_url = "rtsp://" + h + "/color";
  p.depth_url = "rtsp://" + h + "/depth";
  return p;
}

}  // namespace palpate::hw

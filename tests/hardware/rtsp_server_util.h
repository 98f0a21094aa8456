#pragma once

// A stand-in for the Kinova vision module: a GStreamer RTSP server on 127.0.0.1 (a free port)
// serving /color (H.264 of a rendered colour image) and /depth (Z16 in rtpgstpay, the device's
// payloader) of one known scene: a table plane 0.5 m in front of the depth sensor and a box on it.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "palpate/hardware/kinova_camera.h"

namespace palpate::testing {

// The scene in the depth sensor's optical frame (z forward, metres).
struct BoxScene {
  double table_z = 0.5;  // the table plane z = table_z
  // The box, 10 x 8 x 10 cm, off the optical axis so that two of its sides are seen too.
  Eigen::Vector3d box_min{0.10, 0.03, 0.40};
  Eigen::Vector3d box_max{0.20, 0.11, 0.5};
  CameraCalibration calibration;
  std::uint8_t top[3] = {220, 40, 40};   // the box's top face
  std::uint8_t side[3] = {110, 30, 30};  // its sides
};

enum class Surface { kNone, kTable, kBoxTop, kBoxSide };

// Ray from the origin through (dx, dy, 1) in a frame where the scene is shifted by `offset`:
// the depth z of the first hit and what was hit.
Surface castRay(const BoxScene& scene, const Eigen::Vector3d& offset, double dx, double dy,
                double& z);

hw::DepthFrame renderDepth(const BoxScene& scene);  // Z16 millimetres, the true z rounded
hw::ColorFrame renderColor(const BoxScene& scene);  // RGB, a grey checker table

class RtspTestServer {
 public:
  // Starts serving at `fps` frames per second; port 0 = a free one. `gray8_depth`: the depth
  // stream in 8-bit grey (a misconfigured device) instead of Z16. Throws std::runtime_error.
  explicit RtspTestServer(const BoxScene& scene, int fps = 10, int port = 0,
                          bool gray8_depth = false);
  ~RtspTestServer();
  RtspTestServer(const RtspTestServer&) = delete;
  RtspTestServer& operator=(const RtspTestServer&) = delete;

  int port() const;
  std::string url() const { return "rtsp://127.0.0.1:" + std::to_string(port()); }
  // Stops serving and drops every client (what the device does when it goes away).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpate::testing

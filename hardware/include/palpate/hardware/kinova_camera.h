#pragma once

// The Kinova vision module on the Gen3's wrist (an Intel RealSense D410 inside), streamed over
// RTSP/RTP from the arm's base: colour as H.264 on rtsp://HOST/color, depth as Z16 (16-bit
// millimetres, little-endian grey, 480 x 270) in GStreamer's own RTP payload on
// rtsp://HOST/depth. This driver opens the same pipelines as Kinova's ROS driver, on GStreamer
// from Debian; docs/camera.md says how a capture is made and how faults are reported.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "palpate/hardware/camera.h"

namespace palpate::hw {

struct KinovaCameraParams {
  std::string color_url;  // rtsp://HOST[:PORT]/color
  std::string depth_url;  // rtsp://HOST[:PORT]/depth
  // Intrinsics of both streams and the depth-to-colour offset (core's camera model,
  // camera_file.h); defaults: Kinova's calibration. A camera file or a study's camera section
  // overrides it.
  CameraCalibration calibration;
  int latency_ms = 30;            // rtspsrc jitter buffer (ms), as Kinova's driver
  double timeout_s = 5.0;         // no frame within this (s) is a fault; > 0
  double sync_tolerance_s = 0.1;  // colour frame at most this far in time from the depth (s)
  int frames = 1;                 // depth frames averaged per capture (a pixel missing in any
                                  // frame is missing), [1, 100]
  // "tcp", "udp" or "auto" (rtspsrc's default: UDP, then TCP).
  std::string transport = "auto";
  // Camera pose in the robot base (wrist extrinsics x the arm pose); attached to each capture.
  std::optional<Pose> base_from_camera;

  // Throws palpate::Error naming the field, its value and the range.
  void validate() const;
};

// The URLs of a host: "rtsp://HOST[:PORT]" (or just HOST) -> rtsp://HOST[:PORT]/color, /depth.
// Throws palpate::Error for an empty host or another scheme.
KinovaCameraParams kinovaCameraParams(const std::string& host);

// One depth and one colour frame as they come off the streams.
struct DepthFrame {
  int width = 0, height = 0;
  std::vector<std::uint16_t> mm;  // row-major, 0 = no return
  TimePoint stamp{};
};
struct ColorFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel
  TimePoint stamp{};
};

// Registration of depth into colour: every depth pixel (u, v) with a return z gives the point
// ((u - cx) z / fx, (v - cy) z / fy, z) in the depth frame (the ray undistorted first when the
// depth stream has distortion), coloured by the colour pixel it projects to after the offset
// (nearest pixel, through the colour stream's distortion; black when outside the colour image). The result is organized like
// the depth image (NaN where there is no return or the return is outside [min_range, max_range]).
// Throws palpate::Error when the frame sizes do not match the calibration.
CloudPtr registerDepthToColor(const DepthFrame& depth, const ColorFrame& color,
                              const CameraCalibration& calibration);

// What is wrong with frames of `format` (GStreamer's name: "GRAY8"), width x height from `url`
// against the expected format (`format_ok`) and size; "" when nothing is. The remedy follows the
// fault: another format is the wrong stream or device setting, another size the calibration's.
std::string frameFormatProblem(const std::string& url, bool depth, const std::string& format,
                               bool format_ok, int width, int height, int want_width,
                               int want_height);

// Averages depth frames pixel by pixel (a pixel missing in any frame is missing).
DepthFrame averageDepth(const std::vector<DepthFrame>& frames);

// The DepthCamera over GStreamer. configure() checks the params, activate() opens both streams,
// capture() waits for `frames` new depth frames and the colour frame nearest in time to the last.
// A stream fault (unreachable, no frame within the timeout, server gone, wrong format) is
// returned as a failed Status naming the URL and the remedy; the streams are then closed and the
// next capture() reconnects, so the camera stays active (the device drops readers by itself).
class KinovaCamera final : public DepthCamera {
 public:
  KinovaCamera(KinovaCameraParams params, ClockPtr clock);
  ~KinovaCamera() override;

  Status capture(Capture& out) override;
  // The raw frames of the last successful capture (for camera.json stamps and tests).
  const DepthFrame& lastDepth() const { return last_depth_; }
  const ColorFrame& lastColor() const { return last_color_; }
  const KinovaCameraParams& params() const { return params_; }

 protected:
  Status onConfigure() override;
  Status onActivate() override;
  Status onDeactivate() override;
  void onError() override;

 private:
  struct Streams;
  Status open();
  void close();
  KinovaCameraParams params_;
  std::unique_ptr<Streams> streams_;
  DepthFrame last_depth_;
  ColorFrame last_color_;
};

// The camera file of a capture `shot` that `camera` made (its calibration, URLs, frames, stamps,
// pose and point counts), as `palpate capture` and the study's kinova perception write it.
CameraFile cameraFileOf(const KinovaCamera& camera, const Capture& shot);

}  // namespace palpate::hw

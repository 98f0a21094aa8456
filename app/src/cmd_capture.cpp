// palpate capture --camera rtsp://HOST --out DIR: one RGB-D capture from the Kinova wrist camera
// (docs/camera.md): capture.pcd (organized 480 x 270, RGB, camera frame) and camera.json
// (intrinsics, extrinsics, the camera pose when given, stamps), which `palpate segment` reads.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/camera_file.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/scene.h"
#include "palpate/hardware/kinova_camera.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;

struct CaptureOptions {
  std::string camera;
  std::string color_url, depth_url;
  std::string out;
  std::string calibration;  // a camera file whose calibration overrides the default (camera_file.h)
  std::string camera_pose;  // base_from_camera
  std::string arm_pose;     // base_from_tool, with wrist extrinsics tool_from_camera
  std::string wrist;
  int frames = 1;
  double timeout = 5.0;
  double sync_tolerance = 0.1;
  std::string transport = "auto";
};

void runCapture(const CaptureOptions& o) {
  hw::KinovaCameraParams p;
  if (!o.camera.empty()) p = hw::kinovaCameraParams(o.camera);
  if (!o.color_url.empty()) p.color_url = o.color_url;
  if (!o.depth_url.empty()) p.depth_url = o.depth_url;
  if (p.color_url.empty() || p.depth_url.empty()) {
    throw Error("no camera given: pass --camera rtsp://HOST, or both --color-url and --depth-url");
  }
  if (!o.calibration.empty()) p.calibration = readCameraFile(o.calibration).calibration;
  p.frames = o.frames;
  p.timeout_s = o.timeout;
  p.sync_tolerance_s = o.sync_tolerance;
  p.transport = o.transport;
  if (!o.camera_pose.empty()) p.base_from_camera = loadPose(o.camera_pose);
  if (!o.arm_pose.empty() || !o.wrist.empty()) {
    if (o.arm_pose.empty() || o.wrist.empty()) {
      throw Error(
          "--arm-pose and --wrist-extrinsics go together (base_from_camera = arm pose x "
          "wrist extrinsics); give both, or --camera-pose alone");
    }
    p.base_from_camera = loadPose(o.arm_pose) * loadPose(o.wrist);
  }
  p.validate();
  checkWritableFolder(o.out, "output");  // before the camera connects

  hw::KinovaCamera camera(p, hw::makeSteadyClock());
  hw::Status s = camera.bringUp();
  hw::Capture shot;
  if (s) s = camera.capture(shot);
  if (!s) {
    throw Error("capture failed (" + std::string(hw::toString(s.code)) + "): " + s.message);
  }
  ensureDirectory(o.out);
  const std::string pcd = (fs::path(o.out) / "capture.pcd").string();
  saveCloud(pcd, *shot.cloud);
  const CameraFile file = hw::cameraFileOf(camera, shot);
  writeCameraFile((fs::path(o.out) / "camera.json").string(), file);
  const double sync_ms = (*file.color_stamp_s - *file.depth_stamp_s) * 1e3;
  camera.deactivate();
  std::cout << "captured " << countFinite(*shot.cloud) << " of " << shot.cloud->size()
            << " points (" << p.frames << " depth frame(s), colour " << sync_ms << " ms from depth) -> "
            << pcd << "\n";
}

const RegisterCommand kRegister("capture", [](CLI::App& parent) {
  auto o = std::make_shared<CaptureOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "capture", "One RGB-D capture from the Kinova Gen3 wrist camera (RTSP) to capture.pcd");
  cmd->add_option("--camera", o->camera, "The arm's camera host: rtsp://HOST[:PORT]");
  cmd->add_option("--color-url", o->color_url, "Colour stream URL (default rtsp://HOST/color)");
  cmd->add_option("--depth-url", o->depth_url, "Depth stream URL (default rtsp://HOST/depth)");
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--frames", o->frames, "Depth frames averaged (1-100)")
      ->check(wholeNumberIn(1, 100, "--frames"))
      ->capture_default_str();
  cmd->add_option("--timeout", o->timeout, "Seconds to wait for frames (0.1-600)")
      ->check(numberIn(0.1, 600.0, "--timeout"))
      ->capture_default_str();
  cmd->add_option("--sync-tolerance", o->sync_tolerance,
                  "Largest time between the depth and the colour frame (0.001-10 s)")
      ->check(numberIn(0.001, 10.0, "--sync-tolerance"))
      ->capture_default_str();
  cmd->add_option("--transport", o->transport, "RTSP transport: auto, tcp or udp")
      ->check(CLI::IsMember({"auto", "tcp", "udp"}))
      ->capture_default_str();
  cmd->add_option("--calibration", o->calibration,
                  "Camera file (camera.json format) overriding Kinova's default calibration")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera-pose", o->camera_pose, "base_from_camera (4x4 row-major, text/JSON)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--arm-pose", o->arm_pose, "base_from_tool of the arm at the capture (4x4)")
      ->check(CLI::ExistingFile)
      ->excludes("--camera-pose");
  cmd->add_option("--wrist-extrinsics", o->wrist, "tool_from_camera of the wrist camera (4x4)")
      ->check(CLI::ExistingFile)
      ->excludes("--camera-pose");
  cmd->callback([o] { runCapture(*o); });
});

}  // namespace
}  // namespace palpate::app

// The Kinova wrist camera over RTSP, against a GStreamer RTSP server on 127.0.0.1 serving a known
// scene (rtsp_server_util.h); and `palpate capture` + `palpate segment` on what it captures.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli_runner.h"
#include "palpate/core/camera_file.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/hardware/kinova_camera.h"
#include "rtsp_server_util.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using testing::BoxScene;
using testing::RtspTestServer;
using testing::Surface;

// Largest distance (m) between a captured point and the scene's true surface point at its pixel,
// and the number of pixels where one has a point and the other not.
struct GeometryCheck {
  double max_error = 0;
  int missing = 0;
  int points = 0;
};
GeometryCheck checkGeometry(const Cloud& cloud, const BoxScene& scene) {
  const auto& k = scene.calibration.depth;
  GeometryCheck out;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const PointT& p = cloud.at(u, v);
      double z = 0;
      const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy;
      testing::castRay(scene, Eigen::Vector3d::Zero(), dx, dy, z);
      if (!std::isfinite(p.z)) {
        ++out.missing;
        continue;
      }
      ++out.points;
      const Eigen::Vector3d truth(dx * z, dy * z, z);
      out.max_error = std::max(out.max_error, (p.getVector3fMap().cast<double>() - truth).norm());
    }
  }
  return out;
}

// Pixels coloured as the box top against pixels whose point the colour camera sees on the box
// top: every disagreement must lie within one depth pixel of the top's outline (registration
// within 1 pixel).
struct RegistrationCheck {
  int top_pixels = 0, red_pixels = 0, agree = 0, off_by_more = 0;
};
RegistrationCheck checkRegistration(const Cloud& cloud, const BoxScene& scene) {
  const auto& k = scene.calibration.depth;
  const auto& c = scene.calibration.color;
  const Eigen::Vector3d offset = scene.calibration.depth_in_color;
  // Expected: what the colour camera sees where the pixel's true point projects (so a table point
  // that the box hides from the colour camera is expected to be coloured as the box).
  std::vector<int> top(k.width * k.height, 0), red(k.width * k.height, 0);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      double z = 0;
      const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy;
      testing::castRay(scene, Eigen::Vector3d::Zero(), dx, dy, z);
      const Eigen::Vector3d q = Eigen::Vector3d(dx * z, dy * z, z) + offset;
      const double uc = c.fx * q.x() / q.z() + c.cx, vc = c.fy * q.y() / q.z() + c.cy;
      double zc = 0;
      top[v * k.width + u] = testing::castRay(scene, offset, (uc - c.cx) / c.fx, (vc - c.cy) / c.fy,
                                              zc) == Surface::kBoxTop;
      const PointT& p = cloud.at(u, v);
      red[v * k.width + u] = p.r > 150 && p.g < 90 && p.b < 90;
    }
  }
  RegistrationCheck out;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int i = v * k.width + u;
      out.top_pixels += top[i];
      out.red_pixels += red[i];
      if (top[i] == red[i]) {
        out.agree += top[i];
        continue;
      }
      // A pixel in one set and not the other: the other set must be within 1 pixel.
      bool near = false;
      for (int dv = -1; dv <= 1 && !near; ++dv) {
        for (int du = -1; du <= 1 && !near; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= k.width || vv >= k.height) continue;
          near = top[vv * k.width + uu] == red[i];
        }
      }
      out.off_by_more += !near;
    }
  }
  return out;
}

hw::KinovaCameraParams cameraParams(const std::string& url) {
  hw::KinovaCameraParams p = hw::kinovaCameraParams(url);
  p.timeout_s = 10.0;  // generous: the test machine is shared; failures report, not hang
  // The test's colour stream is software-encoded H.264 at 10 fps on a shared machine: it arrives
  // about 0.15 s after the depth frame of the same instant (measured). The scene is static.
  p.sync_tolerance_s = 0.5;
  return p;
}

TEST(KinovaRegistration, ReproducesTheSceneAndItsColourWithoutNetwork) {
  const BoxScene scene;
  const CloudPtr cloud = hw::registerDepthToColor(testing::renderDepth(scene),
                                                  testing::renderColor(scene), scene.calibration);
  ASSERT_EQ(cloud->width, 480u);
  ASSERT_EQ(cloud->height, 270u);
  const GeometryCheck g = checkGeometry(*cloud, scene);
  EXPECT_EQ(g.missing, 0);
  EXPECT_LT(g.max_error, 0.001);  // Z16 rounds to the millimetre
  const RegistrationCheck r = checkRegistration(*cloud, scene);
  EXPECT_GT(r.top_pixels, 1000);
  EXPECT_EQ(r.off_by_more, 0);
  // Without the depth-to-colour offset the colour lands 19.5 mm (about 16 pixels) off.
  CameraCalibration wrong = scene.calibration;
  wrong.depth_in_color.setZero();
  const CloudPtr shifted =
      hw::registerDepthToColor(testing::renderDepth(scene), testing::renderColor(scene), wrong);
  EXPECT_GT(checkRegistration(*shifted, scene).off_by_more, 100);
}

TEST(KinovaRegistration, RefusesFramesOfAnotherSize) {
  const BoxScene scene;
  CameraCalibration cal = scene.calibration;
  cal.depth.width = 640;
  try {
    hw::registerDepthToColor(testing::renderDepth(scene), testing::renderColor(scene), cal);
    FAIL() << "a 480-wide depth frame was registered with a 640-wide calibration";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("480 x 270"), std::string::npos) << e.what();
  }
}

TEST(KinovaCameraParams, ChecksTheHostAndTheRanges) {
  EXPECT_EQ(hw::kinovaCameraParams("rtsp://10.0.0.7").depth_url, "rtsp://10.0.0.7/depth");
  EXPECT_EQ(hw::kinovaCameraParams("10.0.0.7:8554").color_url, "rtsp://10.0.0.7:8554/color");
  EXPECT_THROW(hw::kinovaCameraParams("http://10.0.0.7"), Error);
  EXPECT_THROW(hw::kinovaCameraParams(""), Error);
  hw::KinovaCameraParams p = hw::kinovaCameraParams("rtsp://h");
  p.frames = 0;
  EXPECT_THROW(p.validate(), Error);
  p.frames = 1;
  p.timeout_s = 0;
  EXPECT_THROW(p.validate(), Error);
}

TEST(KinovaCamera, CapturesTheSceneOverRtsp) {
  const BoxScene scene;
  RtspTestServer server(scene);
  hw::KinovaCameraParams params = cameraParams(server.url());
  params.frames = 3;
  hw::KinovaCamera camera(params, hw::makeSteadyClock());
  ASSERT_TRUE(camera.bringUp()) << camera.lastFault().message;
  hw::Capture shot;
  const hw::Status s = camera.capture(shot);
  ASSERT_TRUE(s) << s.message;
  ASSERT_TRUE(shot.cloud);
  ASSERT_EQ(shot.cloud->width, 480u);
  ASSERT_EQ(shot.cloud->height, 270u);
  const GeometryCheck g = checkGeometry(*shot.cloud, scene);
  EXPECT_EQ(g.missing, 0);
  EXPECT_LT(g.max_error, 0.002) << "geometry within 2 mm at 0.5 m";
  const RegistrationCheck r = checkRegistration(*shot.cloud, scene);
  EXPECT_GT(r.agree, r.top_pixels * 9 / 10);
  EXPECT_EQ(r.off_by_more, 0) << r.red_pixels << " red pixels, " << r.top_pixels << " on the top";
  EXPECT_EQ(camera.lastColor().width, 1280);
  EXPECT_EQ(camera.deactivate().code, hw::FaultCode::kNone);
}

TEST(KinovaCamera, ServerGoneIsADeviceErrorAndTheNextCaptureReconnects) {
  const BoxScene scene;
  auto server = std::make_unique<RtspTestServer>(scene);
  const int port = server->port();
  hw::KinovaCameraParams params = cameraParams(server->url());
  params.timeout_s = 3.0;
  hw::KinovaCamera camera(params, hw::makeSteadyClock());
  ASSERT_TRUE(camera.bringUp()) << camera.lastFault().message;
  hw::Capture shot;
  hw::Status s = camera.capture(shot);
  ASSERT_TRUE(s) << s.message;
  server->stop();
  s = camera.capture(shot);
  ASSERT_FALSE(s) << "a capture succeeded with the server stopped";
  EXPECT_NE(s.message.find("rtsp://127.0.0.1:" + std::to_string(port)), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("next capture reconnects"), std::string::npos) << s.message;
  EXPECT_TRUE(camera.active());
  server = std::make_unique<RtspTestServer>(scene, 10, port);
  s = camera.capture(shot);
  ASSERT_TRUE(s) << s.message;
  EXPECT_LT(checkGeometry(*shot.cloud, scene).max_error, 0.002);
}

TEST(KinovaCamera, AWrongUrlFailsWithinTheTimeoutNamingIt) {
  const BoxScene scene;
  RtspTestServer server(scene);
  hw::KinovaCameraParams params = cameraParams(server.url());
  params.depth_url = server.url() + "/no_such_stream";
  params.timeout_s = 3.0;
  hw::KinovaCamera camera(params, hw::makeSteadyClock());
  hw::Status s = camera.bringUp();
  hw::Capture shot;
  if (s) s = camera.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message.find(params.depth_url), std::string::npos) << s.message;

  // Nothing listening at all.
  int free_port = 0;
  {
    RtspTestServer probe(scene);
    free_port = probe.port();
  }
  hw::KinovaCamera nobody(cameraParams("rtsp://127.0.0.1:" + std::to_string(free_port)),
                          hw::makeSteadyClock());
  s = nobody.bringUp();
  if (s) s = nobody.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message.find("rtsp://127.0.0.1:" + std::to_string(free_port)), std::string::npos)
      << s.message;
}

TEST(KinovaCamera, AFrameOfTheWrongFormatIsRefused) {
  const BoxScene scene;
  RtspTestServer server(scene);
  hw::KinovaCameraParams params = cameraParams(server.url());
  params.calibration.depth.width = 640;
  params.calibration.depth.height = 480;
  hw::KinovaCamera camera(params, hw::makeSteadyClock());
  ASSERT_TRUE(camera.bringUp()) << camera.lastFault().message;
  hw::Capture shot;
  const hw::Status s = camera.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.code, hw::FaultCode::kDeviceFault) << s.message;
  EXPECT_NE(s.message.find("480 x 270"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find(params.depth_url), std::string::npos) << s.message;
}

TEST(CaptureCommand, WritesACaptureThatSegmentFindsTheBoxIn) {
  const BoxScene scene;
  RtspTestServer server(scene);
  const testing::TempDir tmp("palpate-kinova-cli");
  const fs::path dir = tmp.fsPath();
  const auto cap =
      testing::runCli("capture --camera " + server.url() + " --out " + (dir / "cap").string() +
                      " --frames 2 --timeout 10 --sync-tolerance 0.5");
  ASSERT_EQ(cap.code, 0) << cap.output;
  ASSERT_TRUE(fs::exists(dir / "cap" / "capture.pcd")) << cap.output;
  const LoadedCloud loaded = loadCloud((dir / "cap" / "capture.pcd").string());
  EXPECT_EQ(loaded.cloud->width, 480u);
  EXPECT_EQ(loaded.cloud->height, 270u);
  EXPECT_TRUE(loaded.has_color);
  EXPECT_LT(checkGeometry(*loaded.cloud, scene).max_error, 0.002);
  EXPECT_EQ(checkRegistration(*loaded.cloud, scene).off_by_more, 0);
  const auto cam = testing::readJsonFile((dir / "cap" / "camera.json").string());
  EXPECT_EQ(cam["depth"]["width"], 480);
  EXPECT_NEAR(cam["color"]["fx"].get<double>(), 1297.673, 1e-9);
  EXPECT_EQ(cam["frames"], 2);
  EXPECT_TRUE(cam["base_from_camera"].is_null()) << "no pose was given";

  const auto seg = testing::runCli("segment " + (dir / "cap" / "capture.pcd").string() + " --out " +
                                   (dir / "seg").string());
  ASSERT_EQ(seg.code, 0) << seg.output;
  const auto summary = testing::readJsonFile((dir / "seg" / "summary.json").string());
  ASSERT_GE(summary["objects"].size(), 1u) << seg.output;
  const int ooi = summary["object_of_interest"];
  ASSERT_GE(ooi, 0);
  // The box: 10 x 8 cm footprint, 10 cm tall, of which segment keeps what stands clear of the
  // table's band (about 8 cm; measured 9.9 x 7.9 x 7.9 cm on the synthetic capture).
  std::vector<double> extent = summary["objects"][ooi]["extent"].get<std::vector<double>>();
  std::sort(extent.begin(), extent.end());
  EXPECT_NEAR(extent[0], 0.08, 0.01);
  EXPECT_NEAR(extent[1], 0.08, 0.01);
  EXPECT_NEAR(extent[2], 0.10, 0.01);
}

TEST(CaptureCommand, AnUnreachableCameraExitsWithTheUrl) {
  const testing::TempDir tmp("palpate-kinova-cli-bad");
  const fs::path dir = tmp.fsPath();
  int free_port = 0;
  {
    RtspTestServer probe{BoxScene{}};
    free_port = probe.port();
  }
  const std::string url = "rtsp://127.0.0.1:" + std::to_string(free_port);
  const auto r = testing::runCli("capture --camera " + url + " --out " + (dir / "c").string() +
                                 " --timeout 2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(url + "/"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "c" / "capture.pcd"));
}

// The capture's own flags are range-checked before anything connects (exit 2 with the range).
TEST(CaptureCommand, FlagsOutOfRangeExitTwoNamingTheRange) {
  const testing::TempDir tmp("palpate-kinova-flags");
  const std::string out = " --out " + (tmp.fsPath() / "c").string();
  for (const char* flags : {"--frames 0", "--frames 101", "--frames 2.5", "--timeout 0",
                            "--timeout nan", "--sync-tolerance -1", "--transport http"}) {
    const auto r =
        testing::runCli(std::string("capture --camera rtsp://127.0.0.1:9 ") + flags + out);
    EXPECT_EQ(r.code, 2) << flags << ": " << r.output;
    EXPECT_NE(r.output.find(std::string(flags).substr(0, std::string(flags).find(' '))),
              std::string::npos)
        << flags << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(tmp.fsPath() / "c"));
}

// --calibration reads a camera file through core's reader: a malformed one is refused before
// anything connects, with the file, the field and the remedy; a good one is what camera.json says
// was used.
TEST(CaptureCommand, ACalibrationFileIsReadByTheCameraFileReader) {
  const testing::TempDir tmp("palpate-kinova-cal");
  const fs::path dir = tmp.fsPath();
  std::ofstream(dir / "bad.json") << R"({"depth": {"width": 480, "height": 270, "fx": 360,
                                         "fy": 360, "cx": 240}})";
  const auto r = testing::runCli("capture --camera rtsp://127.0.0.1:9 --calibration " +
                                 (dir / "bad.json").string() + " --out " + (dir / "c").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("depth.cy"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("docs/camera.md"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "c"));

  // A capture's own camera.json, edited, calibrates the next capture.
  const BoxScene scene;
  RtspTestServer server(scene);
  CameraFile cal;
  cal.calibration.depth_in_color = Eigen::Vector3d(-0.0195, -0.005, 0.0);
  cal.calibration.max_range = 0.45;  // only the box top is nearer than this
  writeCameraFile((dir / "cal.json").string(), cal);
  const auto ok = testing::runCli("capture --camera " + server.url() + " --calibration " +
                                  (dir / "cal.json").string() + " --out " + (dir / "d").string() +
                                  " --timeout 10 --sync-tolerance 0.5");
  ASSERT_EQ(ok.code, 0) << ok.output;
  const CameraFile used = readCameraFile((dir / "d" / "camera.json").string());
  EXPECT_DOUBLE_EQ(used.calibration.max_range, 0.45);
  const LoadedCloud loaded = loadCloud((dir / "d" / "capture.pcd").string());
  std::size_t far = 0;
  for (const auto& p : loaded.cloud->points) far += std::isfinite(p.z) && p.z > 0.4505;
  EXPECT_EQ(far, 0u);
  EXPECT_GT(used.finite_points, 1000u);
}

}  // namespace
}  // namespace palpate

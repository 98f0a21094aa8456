// The camera model and the camera file (camera_file.h): Kinova's defaults, the round trip,
// partial files as overrides, malformed files refused with the file and the field, and the
// distortion model's projection and its inverse.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "palpate/core/camera_file.h"
#include "palpate/core/error.h"
#include "temp_dir.h"

namespace palpate {
namespace {

using ::testing::HasSubstr;

std::string errorOf(const std::string& path) {
  try {
    readCameraFile(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CameraFile, DefaultsAreKinovasCalibration) {
  const CameraCalibration c;
  EXPECT_EQ(c.depth.width, 480);
  EXPECT_EQ(c.depth.height, 270);
  EXPECT_DOUBLE_EQ(c.depth.fx, 360.013);
  EXPECT_DOUBLE_EQ(c.depth.cy, 137.922);
  EXPECT_EQ(c.color.width, 1280);
  EXPECT_DOUBLE_EQ(c.color.fy, 1298.631);
  EXPECT_DOUBLE_EQ(c.color.cx, 620.914);
  EXPECT_FALSE(c.color.hasDistortion());
  EXPECT_DOUBLE_EQ(c.depth_in_color.x(), -0.0195);
  EXPECT_DOUBLE_EQ(c.depth_in_color.y(), -0.005);
}

TEST(CameraFile, RoundTripsEveryField) {
  const testing::TempDir dir("palpate-camera-file");
  CameraFile f;
  f.calibration.depth.fx = 361.25;
  f.calibration.color.distortion = {0.1, -0.02, 0.001, -0.002, 0.003};
  f.calibration.depth_in_color = Eigen::Vector3d(-0.02, -0.004, 0.001);
  f.calibration.min_range = 0.2;
  f.calibration.max_range = 2.5;
  f.color_url = "rtsp://10.0.0.7/color";
  f.depth_url = "rtsp://10.0.0.7/depth";
  f.frames = 4;
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.1, -0.4, 0.5);
  f.base_from_camera = pose;
  f.depth_stamp_s = 12.5;
  f.color_stamp_s = 12.52;
  f.points = 129600;
  f.finite_points = 120000;
  f.software = "palpate test";
  writeCameraFile(dir / "camera.json", f);
  const CameraFile g = readCameraFile(dir / "camera.json");
  EXPECT_DOUBLE_EQ(g.calibration.depth.fx, 361.25);
  EXPECT_EQ(g.calibration.color.distortion, f.calibration.color.distortion);
  EXPECT_TRUE(g.calibration.depth_in_color.isApprox(f.calibration.depth_in_color));
  EXPECT_DOUBLE_EQ(g.calibration.min_range, 0.2);
  EXPECT_DOUBLE_EQ(g.calibration.max_range, 2.5);
  EXPECT_EQ(g.color_url, f.color_url);
  EXPECT_EQ(g.depth_url, f.depth_url);
  EXPECT_EQ(g.frames, 4);
  ASSERT_TRUE(g.base_from_camera.has_value());
  EXPECT_TRUE(g.base_from_camera->isApprox(pose, 1e-12));
  EXPECT_DOUBLE_EQ(*g.depth_stamp_s, 12.5);
  EXPECT_DOUBLE_EQ(*g.color_stamp_s, 12.52);
  EXPECT_EQ(g.points, 129600u);
  EXPECT_EQ(g.finite_points, 120000u);
  EXPECT_EQ(g.software, "palpate test");
}

TEST(CameraFile, APartialFileOverridesOnlyWhatItGives) {
  const testing::TempDir dir("palpate-camera-file");
  std::ofstream(dir / "cal.json")
      << R"({"color": {"width": 1280, "height": 720, "fx": 1300, "fy": 1301, "cx": 640,
               "cy": 360, "distortion": "none"}})";
  const CameraFile f = readCameraFile(dir / "cal.json");
  EXPECT_DOUBLE_EQ(f.calibration.color.fx, 1300);
  EXPECT_DOUBLE_EQ(f.calibration.depth.fx, 360.013);  // Kinova's
  EXPECT_FALSE(f.base_from_camera.has_value());
}

TEST(CameraFile, RefusesAMalformedFileNamingTheFileAndTheField) {
  const testing::TempDir dir("palpate-camera-file");
  const auto bad = [&](const std::string& text) {
    const std::string path = dir / "bad.json";
    std::ofstream(path) << text;
    return errorOf(path);
  };
  std::string e = bad(R"({"depth": {"width": 480, "height": 270, "fx": 360, "fy": 360, "cx": 1}})");
  EXPECT_THAT(e, HasSubstr("bad.json"));
  EXPECT_THAT(e, HasSubstr("field 'depth.cy'"));
  EXPECT_THAT(e, HasSubstr("missing"));
  EXPECT_THAT(e, HasSubstr("docs/camera.md"));  // the remedy
  e = bad(R"({"color": {"width": 1280, "height": 720, "fx": "big", "fy": 1, "cx": 1, "cy": 1}})");
  EXPECT_THAT(e, HasSubstr("field 'color.fx'"));
  e = bad(R"({"color": {"width": 1280, "height": 720, "fx": 0, "fy": 1, "cx": 1, "cy": 1}})");
  EXPECT_THAT(e, HasSubstr("fx = 0"));
  e = bad(R"({"color": {"width": 12.5, "height": 720, "fx": 1, "fy": 1, "cx": 1, "cy": 1}})");
  EXPECT_THAT(e, HasSubstr("color.width"));
  e = bad(R"({"depth_in_color_m": [0, 0]})");
  EXPECT_THAT(e, HasSubstr("field 'depth_in_color_m'"));
  e = bad(R"({"format": "palpate camera 2"})");
  EXPECT_THAT(e, HasSubstr("field 'format'"));
  e = bad(R"({"focal": 3})");
  EXPECT_THAT(e, HasSubstr("field 'focal'"));
  EXPECT_THAT(e, HasSubstr("known: format"));
  e = bad(R"({"base_from_camera": [1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]})");
  EXPECT_THAT(e, HasSubstr("base_from_camera"));
  e = bad(R"({"color": {"width": 1280, "height": 720, "fx": 1, "fy": 1, "cx": 1, "cy": 1,
              "distortion": [0.1, 0.2]}})");
  EXPECT_THAT(e, HasSubstr("color.distortion"));
  e = bad(R"({"depth": {"width": 480, "height": 270, "fx": 360, "fy": 360, "cx": 1, "cy": 1,
              "min_range_m": 2, "max_range_m": 1}})");
  EXPECT_THAT(e, HasSubstr("max_range_m"));
  e = bad("[1, 2]");
  EXPECT_THAT(e, HasSubstr("not a JSON object"));
  e = bad("{");
  EXPECT_THAT(e, HasSubstr("bad.json"));
}

TEST(CameraIntrinsics, TheRayInvertsTheDistortedProjection) {
  CameraIntrinsics k = kinovaColorIntrinsics();
  k.distortion = {-0.05, 0.02, 0.001, -0.0015, 0.004};
  double worst = 0;
  for (double x : {-0.4, -0.1, 0.0, 0.2, 0.45}) {
    for (double y : {-0.25, 0.0, 0.1, 0.3}) {
      const Eigen::Vector2d uv = k.project(Eigen::Vector3d(x, y, 1.0));
      const Eigen::Vector2d r = k.ray(uv.x(), uv.y());
      worst = std::max(worst, (r - Eigen::Vector2d(x, y)).norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  // And it is a distortion: the corner moves by pixels.
  const CameraIntrinsics plain = kinovaColorIntrinsics();
  EXPECT_GT((k.project({0.45, 0.3, 1}) - plain.project({0.45, 0.3, 1})).norm(), 5.0);
}

}  // namespace
}  // namespace palpate

// The convexity cut of scene preparation (docs/method.md "Preprocessing"): objects in contact come
// apart, while a cup's inside and a mug's handle stay with their object.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/core/scene.h"
#include "synthetic_scene.h"

namespace palpate {
namespace {

using testing::addPoint;
using testing::makeBox;
using testing::makeCylinder;
using testing::SyntheticObject;
using testing::SyntheticScene;

constexpr double kStep = 0.002;  // sampling of the synthetic surfaces (m)

SyntheticScene tableOnly() {
  SyntheticScene scene;
  for (double x = -0.4; x <= 0.4; x += 0.004)
    for (double y = -0.3; y <= 0.3; y += 0.004) scene.table.emplace_back(x, y, 0.0);
  return scene;
}

// An open cup: outer wall, rim, inner wall and inner bottom (normals into the cup), no handle.
SyntheticObject makeCup(double cx, double cy, double radius, double height, double wall) {
  SyntheticObject cup;
  const double inner = radius - wall;
  const int around = static_cast<int>(std::ceil(2 * M_PI * radius / kStep));
  for (int k = 0; k < around; ++k) {
    const double a = 2 * M_PI * k / around;
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
    for (double h = kStep; h < height; h += kStep) {
      addPoint(cup, Eigen::Vector3d(cx, cy, h) + radius * radial, radial);
      if (h > wall) addPoint(cup, Eigen::Vector3d(cx, cy, h) + inner * radial, -radial);
    }
    for (double r = inner; r <= radius; r += kStep) {
      addPoint(cup, Eigen::Vector3d(cx, cy, height) + r * radial, Eigen::Vector3d::UnitZ());
    }
  }
  testing::addDisk(cup, cx, cy, inner, wall, kStep);  // the inner bottom
  return cup;
}

// A mug: a closed cylinder with a handle on its +x side, a half ring of square section (1 cm)
// that spans heights 2.5 to 8.5 cm and stands 3 cm off the body.
SyntheticObject makeMug(double cx, double cy) {
  const double radius = 0.04, height = 0.1;
  SyntheticObject mug = makeCylinder(cx, cy, radius, height, kStep);
  const double ring = 0.03, half = 0.005;
  const Eigen::Vector3d centre(cx + radius, cy, 0.055);
  for (double t = -M_PI / 2; t <= M_PI / 2; t += kStep / ring) {
    const Eigen::Vector3d out(std::cos(t), 0.0, std::sin(t));            // in the x-z plane
    for (double r = ring - half; r <= ring + half + 1e-9; r += kStep) {  // the two flat faces
      addPoint(mug, centre + r * out - half * Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY());
      addPoint(mug, centre + r * out + half * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY());
    }
    for (double y = -half; y <= half + 1e-9; y += kStep) {  // the outer and inner faces
      addPoint(mug, centre + (ring + half) * out + y * Eigen::Vector3d::UnitY(), out);
      addPoint(mug, centre + (ring - half) * out + y * Eigen::Vector3d::UnitY(), -out);
    }
  }
  return mug;
}

Pose cameraFacing(double azimuth_deg, double elevation_deg, double distance) {
  const double az = azimuth_deg * M_PI / 180, el = elevation_deg * M_PI / 180;
  const Eigen::Vector3d eye(distance * std::cos(el) * std::cos(az),
                            distance * std::cos(el) * std::sin(az), distance * std::sin(el));
  const Eigen::Vector3d z = (Eigen::Vector3d(0, 0, 0.06) - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Pose pose = Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

struct Seen {
  Cloud cloud;
  std::vector<int> labels;  // per point: 0 table, 1.. objects
};

// What a depth camera at world_from_camera sees of the scene: the surfaces that face it, less what
// nearer surfaces hide (a depth buffer of 2.5 mrad pixels, each point covering 3 x 3 of them),
// with 0.5 mm of noise.
Seen see(const SyntheticScene& scene, const Pose& world_from_camera) {
  std::mt19937_64 rng(1);
  std::vector<int> labels;
  const Cloud facing = testing::toCameraCloud(scene, world_from_camera, 0.0005, rng, &labels);
  constexpr double kPixel = 0.0025;  // rad
  constexpr int kSize = 800;         // pixels across: +-1 rad
  std::vector<float> depth(kSize * kSize, std::numeric_limits<float>::max());
  auto pixel = [&](const PointT& p, int& u, int& v) {
    u = static_cast<int>(std::floor(p.x / p.z / kPixel)) + kSize / 2;
    v = static_cast<int>(std::floor(p.y / p.z / kPixel)) + kSize / 2;
    return p.z > 0 && u >= 1 && v >= 1 && u < kSize - 1 && v < kSize - 1;
  };
  for (const auto& p : facing) {
    int u, v;
    if (!pixel(p, u, v)) continue;
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        float& d = depth[(v + dv) * kSize + (u + du)];
        d = std::min(d, p.z);
      }
  }
  Seen seen;
  for (std::size_t i = 0; i < facing.size(); ++i) {
    int u, v;
    if (!pixel(facing[i], u, v) || facing[i].z > depth[v * kSize + u] + 0.005f) continue;
    seen.cloud.push_back(facing[i]);
    seen.labels.push_back(labels[i]);
  }
  return seen;
}

// The synthetic object most of each found object's points come from, and the share they make.
std::vector<std::pair<int, double>> majorities(const Scene& scene, const std::vector<int>& labels) {
  std::vector<std::pair<int, double>> out;
  for (const auto& obj : scene.objects) {
    std::map<int, int> votes;
    for (int i : obj.indices) ++votes[labels[i]];
    std::pair<int, int> best{-1, 0};
    for (const auto& [label, n] : votes)
      if (n > best.second) best = {label, n};
    out.emplace_back(best.first, static_cast<double>(best.second) / obj.indices.size());
  }
  return out;
}

ScenePrep euclidean() {
  ScenePrep p;
  p.segmentation = ScenePrep::Segmentation::kEuclidean;
  return p;
}

TEST(Convexity, TwoCansInContactComeApartAndEuclideanJoinsThem) {
  SyntheticScene scene = tableOnly();
  scene.objects.push_back(makeCylinder(0.0, -0.035, 0.035, 0.12, kStep));
  scene.objects.push_back(makeCylinder(0.0, 0.033, 0.035, 0.16, kStep));
  for (double azimuth : {0.0, 10.0, -10.0}) {  // the seam in view
    SCOPED_TRACE("camera azimuth " + std::to_string(azimuth));
    const Seen seen = see(scene, cameraFacing(azimuth, 45, 0.7));
    EXPECT_EQ(prepareScene(seen.cloud, euclidean()).objects.size(), 1u);
    const Scene cut = prepareScene(seen.cloud);
    ASSERT_EQ(cut.objects.size(), 2u);
    const auto m = majorities(cut, seen.labels);
    EXPECT_NE(m[0].first, m[1].first);
    EXPECT_GT(m[0].second, 0.9);
    EXPECT_GT(m[1].second, 0.9);
    EXPECT_GT(cut.timings.convexity_ms, 0.0);
    EXPECT_EQ(cut.clusters, 1u);
  }
}

TEST(Convexity, ACupWithItsInsideInViewIsOneObject) {
  SyntheticScene scene = tableOnly();
  scene.objects.push_back(makeCup(0.0, 0.0, 0.045, 0.09, 0.004));
  for (double elevation : {45.0, 60.0, 75.0}) {
    SCOPED_TRACE("camera elevation " + std::to_string(elevation));
    const Seen seen = see(scene, cameraFacing(20, elevation, 0.6));
    const Scene cut = prepareScene(seen.cloud);
    EXPECT_EQ(cut.objects.size(), 1u);
  }
}

TEST(Convexity, AMugsHandleStaysOnTheMug) {
  SyntheticScene scene = tableOnly();
  scene.objects.push_back(makeMug(0.0, 0.0));
  for (double azimuth : {-30.0, 0.0, 30.0, 60.0}) {
    SCOPED_TRACE("camera azimuth " + std::to_string(azimuth));
    const Pose world_from_camera = cameraFacing(azimuth, 45, 0.6);
    const Seen seen = see(scene, world_from_camera);
    ScenePrep p;
    p.base_from_camera = world_from_camera;  // the base frame is the world's: the handle is +x
    const Scene cut = prepareScene(seen.cloud, p);
    ASSERT_EQ(cut.objects.size(), 1u);
    EXPECT_GT(cut.objects[0].max.x(), 0.07);  // the handle reaches x = 7.5 cm, the body 4 cm
  }
}

// A tall can seen behind a box that hides its foot: its lowest visible point is 9 cm up, so only
// the cluster, not the segment, can rest on the table.
TEST(Convexity, AnObjectWhoseFootIsHiddenBehindAnotherIsKept) {
  SyntheticScene scene = tableOnly();
  scene.objects.push_back(makeBox(0.0, -0.04, 0.12, 0.08, 0.1, kStep));
  SyntheticObject can = makeCylinder(0.0, 0.035, 0.035, 0.25, kStep);
  SyntheticObject upper;
  for (std::size_t i = 0; i < can.points.size(); ++i) {
    if (can.points[i].z() > 0.09) addPoint(upper, can.points[i], can.normals[i]);
  }
  scene.objects.push_back(upper);
  const Seen seen = see(scene, cameraFacing(-90, 30, 0.7));  // from -y: the box in front
  const Scene cut = prepareScene(seen.cloud);
  EXPECT_EQ(cut.floating_clusters, 0u);
  ASSERT_EQ(cut.objects.size(), 2u);
  const auto m = majorities(cut, seen.labels);
  EXPECT_NE(m[0].first, m[1].first);
  EXPECT_EQ(prepareScene(seen.cloud, euclidean()).objects.size(), 1u);
}

TEST(Convexity, BadParametersNameTheField) {
  SyntheticScene scene = tableOnly();
  scene.objects.push_back(makeCylinder(0.0, 0.0, 0.035, 0.12, kStep));
  const Seen seen = see(scene, cameraFacing(0, 45, 0.7));
  auto expectError = [&](const ScenePrep& p, const std::string& field) {
    try {
      prepareScene(seen.cloud, p);
      ADD_FAILURE() << "expected an error naming " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ScenePrep p;
  p.convexity_voxel = 0;
  expectError(p, "convexity_voxel");
  p = {};
  p.convexity_seed = 0.005;
  expectError(p, "convexity_seed");
  p = {};
  p.convexity_tolerance_deg = 95;
  expectError(p, "convexity_tolerance_deg");
  p = {};
  p.convexity_min_supervoxels = 0;
  expectError(p, "convexity_min_supervoxels");
  p = {};
  p.convexity_inside_curvature = std::nan("");
  expectError(p, "convexity_inside_curvature");
}

}  // namespace
}  // namespace palpate

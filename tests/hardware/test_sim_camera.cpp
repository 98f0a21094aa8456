#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "hardware_test_util.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/scene.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/sim/sim_camera.h"
#include "temp_dir.h"

namespace palpate::hw {
namespace {

const std::string kSoupCan = std::string(PALPATE_SAMPLES) + "/objects/ycb/005_tomato_soup_can.ply";

std::shared_ptr<const MeshBvh> soupCan() {
  static const auto bvh = std::make_shared<const MeshBvh>(loadMesh(kSoupCan));
  return bvh;
}

// Algebraic (Kasa) circle fit in x-y: radius of the best circle through the points.
double circleRadius(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::MatrixXd a(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    a(i, 0) = 2 * pts[i].x();
    a(i, 1) = 2 * pts[i].y();
    a(i, 2) = 1;
    b(i) = pts[i].squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  return std::sqrt(s(2) + s(0) * s(0) + s(1) * s(1));
}

TEST(MeshBvh, RayHitsTheNearFaceOfABox) {
  const auto box = test::boxBvh(0.04, 0.06, 0.10);
  MeshBvh::Hit hit;
  ASSERT_TRUE(box->intersect({-1.0f, 0.0f, 0.05f}, {1.0f, 0.0f, 0.0f}, 0.0f, 10.0f, hit));
  EXPECT_NEAR(hit.t, 0.98f, 1e-5f);
  EXPECT_NEAR(box->geometricNormal(hit.triangle).x(), -1.0f, 1e-5f);
  EXPECT_FALSE(box->intersect({-1.0f, 0.5f, 0.05f}, {1.0f, 0.0f, 0.0f}, 0.0f, 10.0f, hit));
  EXPECT_FALSE(box->intersect({-1.0f, 0.0f, 0.05f}, {1.0f, 0.0f, 0.0f}, 0.0f, 0.5f, hit));
  EXPECT_THROW(MeshBvh(Mesh{}), Error);
}

TEST(MeshBvh, AgreesWithBruteForceOnTheSoupCan) {
  const auto& bvh = *soupCan();
  const Mesh& m = bvh.mesh();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3f o(u(rng) * 0.3f, u(rng) * 0.3f + 0.08f, 0.05f + u(rng) * 0.3f);
    const Eigen::Vector3f target(-0.009f + 0.03f * u(rng), 0.084f + 0.03f * u(rng), 0.05f);
    const Eigen::Vector3f d = (target - o).normalized();
    float best = 1e9f;
    for (const auto& t : m.triangles) {  // Moller-Trumbore by brute force
      const Eigen::Vector3f v0 = m.vertices[t[0]], e1 = m.vertices[t[1]] - v0,
                            e2 = m.vertices[t[2]] - v0, p = d.cross(e2);
      const float det = e1.dot(p);
      if (std::abs(det) < 1e-12f) continue;
      const Eigen::Vector3f s = o - v0, q = s.cross(e1);
      const float a = s.dot(p) / det, b = d.dot(q) / det, tt = e2.dot(q) / det;
      if (a >= 0 && b >= 0 && a + b <= 1 && tt > 0 && tt < best) best = tt;
    }
    MeshBvh::Hit hit;
    const bool found = bvh.intersect(o, d, 0.0f, 1e9f, hit);
    EXPECT_EQ(found, best < 1e9f) << i;
    if (found) {
      EXPECT_NEAR(hit.t, best, 1e-5f);
      ++hits;
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(SimDepthCamera, SoupCanSegmentsIntoOneObjectWithTheModelRadius) {
  SimCameraParams params;
  params.seed = 3;
  SimDepthCamera camera(soupCan(), makeManualClock(), params);
  ASSERT_TRUE(camera.bringUp());
  Capture cap;
  ASSERT_TRUE(camera.capture(cap));
  ASSERT_EQ(cap.cloud->width, 480u);
  ASSERT_EQ(cap.cloud->height, 270u);
  ASSERT_TRUE(cap.base_from_camera.has_value());

  ScenePrep prep;
  prep.base_from_camera = cap.base_from_camera;
  const Scene scene = prepareScene(*cap.cloud, prep);
  ASSERT_EQ(scene.objects.size(), 1u);
  const SceneObject& obj = scene.objects[0];

  // Model radius: the can's vertices about its vertical axis (bounding-box centre).
  const auto& bvh = *soupCan();
  const Eigen::Vector3f c = 0.5f * (bvh.boundsMin() + bvh.boundsMax());
  double model_r = 0;
  int n = 0;
  for (const auto& v : bvh.mesh().vertices) {
    if (v.z() > bvh.boundsMin().z() + 0.02f && v.z() < bvh.boundsMax().z() - 0.02f) {
      model_r += std::hypot(v.x() - c.x(), v.y() - c.y());
      ++n;
    }
  }
  model_r /= n;
  // Seen radius: circle fit to the side wall (the lid and rim excluded).
  std::vector<Eigen::Vector2d> wall;
  for (const auto& p : obj.cloud->points) {
    if (p.z > obj.min.z() + 0.01 && p.z < obj.max.z() - 0.01) wall.emplace_back(p.x, p.y);
  }
  ASSERT_GT(wall.size(), 500u);
  const double seen_r = circleRadius(wall);
  EXPECT_NEAR(seen_r, model_r, 0.005) << "model " << model_r << " m, seen " << seen_r << " m";
  // And it stands where the camera put it.
  const Eigen::Vector3d placed = camera.worldFromObject() * c.cast<double>();
  EXPECT_LT(std::hypot(obj.centroid.x() - placed.x(), obj.centroid.y() - placed.y()), 0.03);
  EXPECT_NEAR(obj.max.z(), bvh.boundsMax().z() - bvh.boundsMin().z(), 0.005);
}

TEST(SimDepthCamera, NoiseGrowsWithRangeAndGrazingReturnsGoMissing) {
  // A camera looking straight down at an empty table: flat, noisy by sigma(z).
  SimCameraParams params;
  params.world_from_camera = lookAt({0, 0, 0.5}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  params.world_from_object = Pose::Identity();
  params.world_from_object->translation() = Eigen::Vector3d(5, 5, 0);  // out of view
  auto spread = [&](double height) {
    params.world_from_camera = lookAt({0, 0, height}, {0, 0, 0}, Eigen::Vector3d::UnitY());
    SimDepthCamera cam(test::boxBvh(0.04, 0.04, 0.04), makeManualClock(), params);
    cam.bringUp();
    Capture cap;
    cam.capture(cap);
    double s = 0;
    int n = 0;
    for (const auto& p : cap.cloud->points) {
      if (!std::isfinite(p.z)) continue;
      s += (p.z - height) * (p.z - height);
      ++n;
    }
    return std::sqrt(s / n);
  };
  const double near = spread(0.4), far = spread(1.2);
  EXPECT_NEAR(near, 0.0005 + 0.004 * 0.16, 0.0003);
  EXPECT_GT(far, 2.5 * near);
  // At grazing incidence (camera 5 cm over a long table, looking along it) returns drop out.
  SimCameraParams graze;
  graze.world_from_camera = lookAt({0, -0.55, 0.05}, {0, 0.4, 0.0});
  graze.world_from_object = params.world_from_object;
  SimDepthCamera cam(test::boxBvh(0.04, 0.04, 0.04), makeManualClock(), graze);
  cam.bringUp();
  Capture cap;
  cam.capture(cap);
  int below_horizon = 0, missing = 0;
  for (int v = 150; v < 270; ++v) {
    const PointT& p = (*cap.cloud)(240, v);
    ++below_horizon;
    if (!std::isfinite(p.z)) ++missing;
  }
  EXPECT_GT(missing, 0);
  EXPECT_LT(missing, below_horizon);
}

TEST(SimDepthCamera, SameSeedSameCaptureAndSeedsChangeThePose) {
  SimCameraParams params;
  params.seed = 11;
  SimDepthCamera a(soupCan(), makeManualClock(), params), b(soupCan(), makeManualClock(), params);
  a.bringUp();
  b.bringUp();
  Capture ca, cb;
  a.capture(ca);
  b.capture(cb);
  for (std::size_t i = 0; i < ca.cloud->size(); i += 97) {
    const auto &p = (*ca.cloud)[i], &q = (*cb.cloud)[i];
    EXPECT_TRUE((std::isnan(p.z) && std::isnan(q.z)) || p.z == q.z) << i;
  }
  params.seed = 12;
  SimDepthCamera c(soupCan(), makeManualClock(), params);
  EXPECT_GT(positionError(a.worldFromObject(), c.worldFromObject()) +
                rotationError(a.worldFromObject(), c.worldFromObject()),
            1e-3);
}

TEST(SimDepthCamera, CaptureNeedsTheActiveState) {
  SimDepthCamera cam(soupCan(), makeManualClock());
  Capture cap;
  EXPECT_EQ(cam.capture(cap).code, FaultCode::kWrongState);
}

TEST(FileCamera, ReplaysASavedSimulatedCaptureIntoTheSameSegmentation) {
  SimDepthCamera sim(soupCan(), makeManualClock());
  ASSERT_TRUE(sim.bringUp());
  Capture cap;
  ASSERT_TRUE(sim.capture(cap));
  const palpate::testing::TempDir tmp;
  const auto dir = tmp.fsPath();
  const std::string path = (dir / "capture.pcd").string();
  saveCloud(path, *cap.cloud);

  FileCamera files({path}, makeManualClock(), cap.base_from_camera);
  ASSERT_TRUE(files.bringUp()) << files.lastFault().message;
  Capture replay;
  ASSERT_TRUE(files.capture(replay));
  EXPECT_EQ(replay.cloud->width, 480u);
  EXPECT_EQ(replay.cloud->height, 270u);
  ScenePrep prep;
  prep.base_from_camera = replay.base_from_camera;
  const Scene a = prepareScene(*cap.cloud, prep), b = prepareScene(*replay.cloud, prep);
  ASSERT_EQ(b.objects.size(), 1u);
  EXPECT_EQ(a.objects[0].indices.size(), b.objects[0].indices.size());
  EXPECT_EQ(files.capture(replay).code, FaultCode::kInvalidCommand);  // nothing left

  FileCamera missing({"/nonexistent/capture.pcd"}, makeManualClock());
  EXPECT_EQ(missing.configure().code, FaultCode::kInvalidCommand);
}

}  // namespace
}  // namespace palpate::hw

#pragma once

// Synthetic tabletop scenes with known answers for the segmentation tests: a table plane in the
// world frame (Z up, table at z = 0) with boxes and cylinders standing on it, seen from a camera.

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "palpate/core/types.h"

namespace palpate::testing {

struct SyntheticObject {
  std::vector<Eigen::Vector3d> points;   // world frame
  std::vector<Eigen::Vector3d> normals;  // outward unit normals, one per point
  // Whether point i faces a camera at `eye` (world frame): a depth camera sees only surfaces
  // that face it.
  bool faces(std::size_t i, const Eigen::Vector3d& eye) const {
    return normals[i].dot(eye - points[i]) > 0;
  }
  // Centroid of the points higher than min_height that a camera at `eye` sees.
  Eigen::Vector3d centroid_above(double min_height, const Eigen::Vector3d& eye) const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (points[i].z() > min_height && faces(i, eye)) {
        c += points[i];
        ++n;
      }
    }
    return c / std::max(n, 1);
  }
};

inline void addPoint(SyntheticObject& obj, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  obj.points.push_back(p);
  obj.normals.push_back(n);
}

// An axis-aligned box standing on the table, centred at (cx, cy), sampled on its 5 visible faces.
inline SyntheticObject makeBox(double cx, double cy, double sx, double sy, double sz, double step) {
  SyntheticObject obj;
  for (double u = -sx / 2; u <= sx / 2 + 1e-9; u += step)
    for (double v = -sy / 2; v <= sy / 2 + 1e-9; v += step)
      addPoint(obj, {cx + u, cy + v, sz}, Eigen::Vector3d::UnitZ());
  for (double u = -sx / 2; u <= sx / 2 + 1e-9; u += step)
    for (double h = step; h < sz; h += step) {
      addPoint(obj, {cx + u, cy - sy / 2, h}, -Eigen::Vector3d::UnitY());
      addPoint(obj, {cx + u, cy + sy / 2, h}, Eigen::Vector3d::UnitY());
    }
  for (double v = -sy / 2 + step; v < sy / 2 - 1e-9; v += step)
    for (double h = step; h < sz; h += step) {
      addPoint(obj, {cx - sx / 2, cy + v, h}, -Eigen::Vector3d::UnitX());
      addPoint(obj, {cx + sx / 2, cy + v, h}, Eigen::Vector3d::UnitX());
    }
  return obj;
}

// A horizontal disk facing up (+Z), centred at (cx, cy) at `height`, sampled in rings.
inline void addDisk(SyntheticObject& obj, double cx, double cy, double radius, double height,
                    double step) {
  for (double r = 0; r < radius; r += step) {
    const int n = std::max(1, static_cast<int>(std::ceil(2 * M_PI * r / step)));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      addPoint(obj, {cx + r * std::cos(a), cy + r * std::sin(a), height}, Eigen::Vector3d::UnitZ());
    }
  }
}

inline SyntheticObject makeCylinder(double cx, double cy, double radius, double height,
                                    double step) {
  SyntheticObject obj;
  const int around = static_cast<int>(std::ceil(2 * M_PI * radius / step));
  for (int k = 0; k < around; ++k) {
    const double a = 2 * M_PI * k / around;
    for (double h = step; h < height; h += step) {
      addPoint(obj, {cx + radius * std::cos(a), cy + radius * std::sin(a), h},
               {std::cos(a), std::sin(a), 0.0});
    }
  }
  addDisk(obj, cx, cy, radius, height, step);
  return obj;
}

struct SyntheticScene {
  std::vector<SyntheticObject> objects;
  std::vector<Eigen::Vector3d> table;  // world frame
};

// Table 0.8 x 0.6 m centred on the origin, two boxes and a cylinder.
inline SyntheticScene makeTabletop(double step = 0.004) {
  SyntheticScene scene;
  for (double x = -0.4; x <= 0.4; x += step)
    for (double y = -0.3; y <= 0.3; y += step) scene.table.emplace_back(x, y, 0.0);
  scene.objects.push_back(makeBox(-0.15, 0.05, 0.06, 0.10, 0.12, step));
  scene.objects.push_back(makeBox(0.12, -0.10, 0.08, 0.05, 0.08, step));
  scene.objects.push_back(makeCylinder(0.10, 0.14, 0.035, 0.15, step));
  return scene;
}

// A camera above the table looking at the origin from a random direction (elevation 35-75 deg),
// 0.6-0.9 m away, with a random roll about its optical axis. Returns world_from_camera.
inline Pose randomCameraPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI), elevation(35.0, 75.0),
      distance(0.6, 0.9), roll(-0.4, 0.4);
  const double az = azimuth(rng), el = elevation(rng) * M_PI / 180.0, d = distance(rng);
  const Eigen::Vector3d eye(d * std::cos(el) * std::cos(az), d * std::cos(el) * std::sin(az),
                            d * std::sin(el));
  const Eigen::Vector3d z = (-eye).normalized();  // optical axis towards the origin
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Vector3d y = z.cross(x);
  const Eigen::AngleAxisd r(roll(rng), z);
  x = r * x;
  y = r * y;
  Pose world_from_camera = Pose::Identity();
  world_from_camera.linear().col(0) = x;
  world_from_camera.linear().col(1) = y;
  world_from_camera.linear().col(2) = z;
  world_from_camera.translation() = eye;
  return world_from_camera;
}

// The points a camera sees, in its frame, with Gaussian noise (m): object points whose surface
// faces away from the camera are left out (occlusion by other objects is not modelled). Object
// points are labelled 1..n, table 0.
inline Cloud toCameraCloud(const SyntheticScene& scene, const Pose& world_from_camera, double noise,
                           std::mt19937_64& rng, std::vector<int>* labels = nullptr) {
  std::normal_distribution<double> gauss(0.0, noise);
  const Pose camera_from_world = world_from_camera.inverse();
  Cloud cloud;
  auto add = [&](const Eigen::Vector3d& w, int label) {
    const Eigen::Vector3d c =
        camera_from_world * w +
        (noise > 0 ? Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) : Eigen::Vector3d::Zero());
    PointT p;
    p.getVector3fMap() = c.cast<float>();
    p.r = p.g = p.b = 128;
    p.normal_x = p.normal_y = p.normal_z = std::nanf("");
    cloud.push_back(p);
    if (labels) labels->push_back(label);
  };
  for (const auto& w : scene.table) add(w, 0);
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    for (std::size_t k = 0; k < scene.objects[i].points.size(); ++k) {
      if (scene.objects[i].faces(k, world_from_camera.translation())) {
        add(scene.objects[i].points[k], static_cast<int>(i) + 1);
      }
    }
  return cloud;
}

}  // namespace palpate::testing

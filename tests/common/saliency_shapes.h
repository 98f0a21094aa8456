#pragma once

// Constructed surfaces with known geometry for the saliency tests (regular sampling, so the
// answers are exact up to the sampling step). Units: metres.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "palpate/core/types.h"

namespace palpate::test {

inline PointT shapePoint(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                         std::uint8_t grey = 180) {
  PointT q;
  q.getVector3fMap() = p.cast<float>();
  q.getNormalVector3fMap() = n.cast<float>();
  q.r = q.g = q.b = grey;
  q.curvature = 0.f;
  return q;
}

// A w x h rectangle in the z = 0 plane centred at the origin, sampled at cell centres.
inline Cloud shapePlane(double w, double h, double step) {
  Cloud c;
  for (double x = -w / 2 + step / 2; x < w / 2; x += step)
    for (double y = -h / 2 + step / 2; y < h / 2; y += step)
      c.push_back(shapePoint({x, y, 0}, {0, 0, 1}));
  return c;
}

// Faces of an axis-aligned box centred at the origin, each sampled on a grid of cell centres
// (so no two faces share a point). face_of[i] = 0..5: -x, +x, -y, +y, -z, +z.
inline Cloud shapeBox(const Eigen::Vector3d& size, double step,
                      std::vector<int>* face_of = nullptr) {
  Cloud c;
  const Eigen::Vector3d half = size / 2;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? -1.0 : 1.0;
      for (double a = -half[u] + step / 2; a < half[u]; a += step)
        for (double b = -half[v] + step / 2; b < half[v]; b += step) {
          Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
          p[axis] = s * half[axis];
          p[u] = a;
          p[v] = b;
          n[axis] = s;
          c.push_back(shapePoint(p, n));
          if (face_of) face_of->push_back(2 * axis + side);
        }
    }
  }
  return c;
}

// Distance from p to the nearest of the box's twelve edges.
inline double distanceToBoxEdge(const Eigen::Vector3d& p, const Eigen::Vector3d& size) {
  const Eigen::Vector3d half = size / 2;
  double best = 1e9;
  for (int axis = 0; axis < 3; ++axis) {  // edges parallel to `axis`
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double su : {-1.0, 1.0})
      for (double sv : {-1.0, 1.0}) {
        const double t = std::clamp(p[axis], -half[axis], half[axis]);
        Eigen::Vector3d q;
        q[axis] = t;
        q[u] = su * half[u];
        q[v] = sv * half[v];
        best = std::min(best, (p - q).norm());
      }
  }
  return best;
}

// A cylinder of radius r and height h along z (centred at the origin), with both caps when
// `caps`. part_of[i]: 0 side, 1 bottom cap, 2 top cap.
inline Cloud shapeCylinder(double r, double h, double step, bool caps = true,
                           std::vector<int>* part_of = nullptr) {
  Cloud c;
  const int around = static_cast<int>(std::round(2 * M_PI * r / step));
  for (int i = 0; i < around; ++i) {
    const double t = 2 * M_PI * (i + 0.5) / around;
    const Eigen::Vector3d n(std::cos(t), std::sin(t), 0);
    for (double z = -h / 2 + step / 2; z < h / 2; z += step) {
      c.push_back(shapePoint(Eigen::Vector3d(r * n.x(), r * n.y(), z), n));
      if (part_of) part_of->push_back(0);
    }
  }
  if (caps) {
    for (int side = 0; side < 2; ++side) {
      const double z = side == 0 ? -h / 2 : h / 2;
      for (double x = -r + step / 2; x < r; x += step)
        for (double y = -r + step / 2; y < r; y += step) {
          if (x * x + y * y > r * r) continue;
          c.push_back(shapePoint({x, y, z}, {0, 0, side == 0 ? -1.0 : 1.0}));
          if (part_of) part_of->push_back(1 + side);
        }
    }
  }
  return c;
}

// n points spread evenly on a sphere of radius r (Fibonacci lattice).
inline Cloud shapeSphere(double r, int n) {
  Cloud c;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rr = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d d(rr * std::cos(golden * i), rr * std::sin(golden * i), z);
    c.push_back(shapePoint(r * d, d));
  }
  return c;
}

inline Pose randomPose(std::mt19937_64& rng, double max_shift = 0.5) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-max_shift, max_shift);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  Pose pose = Pose::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pose;
}

inline Cloud transformed(const Cloud& in, const Pose& pose) {
  Cloud out = in;
  const Eigen::Matrix3d r = pose.linear();
  for (auto& p : out) {
    p.getVector3fMap() = (pose * p.getVector3fMap().cast<double>()).cast<float>();
    p.getNormalVector3fMap() = (r * p.getNormalVector3fMap().cast<double>()).cast<float>();
  }
  return out;
}

// An organized capture of a dome (rows x cols samples over 20 x 20 cm, up to 8 cm high), as a
// depth camera above it sees it: the 3D view draws it as triangles over its grid. No normals.
inline CloudPtr organizedDome(int rows, int cols) {
  auto cloud =
      std::make_shared<Cloud>(static_cast<std::uint32_t>(cols), static_cast<std::uint32_t>(rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      PointT& p = cloud->at(static_cast<std::size_t>(r) * cols + c);
      p.x = static_cast<float>(0.2 * c / (cols - 1) - 0.1);
      p.y = static_cast<float>(0.2 * r / (rows - 1) - 0.1);
      p.z = static_cast<float>(0.08 * std::exp(-(p.x * p.x + p.y * p.y) / 0.004));
      p.r = 190;
      p.g = static_cast<std::uint8_t>(60 + (r * 7 + c * 3) % 120);
      p.b = 70;
      p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
    }
  }
  return cloud;
}

}  // namespace palpate::test

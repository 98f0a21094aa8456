#pragma once

#include <Eigen/Core>

namespace palpate::widgets {

// The 3D view's camera, in the base frame (m): what a "view change" event records (docs/method.md
// "Study protocol": every view change is stored with its camera pose).
struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d focal_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d view_up = Eigen::Vector3d::UnitZ();
  double view_angle_deg = 30.0;  // vertical field of view (perspective)
  bool parallel = false;
  double parallel_scale = 1.0;  // half the view height (m), parallel projection only

  // Same pose within `tolerance` (m for points, unit vectors and degrees alike).
  bool approx(const CameraPose& other, double tolerance = 1e-9) const;
};

}  // namespace palpate::widgets

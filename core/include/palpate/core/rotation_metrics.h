#pragma once

// Orientation distances between grasp frames (paper III-C, eq. 3; docs/method.md "Selection").
// phi, the paper's Euler distance, depends on the Euler convention, so the convention-free geodesic
// angle and its jaw-symmetric form (a parallel-jaw grasp and the same grasp turned half a turn
// about its approach axis touch the same two spots) are reported next to it.

#include <string>

#include <Eigen/Geometry>

#include "palpate/core/types.h"

namespace palpate {

// Intrinsic Z-Y-X Euler angles (rad): R = Rz(alpha) Ry(beta) Rx(gamma), with
// alpha = atan2(R10, R00) in [-pi, pi], beta = asin(clamp(-R20, -1, 1)) in [-pi/2, pi/2],
// gamma = atan2(R21, R22) in [-pi, pi]. Near beta = +-pi/2 (gimbal lock) alpha and gamma are not
// unique; these formulas are what the paper's phi is defined on.
struct EulerZyx {
  double alpha = 0.0;  // yaw about Z (rad)
  double beta = 0.0;   // pitch about the new Y (rad)
  double gamma = 0.0;  // roll about the new X (rad)
};

// Euler angles of a rotation matrix. Throws palpate::Error if `rotation` is not a finite rotation
// (orthonormal within 1e-6, determinant +1).
EulerZyx eulerZyx(const Eigen::Matrix3d& rotation);
// The rotation Rz(alpha) Ry(beta) Rx(gamma) (test helper and inverse of eulerZyx).
Eigen::Matrix3d rotationFromEulerZyx(const EulerZyx& angles);

// d(x, y) = min(|x - y|, 2 pi - |x - y|) in [0, pi] (eq. 3), for x, y in [-pi, pi] or any angles
// (the difference is wrapped first). Throws palpate::Error for non-finite input.
double angleDistance(double x, double y);

// phi (eq. 3): sqrt(d(a1,a2)^2 + d(b1,b2)^2 + d(g1,g2)^2) in rad, in [0, sqrt(3) pi].
double eulerDistance(const EulerZyx& a, const EulerZyx& b);
double eulerDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Geodesic angle 2 atan2(|v|, |w|) of q1* q2 (rad, in [0, pi]): the angle of the rotation taking
// one frame to the other; independent of the Euler convention and of the quaternion sign.
double geodesicAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
double geodesicAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// min(theta(R1, R2), theta(R1, R2 Rx(pi))) (rad, in [0, pi]): the grasp frame's x axis is the
// approach, so Rx(pi) swaps the two fingers and reverses the hand axis.
double jawSymmetricAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// The three distances at once (rad).
struct OrientationDistance {
  double phi = 0.0;            // eq. 3
  double geodesic = 0.0;       // 2 atan2(|v|, |w|)
  double jaw_symmetric = 0.0;  // geodesic, fingers interchangeable
};
OrientationDistance orientationDistance(const Pose& a, const Pose& b);

// Throws palpate::Error naming `what` when `pose` has a non-finite entry or a linear part that is
// not a rotation (orthonormal within 1e-6, determinant +1).
void checkPose(const Pose& pose, const std::string& what);

}  // namespace palpate

// Where a capture was taken from, fitted to its depth grid (widgets/src/capture_viewpoint.h;
// docs/subject_view.md "The first view"): the camera of a synthetic capture is recovered, a flat
// face alone gives none.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "capture_viewpoint.h"

namespace palpate::widgets::detail {
namespace {

struct Capture {
  std::vector<Eigen::Vector3f> pos;
  std::vector<std::int32_t> row, col;
};

// A 160 x 120 pinhole camera (f = 150 px) at `eye` looking at the origin with world z up, seeing
// the table z = 0 and, unless `flat`, a ball of 5 cm radius resting on it.
Capture capture(const Eigen::Vector3d& eye, bool flat) {
  const Eigen::Vector3d z = (-eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Capture c;
  const Eigen::Vector3d centre(0, 0, 0.05);
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      const Eigen::Vector3d d = (x * (u - 80) / 150.0 + y * (v - 60) / 150.0 + z).normalized();
      double t = d.z() < 0 ? -eye.z() / d.z() : 1e9;
      if (!flat) {  // the ball, if the ray meets it first
        const Eigen::Vector3d oc = eye - centre;
        const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - 0.05 * 0.05);
        if (disc >= 0 && -b - std::sqrt(disc) > 0) t = std::min(t, -b - std::sqrt(disc));
      }
      if (t > 10) continue;
      c.pos.push_back((eye + t * d).cast<float>());
      c.row.push_back(v);
      c.col.push_back(u);
    }
  }
  return c;
}

TEST(CaptureViewpoint, TheCameraOfASyntheticCaptureIsRecovered) {
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(0.0, -0.35, 0.40), Eigen::Vector3d(0.3, 0.2, 0.5)}) {
    const Capture c = capture(eye, false);
    const auto vp = captureViewpoint(c.pos, c.row, c.col);
    ASSERT_TRUE(vp.has_value()) << eye.transpose();
    EXPECT_LT((vp->eye - eye).norm(), 1e-3) << vp->eye.transpose() << " vs " << eye.transpose();
    EXPECT_LT(vp->rms_px, 0.1);
    // Image up: the world's up as the camera sees it (orthogonal to its axis).
    const Eigen::Vector3d axis = (-eye).normalized();
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(axis) * axis;
    EXPECT_GT(vp->up.dot(up.normalized()), 0.999) << vp->up.transpose();
  }
}

TEST(CaptureViewpoint, AFlatFaceOrTooFewSamplesFixNoCamera) {
  const Capture flat = capture(Eigen::Vector3d(0.0, -0.35, 0.40), true);
  EXPECT_FALSE(captureViewpoint(flat.pos, flat.row, flat.col).has_value());
  const Capture ball = capture(Eigen::Vector3d(0.0, -0.35, 0.40), false);
  const std::vector<Eigen::Vector3f> few(ball.pos.begin(), ball.pos.begin() + 11);
  EXPECT_FALSE(captureViewpoint(few, ball.row, ball.col).has_value());
  // A grid whose cells do not belong to the positions (shuffled rows) fits no camera.
  std::vector<std::int32_t> shuffled = ball.row;
  for (std::size_t i = 0; i < shuffled.size(); ++i)
    shuffled[i] = shuffled[(i * 7919) % shuffled.size()];
  EXPECT_FALSE(captureViewpoint(ball.pos, shuffled, ball.col).has_value());
}

}  // namespace
}  // namespace palpate::widgets::detail

// Grasp depth: the pool places each grasp as deep as the collision-free geometry allows while the
// object's material between the jaws lies ahead of the pad centre, and centres shorter material
// on the pads (docs/tactile_model.md "Grasp depth"); each grasp records its pad coverage.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "grasp_test_shapes.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/pad_footprint.h"

namespace palpate {
namespace {

// Grasps within 1 degree of straight down.
std::vector<Grasp> topDown(const GraspPool& pool) {
  std::vector<Grasp> out;
  for (const Grasp& g : pool.grasps) {
    if (g.approach().dot(-Eigen::Vector3d::UnitZ()) > std::cos(M_PI / 180.0)) out.push_back(g);
  }
  return out;
}

TEST(GraspDepth, TallBoxFromAboveGoesDownUntilThePalmMeetsTheTopFace) {
  // 40 x 40 mm, 150 mm tall: from above the fingers straddle it over their whole length, so the
  // palm face (60 mm behind the fingertips) stops the hand `clearance` above the top face. The
  // grasp origin (the pad centres, 30 mm behind the fingertips) is then
  // top + clearance - (60 - 30) mm, whatever sample the grasp came from.
  const double top = 0.15;
  CloudPtr box = test::boxOnTable(0.04, 0.04, top);
  PoolParams p;
  p.voxel = 0.0;  // exact points: the palm bound has no voxel radius in it
  p.min_grasps = 0;
  const HandGeometry hand;
  const GraspPool pool = generateGraspPool(*box, hand, p);
  const std::vector<Grasp> down = topDown(pool);
  ASSERT_GE(down.size(), 5u) << "of " << pool.grasps.size();
  const double expected = top + p.clearance - (hand.finger_depth - hand.tipOffset());
  double best = 0;
  for (const Grasp& g : down) {
    EXPECT_NEAR(g.position().z(), expected, 0.001) << "grasp " << g.id;
    // Along the approach the box fills the pads; across, a grasp whose sample lies near an
    // edge of the face hangs part of the pad's 30 mm width off the box.
    EXPECT_GT(g.scores.pad_coverage, 0.5) << "grasp " << g.id;
    best = std::max(best, g.scores.pad_coverage);
  }
  EXPECT_DOUBLE_EQ(best, 1.0);  // a centred one: every cell faces the box
}

TEST(GraspDepth, ShortBoxIsCentredOnThePadsInsteadOfPushedToThePalm) {
  // 40 x 40 mm, 20 mm tall: from above, the 20 mm of material between the jaws sits at the pad
  // centre (the hand stops 10 mm below the top face), not against the palm (29 mm below).
  const double top = 0.02;
  CloudPtr box = test::boxOnTable(0.04, 0.04, top);
  PoolParams p;
  p.voxel = 0.0;
  p.min_grasps = 0;
  p.use_table = false;  // the fingertips may pass the bottom: only the depth is tested here
  const HandGeometry hand;
  const GraspPool pool = generateGraspPool(*box, hand, p);
  const std::vector<Grasp> down = topDown(pool);
  ASSERT_GE(down.size(), 5u) << "of " << pool.grasps.size();
  for (const Grasp& g : down) {
    EXPECT_NEAR(g.position().z(), 0.5 * top, 0.001) << "grasp " << g.id;
    const PadFootprint f = padFootprint(*box, g, hand);
    EXPECT_NEAR(f.offset_m, 0.0, 0.001) << "grasp " << g.id;
  }
}

TEST(PadFootprint, CountsThePadCellsThatFaceTheObject) {
  // A grasp from above on a 40 mm box, the pad centre 10 mm below the top face: along the
  // approach the pad's 18 cells of 3.06 mm run from 27.5 mm above the centre to 27.5 mm below;
  // the box (top face included) starts 10 mm above the centre, inside cell 5 (-12.2 .. -9.2 mm),
  // so cells 5..17 face it: 13 of 18, over all 10 cells across (the box is 40 mm wide there).
  CloudPtr box = test::boxOnTable(0.04, 0.04, 0.15);
  const HandGeometry hand;
  Grasp g;
  g.width = 0.04;
  g.frame =
      graspFrame(Eigen::Vector3d(0, 0, 0.14), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  const PadFootprint f = padFootprint(*box, g, hand);
  EXPECT_NEAR(f.coverage, 13.0 / 18.0, 1e-9);
  EXPECT_GT(f.points, 100u);
  EXPECT_THROW(padFootprint(*box, g, hand, {0, 10, 0.002}), Error);
}

}  // namespace
}  // namespace palpate

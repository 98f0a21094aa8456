// The pads' foam and the force-limited squeeze (docs/tactile_model.md "Foam", "Squeeze").

#include <numeric>

#include <gtest/gtest.h>

#include "hardware_test_util.h"
#include "palpate/core/error.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/foam_spread.h"
#include "palpate/hardware/sim/sim_rig.h"

namespace palpate::hw {
namespace {

double padForce(const PressureFrame& f, const PadGeometry& g) {
  return std::accumulate(f.kpa.begin(), f.kpa.end(), 0.0) * 1e3 * g.taxelArea();  // N
}

TEST(FoamSpread, KeepsThePadsTotalLoadAndSpreadsToTheNeighbours) {
  const PadGeometry g;
  std::vector<double> p(g.taxels(), 0.0);
  p[5 * g.cols + 9] = 10.0;  // one loaded taxel in the middle
  const std::vector<double> s = spreadLoad(p, g, 0.0015);
  EXPECT_NEAR(std::accumulate(s.begin(), s.end(), 0.0), 10.0, 1e-9);
  EXPECT_LT(s[5 * g.cols + 9], 10.0);
  EXPECT_GT(s[5 * g.cols + 8], 0.5);  // the neighbours carry part of it
  EXPECT_NEAR(s[5 * g.cols + 8], s[5 * g.cols + 10], 1e-12);
  EXPECT_LT(s[5 * g.cols + 5], 1e-3);  // four pitches away: nothing to speak of
  // At the pad's edge the load stays on the pad.
  std::vector<double> edge(g.taxels(), 0.0);
  edge[0] = 10.0;
  const std::vector<double> e = spreadLoad(edge, g, 0.0015);
  EXPECT_NEAR(std::accumulate(e.begin(), e.end(), 0.0), 10.0, 1e-9);
  EXPECT_EQ(spreadLoad(p, g, 0.0), p);
  EXPECT_THROW(spreadLoad(p, g, -0.001), Error);
  EXPECT_THROW(spreadLoad(std::vector<double>(5, 0.0), g, 0.001), Error);
}

// A 40 mm box (40 x 40 mm, 100 mm tall) gripped from above across a 40 mm side, the pad centres
// 25 mm below the top face, squeezed force-limited at 20 N (the Hand-E's force register at 0).
TEST(FoamSpread, FortyMillimetreBoxSqueezedAtTwentyNewtons) {
  SimRig rig = makeSimRig(test::boxBvh(0.04, 0.04, 0.10));
  Grasp g;
  g.id = 1;
  g.width = 0.04;
  g.frame =
      graspFrame(Eigen::Vector3d(0, 0, 0.075), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  ProbeParams p;
  ASSERT_EQ(p.squeeze, 0.0);  // force-limited by default
  p.squeeze_force = 20.0;
  const ProbeRecord rec = probeGrasp(rig.devices(), g, p);
  ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
  const PadGeometry geo;
  for (int k = 0; k < 2; ++k) {
    const PadTrace& pad = rec.pads[k];
    // Integrated force: pressure x taxel area over the pad, within 10% of the 20 N grip.
    EXPECT_NEAR(padForce(pad.mean, geo), 20.0, 2.0) << "pad " << k;
    // The patch: every taxel whose centre lies on the box face (columns 1..17: column 0's
    // centre is 1 mm above the top face), all 10 rows (the face is 40 mm wide, the pad 30 mm).
    std::vector<int> touched(geo.taxels(), 0);
    for (const auto& c : pad.contacts) touched[c.row * geo.cols + c.col] = 1;
    double col0 = 0, col1 = 0;
    for (int r = 0; r < geo.rows; ++r) {
      for (int c = 1; c < geo.cols; ++c) {
        EXPECT_EQ(touched[r * geo.cols + c], 1) << "pad " << k << " taxel " << r << "," << c;
      }
      col0 += pad.mean.at(r, 0);
      col1 += pad.mean.at(r, 1);
    }
    // Column 0, off the face, carries only what the foam spreads to it from column 1.
    EXPECT_LT(col0, 0.35 * col1) << "pad " << k;
    EXPECT_GT(col0, 0.0) << "pad " << k;
  }
  // The jaws stopped where the grip reached the force register's setting (gOBJ = 2).
  EXPECT_LT(rec.squeezed_width, rec.contact_width);
}

TEST(FoamSpread, AStrongerGripPressesHarder) {
  std::vector<double> force;
  for (double f : {20.0, 40.0}) {
    SimRig rig = makeSimRig(test::boxBvh(0.04, 0.04, 0.10));
    Grasp g;
    g.width = 0.04;
    g.frame = graspFrame(Eigen::Vector3d(0, 0, 0.075), -Eigen::Vector3d::UnitZ(),
                         Eigen::Vector3d::UnitX());
    ProbeParams p;
    p.squeeze_force = f;
    const ProbeRecord rec = probeGrasp(rig.devices(), g, p);
    ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
    force.push_back(padForce(rec.pads[0].mean, PadGeometry{}));
  }
  // The register quantizes the force to (130 - 20) / 255 N.
  EXPECT_NEAR(force[1], 40.0, 4.0);
  EXPECT_GT(force[1], force[0] + 15.0);
}

}  // namespace
}  // namespace palpate::hw

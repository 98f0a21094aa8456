#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/hardware/tactile.h"

namespace palpate::hw {
namespace {

TEST(PadGeometry, TaxelPitchAndCentresMatchTheArray) {
  const PadGeometry g;
  EXPECT_EQ(g.taxels(), 180);
  EXPECT_NEAR(g.pitchX(), 0.055 / 18, 1e-12);  // ~3.06 mm
  EXPECT_NEAR(g.pitchY(), 0.003, 1e-12);
  EXPECT_NEAR(g.taxelCentre(0, 0).x(), -0.0275 + 0.5 * 0.055 / 18, 1e-12);
  EXPECT_NEAR(g.taxelCentre(9, 17).y(), 0.015 - 0.0015, 1e-12);
}

TEST(TaxelCalibration, CountsMapToKpaWithOffsetAndSaturation) {
  TactileFrame f;
  f.counts.assign(180, 1000);
  f.counts[0] = 1000 + 7000;  // half of full scale above the offset
  f.counts[1] = 16383;        // beyond full scale
  f.counts[2] = 900;          // below the offset
  TaxelCalibration c;
  c.offset_counts.assign(180, 1000.0);
  const PressureFrame p = toPressure(f, c);
  EXPECT_NEAR(p.at(0, 0), 0.5 * 5 * kPsiToKpa, 1e-9);
  EXPECT_NEAR(p.at(0, 1), 5 * kPsiToKpa, 1e-9);
  EXPECT_DOUBLE_EQ(p.at(0, 2), 0.0);
  EXPECT_DOUBLE_EQ(p.at(5, 5), 0.0);
  EXPECT_EQ(p.count(0.1), 2);
  f.counts.resize(10);
  EXPECT_THROW(toPressure(f, c), Error);
}

TEST(FoamModel, PressureAndCompressionAreInverse) {
  const FoamModel foam;
  EXPECT_NEAR(foam.pressureKpa(0.001), 15.0, 1e-12);
  EXPECT_NEAR(foam.compressionFor(15.0), 0.001, 1e-12);
  EXPECT_DOUBLE_EQ(foam.compressionFor(1e6), foam.thickness);
  EXPECT_DOUBLE_EQ(foam.pressureKpa(-1.0), 0.0);
}

TEST(ContactPoints, TaxelCentresArePushedInByTheFoamCompression) {
  PressureFrame p;
  p.kpa.assign(180, 0.0);
  p.kpa[2 * 18 + 5] = 15.0;  // row 2, col 5: 1 mm of compression
  p.kpa[0] = 0.3;            // below the threshold
  const PadGeometry g;
  Pose base_from_pad = Pose::Identity();
  base_from_pad.translation() = Eigen::Vector3d(0.4, 0.1, 0.2);
  const auto pts = contactPoints(p, base_from_pad, g, FoamModel{}, 0.5);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].row, 2);
  EXPECT_EQ(pts[0].col, 5);
  EXPECT_NEAR(pts[0].compression, 0.001, 1e-12);
  EXPECT_NEAR(pts[0].pad.z(), -0.001, 1e-12);
  EXPECT_NEAR((pts[0].base -
               (base_from_pad.translation() + g.taxelCentre3d(2, 5) - Eigen::Vector3d(0, 0, 0.001)))
                  .norm(),
              0.0, 1e-12);
}

TEST(PadFrames, PadsFaceEachOtherAcrossTheClosingAxis) {
  const Pose p0 = tcpFromPad(0, 0.04), p1 = tcpFromPad(1, 0.04);
  EXPECT_NEAR(p0.translation().y(), -0.02, 1e-12);
  EXPECT_NEAR(p1.translation().y(), 0.02, 1e-12);
  EXPECT_NEAR(p0.linear().col(2).dot(Eigen::Vector3d::UnitY()), 1.0, 1e-12);
  EXPECT_NEAR(p1.linear().col(2).dot(Eigen::Vector3d::UnitY()), -1.0, 1e-12);
  EXPECT_NEAR(p0.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(p1.linear().determinant(), 1.0, 1e-12);
  // Columns run along the approach on both pads.
  EXPECT_NEAR(p0.linear().col(0).x(), 1.0, 1e-12);
  EXPECT_NEAR(p1.linear().col(0).x(), 1.0, 1e-12);
  EXPECT_THROW(tcpFromPad(2, 0.04), Error);
}

}  // namespace
}  // namespace palpate::hw

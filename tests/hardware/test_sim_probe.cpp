#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

#include "hardware_test_util.h"
#include "palpate/core/error.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/sim_rig.h"

namespace palpate::hw {
namespace {

// A 4 x 6 x 10 cm box at the world origin; the grasp comes from above, closes across the 4 cm
// side (x) and puts the pad centres 2.5 cm below the top face.
constexpr double kTop = 0.10;
constexpr double kDepth = 0.025;

Grasp boxGrasp() {
  Grasp g;
  g.id = 3;
  g.width = 0.04;
  g.frame = graspFrame(Eigen::Vector3d(0, 0, kTop - kDepth), -Eigen::Vector3d::UnitZ(),
                       Eigen::Vector3d::UnitX());
  return g;
}

SimRig boxRig(SimRigParams params = {}) {
  return makeSimRig(test::boxBvh(0.04, 0.06, kTop), params);
}

double meanContactPressure(const PadTrace& pad) {
  if (pad.contacts.empty()) return 0.0;
  double s = 0;
  for (const auto& c : pad.contacts) s += c.pressure_kpa;
  return s / pad.contacts.size();
}

void expectSafe(const SimRig& rig) {
  EXPECT_FALSE(rig.arm->active());
  EXPECT_FALSE(rig.gripper->active());
  EXPECT_FALSE(rig.pads[0]->active());
  EXPECT_FALSE(rig.pads[1]->active());
}

TEST(SimProbe, BoxSqueezedAcrossItsFourCentimetreSideTouchesBothPadsOnTheExpectedTaxels) {
  SimRig rig = boxRig();
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp());
  ASSERT_EQ(rec.outcome, ProbeOutcome::kContact)
      << rec.fault.message << " at " << toString(rec.fault_step);
  EXPECT_TRUE(rec.contact_by_pressure);
  EXPECT_NEAR(rec.contact_width, 0.04, 0.0005);
  EXPECT_LT(rec.squeezed_width, rec.contact_width);
  const PadGeometry g;
  for (int k = 0; k < 2; ++k) {
    const PadTrace& pad = rec.pads[k];
    ASSERT_EQ(pad.frames.size(), 10u);
    // Expected: every taxel whose centre lies below the top face, i.e. columns 1..17 (column 0
    // is 1 mm above the box), all rows (the box is 6 cm deep, the pad 3 cm). Column 0 carries
    // only what the foam spreads to it from column 1 (tests/hardware/test_foam.cpp).
    std::vector<int> touched(g.taxels(), 0);
    for (const auto& c : pad.contacts) touched[c.row * g.cols + c.col] = 1;
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 1; c < g.cols; ++c) {
        EXPECT_EQ(touched[r * g.cols + c], 1) << "pad " << k << " taxel " << r << "," << c;
      }
      EXPECT_LT(pad.mean.at(r, 0), 0.35 * pad.mean.at(r, 1)) << "pad " << k << " row " << r;
    }
    // Contact points lie on the box face x = -+2 cm (within the foam model and noise); column
    // 0's pressure is spread load, so its point says where the pad is, not the face.
    for (const auto& c : pad.contacts) {
      if (c.col == 0) continue;
      const Eigen::Vector3d w = rec.world_from_base * c.base;
      EXPECT_NEAR(std::abs(w.x()), 0.02, 3e-4) << "pad " << k;
      EXPECT_LT(w.z(), kTop + 1e-3);
    }
  }
  // Both pads see the same squeeze (the box is centred).
  EXPECT_NEAR(meanContactPressure(rec.pads[0]), meanContactPressure(rec.pads[1]), 1.0);
  // Devices stay up for the next probe; the arm is back at the pre-grasp.
  EXPECT_TRUE(rig.arm->active());
  EXPECT_NEAR((rec.world_from_base * rig.arm->readState().base_from_tcp).translation().z(),
              kTop - kDepth + 0.10, 1e-3);
  ASSERT_FALSE(rec.timings.empty());
  EXPECT_EQ(rec.timings.back().step, ProbeStep::kRetreat);
  EXPECT_GT(rec.total_ms, 0.0);
}

// A grasp 4 mm off the box's centre along the closing axis: the first pad pushes the box until
// the other meets it, so both pads see the same squeeze; with the box fixed only one pad can.
TEST(SimProbe, OffCentreGraspSlidesTheObjectUntilBothPadsTouch) {
  Grasp g = boxGrasp();
  g.frame.translation().x() += 0.004;  // within the 5 mm approach clearance per side
  SimRig sliding = boxRig();
  const ProbeRecord slid = probeGrasp(sliding.devices(), g);
  ASSERT_EQ(slid.outcome, ProbeOutcome::kContact) << slid.fault.message;
  EXPECT_NEAR(slid.contact_width, 0.04, 0.0005);
  EXPECT_GT(slid.pads[0].contacts.size(), 100u);
  EXPECT_GT(slid.pads[1].contacts.size(), 100u);
  EXPECT_NEAR(meanContactPressure(slid.pads[0]), meanContactPressure(slid.pads[1]), 1.0);

  SimRigParams fixed;
  fixed.max_slide = 0.0;
  SimRig stuck = boxRig(fixed);
  const ProbeRecord rec = probeGrasp(stuck.devices(), g);
  ASSERT_NE(rec.outcome, ProbeOutcome::kFault) << rec.fault.message;
  EXPECT_EQ(std::min(rec.pads[0].contacts.size(), rec.pads[1].contacts.size()), 0u);

  SimRigParams bad;
  bad.max_slide = -0.01;
  EXPECT_THROW(boxRig(bad), palpate::Error);
}

TEST(SimProbe, PressureRisesWithTheSqueeze) {
  std::vector<double> mean;
  for (double squeeze : {0.0005, 0.001, 0.002, 0.003}) {
    SimRig rig = boxRig();
    ProbeParams p;
    p.squeeze = squeeze;  // distance-limited, with a force limit that does not stop it first
    p.squeeze_force = 60.0;
    const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
    ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
    mean.push_back(0.5 * (meanContactPressure(rec.pads[0]) + meanContactPressure(rec.pads[1])));
  }
  for (std::size_t i = 1; i < mean.size(); ++i) {
    EXPECT_GT(mean[i], mean[i - 1] + 1.0) << "squeeze step " << i;
  }
  // 3 mm of squeeze (1.5 mm per pad + the contact threshold) stays under 5 psi.
  EXPECT_LT(mean.back(), 5 * kPsiToKpa);
}

TEST(SimProbe, EmptyAirGivesNoContact) {
  SimRig rig = makeSimRig(nullptr);
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp());
  ASSERT_EQ(rec.outcome, ProbeOutcome::kNoContact) << rec.fault.message;
  EXPECT_FALSE(rec.contact_by_gripper);
  EXPECT_FALSE(rec.contact_by_pressure);
  EXPECT_TRUE(rec.pads[0].contacts.empty());
  EXPECT_TRUE(rec.pads[1].contacts.empty());
  EXPECT_NEAR(rec.squeezed_width, 0.0, 1e-9);  // closed all the way
  EXPECT_LT(rec.pads[0].mean.max(), 0.5);      // tared noise only
}

TEST(SimProbe, GraspBesideTheBoxGivesNoContact) {
  SimRig rig = boxRig();
  Grasp g = boxGrasp();
  g.frame.translation().y() = 0.12;
  const ProbeRecord rec = probeGrasp(rig.devices(), g);
  EXPECT_EQ(rec.outcome, ProbeOutcome::kNoContact) << rec.fault.message;
}

TEST(SimProbe, SameSeedSameRecord) {
  SimRig a = boxRig(), b = boxRig();
  const ProbeRecord ra = probeGrasp(a.devices(), boxGrasp());
  const ProbeRecord rb = probeGrasp(b.devices(), boxGrasp());
  ASSERT_EQ(ra.outcome, ProbeOutcome::kContact);
  EXPECT_EQ(ra.pads[0].mean.kpa, rb.pads[0].mean.kpa);
  EXPECT_EQ(ra.total_ms, rb.total_ms);
}

TEST(SimProbe, DeepSqueezeSaturatesAtFivePsi) {
  SimRig rig = boxRig();
  ProbeParams p;
  p.squeeze = 0.005;  // 2.5 mm per pad: 37.5 kPa of foam pressure, beyond the 34.47 kPa range
  p.squeeze_force = 130.0;
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
  ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
  const double full = 5 * kPsiToKpa;
  for (const auto& pad : rec.pads) {
    EXPECT_NEAR(pad.mean.max(), full, 0.05);
    for (double v : pad.mean.kpa) EXPECT_LE(v, full + 1e-9);
    // Saturated taxels give the foam's full compression at 5 psi, not the true one.
    for (const auto& c : pad.contacts) EXPECT_LE(c.compression, full / 15000.0 + 1e-9);
  }
}

TEST(SimProbe, JawsDetectTheContactWhenThePressureThresholdIsHigh) {
  SimRig rig = boxRig();
  ProbeParams p;
  p.contact_pressure_kpa = 30.0;  // the 20 N stall (gOBJ = 2) comes first
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
  ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
  EXPECT_TRUE(rec.contact_by_gripper);
  EXPECT_FALSE(rec.contact_by_pressure);
  // 20 N over 17 x 10 taxels of 9.2 mm^2 at 15 kPa/mm: ~0.85 mm of foam per pad.
  EXPECT_NEAR(0.04 - rec.contact_width, 2 * 0.00085, 0.0004);
}

TEST(SimTactilePad, TareRemovesTheBaselineOffsets) {
  SimRig rig = makeSimRig(nullptr);
  SimTactilePad& pad = *rig.pads[0];
  ASSERT_TRUE(pad.bringUp());
  TactileFrame f;
  ASSERT_TRUE(pad.read(f));
  EXPECT_EQ(f.counts.size(), 180u);
  const PressureFrame raw = pad.pressure(f);
  EXPECT_GT(raw.sum() / 180, 1.5);  // ~1000 counts of offset = ~2.5 kPa before the tare
  ASSERT_TRUE(pad.tare(8, std::chrono::milliseconds(10)));
  ASSERT_TRUE(pad.read(f));
  EXPECT_LT(pad.pressure(f).max(), 0.1);
  TactileFrame g;
  rig.clock->advance(std::chrono::milliseconds(3));
  ASSERT_TRUE(pad.read(g));
  EXPECT_GT(g.stamp, f.stamp);
  EXPECT_NE(f.counts, g.counts);  // fresh noise per frame
}

struct ArmFaultCase {
  SimArmFaultKind kind;
  int on_move;
  FaultCode code;
  ProbeStep step;
  bool arm_in_error;
};

class SimProbeArmFault : public ::testing::TestWithParam<ArmFaultCase> {};

TEST_P(SimProbeArmFault, EndsInErrorWithTheReasonAndTheStep) {
  const ArmFaultCase c = GetParam();
  SimRigParams params;
  params.arm.faults.push_back({c.kind, c.on_move, 0.6});
  SimRig rig = boxRig(params);
  ProbeRecord rec;
  ASSERT_NO_THROW(rec = probeGrasp(rig.devices(), boxGrasp()));
  EXPECT_EQ(rec.outcome, ProbeOutcome::kFault);
  EXPECT_EQ(rec.fault.code, c.code) << rec.fault.message;
  EXPECT_EQ(rec.fault_step, c.step);
  EXPECT_FALSE(rec.fault.message.empty());
  EXPECT_EQ(rig.arm->state() == LifecycleState::kError, c.arm_in_error);
  expectSafe(rig);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, SimProbeArmFault,
    ::testing::Values(
        ArmFaultCase{SimArmFaultKind::kAbort, 1, FaultCode::kAborted, ProbeStep::kApproach, true},
        ArmFaultCase{SimArmFaultKind::kOutsideWorkspace, 0, FaultCode::kOutsideWorkspace,
                     ProbeStep::kPreGrasp, false},
        ArmFaultCase{SimArmFaultKind::kEmergencyStop, 0, FaultCode::kEmergencyStop,
                     ProbeStep::kPreGrasp, true},
        ArmFaultCase{SimArmFaultKind::kPoseNotReached, 1, FaultCode::kPoseNotReached,
                     ProbeStep::kApproach, true},
        ArmFaultCase{SimArmFaultKind::kAbort, 2, FaultCode::kAborted, ProbeStep::kRetreat, true}));

TEST(SimProbe, UnreachableGraspFaultsAtThePreGrasp) {
  SimRig rig = boxRig();
  Grasp g = boxGrasp();
  g.frame.translation() = Eigen::Vector3d(0, 1.5, 0.05);  // 2 m from the base
  const ProbeRecord rec = probeGrasp(rig.devices(), g);
  EXPECT_EQ(rec.fault.code, FaultCode::kOutsideWorkspace);
  EXPECT_EQ(rec.fault_step, ProbeStep::kPreGrasp);
  expectSafe(rig);
}

TEST(SimProbe, GripperFaultOnContactEndsInError) {
  SimRigParams params;
  params.jaws.fault_on_contact = 0x0E;  // overcurrent as the jaws stall
  SimRig rig = boxRig(params);
  ProbeParams p;
  p.contact_pressure_kpa = 30.0;  // let the jaws, not the pads, detect the contact
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
  EXPECT_EQ(rec.fault.code, FaultCode::kDeviceFault) << rec.fault.message;
  EXPECT_NE(rec.fault.message.find("overcurrent"), std::string::npos);
  EXPECT_EQ(rec.fault_step, ProbeStep::kClose);
  EXPECT_EQ(rig.gripper->state(), LifecycleState::kError);
  expectSafe(rig);
}

TEST(SimProbe, GripperLinkDownFaultsInPrepare) {
  SimRig rig = boxRig();
  rig.gripper->setLinkDown(true);
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp());
  EXPECT_EQ(rec.fault.code, FaultCode::kTimeout) << rec.fault.message;
  EXPECT_EQ(rec.fault_step, ProbeStep::kPrepare);
  EXPECT_EQ(rig.gripper->state(), LifecycleState::kError);
  expectSafe(rig);
}

TEST(SimProbe, SlowGripperTimesOutWhileClosing) {
  SimRig rig = boxRig();
  ProbeParams p;
  p.gripper_timeout = std::chrono::milliseconds(100);  // closing 5 mm at 20 mm/s needs 250 ms
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
  EXPECT_EQ(rec.fault.code, FaultCode::kTimeout) << rec.fault.message;
  EXPECT_EQ(rec.fault_step, ProbeStep::kClose);
  expectSafe(rig);
}

TEST(SimProbe, TactileLinkFailureFaultsWhileClosing) {
  SimRigParams params;
  params.tactile.fail_after_reads = 12;  // 5 tare frames, then 7 polls while closing
  SimRig rig = boxRig(params);
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp());
  EXPECT_EQ(rec.fault.code, FaultCode::kCommunication) << rec.fault.message;
  EXPECT_EQ(rec.fault_step, ProbeStep::kClose);
  EXPECT_EQ(rig.pads[0]->state(), LifecycleState::kError);
  expectSafe(rig);
}

TEST(SimProbe, BadParamsAndMissingDevicesAreFaultsNotExceptions) {
  SimRig rig = boxRig();
  ProbeParams p;
  p.frames = 0;
  ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(), p);
  EXPECT_EQ(rec.fault.code, FaultCode::kInvalidCommand);
  ProbeRig none;
  rec = probeGrasp(none, boxGrasp());
  EXPECT_EQ(rec.fault.code, FaultCode::kInvalidCommand);
  Grasp bad = boxGrasp();
  bad.frame.translation().x() = std::nan("");
  rec = probeGrasp(rig.devices(), bad);
  EXPECT_EQ(rec.fault.code, FaultCode::kInvalidCommand);
}

TEST(SimProbe, RecoveredRigProbesAgainAfterAnEmergencyStop) {
  SimRigParams params;
  params.arm.faults.push_back({SimArmFaultKind::kEmergencyStop, 0, 0.3});
  SimRig rig = boxRig(params);
  ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp());
  ASSERT_EQ(rec.fault.code, FaultCode::kEmergencyStop);
  // Without recovery the next probe refuses to start.
  rec = probeGrasp(rig.devices(), boxGrasp());
  EXPECT_EQ(rec.fault.code, FaultCode::kWrongState);
  EXPECT_EQ(rec.fault_step, ProbeStep::kPrepare);
  ASSERT_TRUE(rig.arm->recover());
  rec = probeGrasp(rig.devices(), boxGrasp());
  EXPECT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
}

}  // namespace
}  // namespace palpate::hw

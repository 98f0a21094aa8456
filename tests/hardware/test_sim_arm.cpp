#include <cmath>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/hardware/sim/sim_arm.h"

namespace palpate::hw {
namespace {

struct Fixture {
  std::shared_ptr<ManualClock> clock = makeManualClock();
  std::shared_ptr<Gen3Kinematics> kin = std::make_shared<Gen3Kinematics>();
  SimArm arm;
  explicit Fixture(SimArmParams p = {}) : arm(kin, clock, p) {}
};

TEST(Lifecycle, OnlyActiveMovesAndTransitionsFollowTheStateMachine) {
  Fixture f;
  const JointVector target = Gen3Kinematics::home();
  EXPECT_EQ(f.arm.moveToJoints(target, std::chrono::seconds(5)).code, FaultCode::kWrongState);
  EXPECT_EQ(f.arm.activate().code, FaultCode::kWrongState);  // needs configure first
  EXPECT_EQ(f.arm.state(), LifecycleState::kUnconfigured);
  ASSERT_TRUE(f.arm.configure());
  EXPECT_EQ(f.arm.state(), LifecycleState::kInactive);
  EXPECT_EQ(f.arm.moveToJoints(target, std::chrono::seconds(5)).code, FaultCode::kWrongState);
  ASSERT_TRUE(f.arm.activate());
  EXPECT_TRUE(f.arm.moveToJoints(target, std::chrono::seconds(5)));
  ASSERT_TRUE(f.arm.deactivate());
  EXPECT_EQ(f.arm.cleanup().ok(), true);
  EXPECT_EQ(f.arm.state(), LifecycleState::kUnconfigured);
  EXPECT_EQ(f.arm.recover().code, FaultCode::kWrongState);  // not in error
}

TEST(SimArm, JointMoveTakesTheTimeOfTheSpeedLimitOnTheInjectedClock) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  JointVector q = f.arm.readState().q;
  q[0] += 1.0;  // 1 rad on J1 at 0.8727 rad/s, ramps v/a = 0.436 s
  const TimePoint t0 = f.clock->now();
  ASSERT_TRUE(f.arm.moveToJoints(q, std::chrono::seconds(10)));
  const double s = toSeconds(f.clock->now() - t0);
  EXPECT_NEAR(s, 0.005 + 1.0 / 0.8727 + 0.8727 / 2.0, 1e-6);
  EXPECT_NEAR((f.arm.readState().q - q).norm(), 0.0, 1e-12);
}

TEST(SimArm, ShortMoveNeverReachesCruiseSpeed) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  JointVector q = f.arm.readState().q;
  q[2] += 0.1;  // 0.1 rad < v^2 / a = 0.38 rad: a triangular profile, 2 sqrt(d / a)
  const TimePoint t0 = f.clock->now();
  ASSERT_TRUE(f.arm.moveToJoints(q, std::chrono::seconds(10)));
  EXPECT_NEAR(toSeconds(f.clock->now() - t0), 0.005 + 2 * std::sqrt(0.1 / 2.0), 1e-6);
}

TEST(SimArm, LinearMoveFollowsAStraightLineAndReachesThePose) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  Pose target = f.arm.readState().base_from_tcp;
  target.translation() += Eigen::Vector3d(0.0, 0.0, -0.10);
  ASSERT_TRUE(f.arm.moveToPose(target, MotionKind::kLinear, std::chrono::seconds(10)))
      << f.arm.lastFault().message;
  EXPECT_LT(positionError(f.arm.readState().base_from_tcp, target), 1e-3);
  // 0.10 m at the 0.5 m/s Cartesian limit is at least 0.2 s.
  EXPECT_GE(toSeconds(f.arm.lastMoveDuration()), 0.2);
}

TEST(SimArm, TimeoutStopsTheMovePartWay) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  JointVector q = f.arm.readState().q;
  q[0] += 2.0;
  const Status s = f.arm.moveToJoints(q, std::chrono::milliseconds(500));
  EXPECT_EQ(s.code, FaultCode::kTimeout);
  const double moved = f.arm.readState().q[0] - Gen3Kinematics::home()[0];
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 2.0);
  EXPECT_TRUE(f.arm.active());  // a timeout is not a device fault
}

TEST(SimArm, EmergencyStopPutsTheArmInErrorUntilRecovered) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  f.arm.pressEmergencyStop();
  EXPECT_EQ(f.arm.state(), LifecycleState::kError);
  EXPECT_EQ(f.arm.lastFault().code, FaultCode::kEmergencyStop);
  EXPECT_EQ(f.arm.moveToJoints(Gen3Kinematics::home(), std::chrono::seconds(1)).code,
            FaultCode::kWrongState);
  EXPECT_EQ(f.arm.bringUp().code, FaultCode::kWrongState);
  ASSERT_TRUE(f.arm.recover());
  EXPECT_TRUE(f.arm.bringUp());
}

TEST(SimArm, InjectedPoseNotReachedIsDetectedFromTheFeedbackPose) {
  SimArmParams p;
  p.faults.push_back({SimArmFaultKind::kPoseNotReached, 0, 0.9});
  Fixture f(p);
  ASSERT_TRUE(f.arm.bringUp());
  Pose target = f.arm.readState().base_from_tcp;
  target.translation().x() += 0.1;
  const Status s = f.arm.moveToPose(target, MotionKind::kJoint, std::chrono::seconds(10));
  EXPECT_EQ(s.code, FaultCode::kPoseNotReached);
  EXPECT_NE(s.message.find("mm"), std::string::npos);
  EXPECT_EQ(f.arm.state(), LifecycleState::kError);
}

TEST(SimArm, UnreachableTargetIsRefusedWithoutMoving) {
  Fixture f;
  ASSERT_TRUE(f.arm.bringUp());
  const JointVector before = f.arm.readState().q;
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0, 0.5);
  EXPECT_EQ(f.arm.moveToPose(far, MotionKind::kJoint, std::chrono::seconds(5)).code,
            FaultCode::kOutsideWorkspace);
  EXPECT_EQ(f.arm.readState().q, before);
  JointVector bad = before;
  bad[3] = 3.0;  // beyond J4's 2.57 rad
  EXPECT_EQ(f.arm.moveToJoints(bad, std::chrono::seconds(5)).code, FaultCode::kOutsideWorkspace);
}

TEST(SimArm, InvalidParamsThrow) {
  auto kin = std::make_shared<Gen3Kinematics>();
  SimArmParams p;
  p.initial[1] = 3.0;
  EXPECT_THROW(SimArm(kin, makeManualClock(), p), Error);
  EXPECT_THROW(SimArm(nullptr, makeManualClock()), Error);
  EXPECT_THROW(SimArm(kin, nullptr), Error);
}

}  // namespace
}  // namespace palpate::hw

#pragma once

#include "palpate/core/types.h"
#include "palpate/hardware/device.h"
#include "palpate/hardware/kinematics.h"

namespace palpate::hw {

struct ArmState {
  JointVector q = JointVector::Zero();    // rad
  Pose base_from_tcp = Pose::Identity();  // feedback pose of the TCP in the robot base frame
  TimePoint stamp{};
};

enum class MotionKind {
  kJoint,   // joint-space interpolation to an IK solution (fast, path not straight)
  kLinear,  // straight TCP line with slerped orientation (approach and retreat)
};

// Tolerances for "the pose was reached": the real Gen3 can report ACTION_END without reaching the
// target (docs/method.md "Hardware facts"), so every move is checked against the feedback pose.
struct ArmTolerances {
  double position = 1e-3;                 // m
  double orientation = 0.5 * M_PI / 180;  // rad
};

// A robot arm. Moves block until the action ends, faults, or `timeout` passes on the device's
// clock; afterwards the feedback pose is compared with the target (kPoseNotReached, a fault).
// Backends (simulator, Kortex) implement the do* hooks.
class Arm : public Device {
 public:
  Arm(std::string name, ClockPtr clock, ArmTolerances tolerances = {})
      : Device(std::move(name), std::move(clock)), tolerances_(tolerances) {}

  Status moveToPose(const Pose& base_from_tcp, MotionKind kind, Duration timeout);
  Status moveToJoints(const JointVector& q, Duration timeout);
  // Stops any motion; allowed in every state (safety first).
  virtual Status stop() = 0;
  virtual ArmState readState() const = 0;
  const ArmTolerances& tolerances() const { return tolerances_; }

 protected:
  virtual Status doMoveToPose(const Pose& base_from_tcp, MotionKind kind, Duration timeout) = 0;
  virtual Status doMoveToJoints(const JointVector& q, Duration timeout) = 0;

 private:
  Status checkReached(const Pose& target);
  ArmTolerances tolerances_;
};

}  // namespace palpate::hw

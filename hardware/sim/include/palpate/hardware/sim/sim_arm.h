#pragma once

#include <memory>
#include <vector>

#include "palpate/hardware/arm.h"
#include "palpate/hardware/kinematics.h"

namespace palpate::hw {

enum class SimArmFaultKind {
  kAbort,             // the action aborts part-way (ACTION_ABORT): kAborted, arm in kError
  kOutsideWorkspace,  // the target is refused as unreachable: kOutsideWorkspace, arm stays active
  kEmergencyStop,     // the e-stop is pressed part-way: kEmergencyStop, arm in kError
  kPoseNotReached,    // the action "ends" part-way without reaching the target: kPoseNotReached
};
const char* toString(SimArmFaultKind kind);

struct SimArmFault {
  SimArmFaultKind kind = SimArmFaultKind::kAbort;
  int on_move = 0;           // index of the move command it hits (0 = the first after creation)
  double at_fraction = 0.5;  // where along the trajectory it happens, [0, 1]
};

struct SimArmParams {
  JointVector initial = Gen3Kinematics::home();  // joint position at creation (rad)
  std::vector<SimArmFault> faults;               // injected faults, by move index
  IkParams ik;                                   // inverse kinematics of pose targets
  double linear_step = 0.005;  // m, waypoint spacing of linear moves (IK per waypoint), > 0
  Duration command_latency = std::chrono::milliseconds(5);  // time before motion starts
};

// The simulated Gen3: joint-space trajectories with trapezoidal profiles at the joint speed and
// acceleration limits (linear moves also capped at the Cartesian speed), timed on the injected
// clock. A ManualClock makes every move instantaneous in wall time.
class SimArm final : public Arm {
 public:
  SimArm(std::shared_ptr<const Gen3Kinematics> kinematics, ClockPtr clock, SimArmParams params = {},
         ArmTolerances tolerances = {});

  Status stop() override;
  ArmState readState() const override;

  void injectFault(const SimArmFault& fault) { params_.faults.push_back(fault); }
  // Presses the e-stop now (between moves): the arm faults with kEmergencyStop.
  void pressEmergencyStop();
  int movesCommanded() const { return moves_; }
  Duration lastMoveDuration() const { return last_duration_; }
  const Gen3Kinematics& kinematics() const { return *kinematics_; }

 protected:
  Status doMoveToPose(const Pose& base_from_tcp, MotionKind kind, Duration timeout) override;
  Status doMoveToJoints(const JointVector& q, Duration timeout) override;
  void onError() override {}

 private:
  // Joint waypoints; runs them with timing, faults and timeout.
  Status execute(const std::vector<JointVector>& path, const std::vector<double>& cart_lengths,
                 Duration timeout, const SimArmFault* fault);
  const SimArmFault* faultFor(int move, SimArmFaultKind* kind) const;
  double segmentTime(const JointVector& a, const JointVector& b, double cart_length) const;

  std::shared_ptr<const Gen3Kinematics> kinematics_;
  SimArmParams params_;
  JointVector q_;
  int moves_ = 0;
  Duration last_duration_{0};
};

}  // namespace palpate::hw

#include "palpate/hardware/sim/sim_arm.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "palpate/core/error.h"

namespace palpate::hw {

const char* toString(SimArmFaultKind kind) {
  switch (kind) {
    case SimArmFaultKind::kAbort:
      return "abort";
    case SimArmFaultKind::kOutsideWorkspace:
      return "outside_workspace";
    case SimArmFaultKind::kEmergencyStop:
      return "emergency_stop";
    case SimArmFaultKind::kPoseNotReached:
      return "pose_not_reached";
  }
  return "?";
}

SimArm::SimArm(std::shared_ptr<const Gen3Kinematics> kinematics, ClockPtr clock,
               SimArmParams params, ArmTolerances tolerances)
    : Arm("sim_arm", std::move(clock), tolerances),
      kinematics_(std::move(kinematics)),
      params_(std::move(params)) {
  if (!kinematics_) throw Error("SimArm: no kinematics given");
  if (!kinematics_->withinLimits(params_.initial)) {
    throw Error("SimArmParams.initial is outside the joint limits; start from a valid posture");
  }
  if (!(params_.linear_step > 0)) throw Error("SimArmParams.linear_step must be > 0 m");
  for (const auto& f : params_.faults) {
    if (!(f.at_fraction >= 0 && f.at_fraction <= 1))
      throw Error("SimArmFault.at_fraction must be in [0, 1]");
  }
  q_ = params_.initial;
}

Status SimArm::stop() { return {}; }  // moves block, so between calls nothing moves

ArmState SimArm::readState() const {
  ArmState s;
  s.q = q_;
  s.base_from_tcp = kinematics_->baseFromTcp(q_);
  s.stamp = clock()->now();
  return s;
}

void SimArm::pressEmergencyStop() {
  fault(FaultCode::kEmergencyStop, name() + ": emergency stop pressed");
}

const SimArmFault* SimArm::faultFor(int move, SimArmFaultKind* kind) const {
  for (const auto& f : params_.faults) {
    if (f.on_move == move) {
      if (kind) *kind = f.kind;
      return &f;
    }
  }
  return nullptr;
}

// Trapezoidal profile time of the largest joint excursion, or the Cartesian speed limit.
double SimArm::segmentTime(const JointVector& a, const JointVector& b, double cart) const {
  const auto& p = kinematics_->params();
  const double d = (b - a).cwiseAbs().maxCoeff();
  return std::max(d / p.joint_speed, cart / p.cartesian_speed);
}

Status SimArm::execute(const std::vector<JointVector>& path, const std::vector<double>& cart,
                       Duration timeout, const SimArmFault* f) {
  const auto& p = kinematics_->params();
  // Cumulative times along the path; one acceleration ramp at each end (v / a in total).
  std::vector<double> t(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) {
    t[i] = t[i - 1] + segmentTime(path[i - 1], path[i], cart[i - 1]);
  }
  const double moving = t.back();
  // A trapezoidal profile over the path's cruise time: with d = moving * v the distance at cruise
  // speed, T = d / v + v / a when the cruise is reached, else the triangle 2 sqrt(d / a).
  const double v = p.joint_speed, a = p.joint_acceleration;
  const double d = moving * v;
  const double total = d >= v * v / a ? moving + v / a : 2 * std::sqrt(d / a);
  auto at = [&](double fraction) {  // joint position at a fraction of the path's time
    const double target = std::clamp(fraction, 0.0, 1.0) * moving;
    if (path.size() == 1 || moving <= 0) return path.back();
    auto it = std::upper_bound(t.begin(), t.end(), target);
    const std::size_t i =
        std::min<std::size_t>(std::max<std::ptrdiff_t>(it - t.begin(), 1), path.size() - 1);
    const double seg = t[i] - t[i - 1];
    const double u = seg > 0 ? (target - t[i - 1]) / seg : 1.0;
    return JointVector(path[i - 1] + u * (path[i] - path[i - 1]));
  };
  const double latency = toSeconds(params_.command_latency);
  if (f) {
    const double frac = f->at_fraction;
    clock()->sleepFor(fromSeconds(latency + frac * total));
    q_ = at(frac);
    last_duration_ = fromSeconds(frac * total);
    std::ostringstream os;
    os << name() << ": move " << moves_ - 1 << " ";
    switch (f->kind) {
      case SimArmFaultKind::kAbort:
        os << "aborted by the controller at " << frac * 100 << "% (injected)";
        return fault(FaultCode::kAborted, os.str());
      case SimArmFaultKind::kEmergencyStop:
        os << "stopped by the emergency stop at " << frac * 100 << "% (injected)";
        return fault(FaultCode::kEmergencyStop, os.str());
      case SimArmFaultKind::kPoseNotReached:
        return {};  // "ACTION_END" short of the target; Arm::moveToPose compares the pose
      case SimArmFaultKind::kOutsideWorkspace:
        break;
    }
  }
  const double allowed = toSeconds(timeout);
  if (latency + total > allowed) {
    const double frac = moving > 0 ? std::max(0.0, allowed - latency) / total : 0.0;
    clock()->sleepFor(timeout);
    q_ = at(frac);
    last_duration_ = timeout;
    std::ostringstream os;
    os << name() << ": move needs " << total << " s, timeout " << allowed << " s; stopped";
    return Status::fail(FaultCode::kTimeout, os.str());
  }
  clock()->sleepFor(fromSeconds(latency + total));
  q_ = path.back();
  last_duration_ = fromSeconds(total);
  return {};
}

Status SimArm::doMoveToJoints(const JointVector& q, Duration timeout) {
  const int move = moves_++;
  if (!kinematics_->withinLimits(q)) {
    return Status::fail(FaultCode::kOutsideWorkspace,
                        name() + ": the joint target is outside the joint limits");
  }
  SimArmFaultKind kind{};
  const SimArmFault* f = faultFor(move, &kind);
  if (f && kind == SimArmFaultKind::kOutsideWorkspace) {
    return Status::fail(FaultCode::kOutsideWorkspace,
                        name() + ": joint target refused as outside the workspace (injected)");
  }
  const Pose a = kinematics_->baseFromTcp(q_), b = kinematics_->baseFromTcp(q);
  return execute({q_, q}, {positionError(a, b)}, timeout, f);
}

Status SimArm::doMoveToPose(const Pose& target, MotionKind kind, Duration timeout) {
  const int move = moves_++;
  SimArmFaultKind fk{};
  const SimArmFault* f = faultFor(move, &fk);
  std::ostringstream where;
  where << "(" << target.translation().transpose() << ") m";
  if (f && fk == SimArmFaultKind::kOutsideWorkspace) {
    return Status::fail(FaultCode::kOutsideWorkspace, name() + ": target " + where.str() +
                                                          " is outside the workspace (injected)");
  }
  std::vector<JointVector> path = {q_};
  std::vector<double> cart;
  if (kind == MotionKind::kJoint) {
    const auto sol = kinematics_->inverse(target, q_, params_.ik);
    if (!sol) {
      return Status::fail(FaultCode::kOutsideWorkspace,
                          name() + ": no IK solution within the joint limits for " + where.str());
    }
    path.push_back(*sol);
    cart.push_back(positionError(kinematics_->baseFromTcp(q_), target));
  } else {
    const Pose start = kinematics_->baseFromTcp(q_);
    const double length = positionError(start, target);
    const double angle = rotationError(start, target);
    // Waypoints every linear_step (and every ~2 deg of rotation), each solved from the last.
    const int steps = std::max(
        1, static_cast<int>(std::ceil(std::max(length / params_.linear_step, angle / 0.035))));
    const Eigen::Quaterniond q0(start.linear()), q1(target.linear());
    IkParams local = params_.ik;
    local.random_seeds = 0;  // stay on the same branch: a jump would sweep through the scene
    for (int k = 1; k <= steps; ++k) {
      const double u = static_cast<double>(k) / steps;
      Pose w = Pose::Identity();
      w.linear() = q0.slerp(u, q1).toRotationMatrix();
      w.translation() = (1 - u) * start.translation() + u * target.translation();
      const auto sol = kinematics_->inverse(w, path.back(), local);
      if (!sol || (*sol - path.back()).cwiseAbs().maxCoeff() > 0.5) {
        return Status::fail(FaultCode::kOutsideWorkspace,
                            name() + ": the straight line to " + where.str() +
                                " leaves the workspace or the joint limits");
      }
      path.push_back(*sol);
      cart.push_back(length / steps);
    }
  }
  return execute(path, cart, timeout, f);
}

}  // namespace palpate::hw

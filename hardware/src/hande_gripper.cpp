#include "palpate/hardware/hande_gripper.h"

#include <sstream>

#include "palpate/core/error.h"

namespace palpate::hw {

HandEGripper::HandEGripper(std::string name, ClockPtr clock, HandEGripperParams params)
    : Gripper(std::move(name), std::move(clock), params.geometry), params_(params) {
  if (params_.poll_period.count() <= 0 || params_.activation_timeout.count() <= 0) {
    throw Error("HandEGripperParams: poll_period and activation_timeout must be > 0");
  }
}

Status HandEGripper::onActivate() {
  last_ = HandECommand{};
  if (Status s = writeOutputs(encodeCommand(last_)); !s) return s;  // clear: rACT = 0
  last_.activate = true;
  if (Status s = writeOutputs(encodeCommand(last_)); !s) return s;
  const TimePoint start = clock()->now();
  for (;;) {
    HandERegisters r;
    if (Status s = readInputs(r); !s) return s;
    const HandEStatus st = decodeStatus(r);
    if (st.fault != 0 && st.fault != 0x05) {
      std::ostringstream os;
      os << name() << ": activation failed, gFLT 0x" << std::hex << int(st.fault) << ": "
         << describeHandEFault(st.fault);
      return Status::fail(FaultCode::kDeviceFault, os.str());
    }
    if (st.activated && st.activation == HandEActivation::kDone) return {};
    if (clock()->now() - start >= params_.activation_timeout) {
      std::ostringstream os;
      os << name() << ": activation not complete after "
         << toMilliseconds(params_.activation_timeout) << " ms (gSTA " << int(st.activation)
         << "); check power and that the fingers are free";
      return Status::fail(FaultCode::kTimeout, os.str());
    }
    clock()->sleepFor(params_.poll_period);
  }
}

Status HandEGripper::onDeactivate() { return stop(); }

void HandEGripper::onError() {
  if (!linkOpen()) return;
  HandECommand hold = last_;
  hold.go = false;
  (void)writeOutputs(encodeCommand(hold));  // best effort: stop moving
}

Status HandEGripper::command(const GripperCommand& c) {
  if (Status s = requireActive("command"); !s) return s;
  if (Status s = checkCommand(c); !s) return s;
  const auto& g = geometry();
  HandECommand next;
  next.activate = true;
  next.go = true;
  next.position = g.positionFor(c.width);
  next.speed = g.speedByte(c.speed);
  next.force = g.forceByte(c.force);
  if (Status s = writeOutputs(encodeCommand(next)); !s) return fault(s);
  last_ = next;
  return {};
}

Status HandEGripper::stop() {
  if (!linkOpen()) return {};
  HandECommand hold = last_;
  hold.go = false;
  if (Status s = writeOutputs(encodeCommand(hold)); !s) {
    return state() == LifecycleState::kError ? s : fault(s);
  }
  last_ = hold;
  return {};
}

Status HandEGripper::toState(const HandERegisters& r, GripperState& state) {
  const HandEStatus st = decodeStatus(r);
  const auto& g = geometry();
  state.width = g.widthFor(st.position);
  state.requested_width = g.widthFor(st.position_echo);
  state.object = st.object;
  state.activated = st.activated;
  state.current = 0.01 * st.current;
  state.device_fault = st.fault;
  state.stamp = clock()->now();
  if (st.fault != 0) {
    std::ostringstream os;
    os << name() << ": gripper fault gFLT 0x" << std::hex << int(st.fault) << ": "
       << describeHandEFault(st.fault);
    return fault(FaultCode::kDeviceFault, os.str());
  }
  if (!st.activated) {
    return fault(FaultCode::kDeviceFault, name() + ": the gripper lost its activation (gACT = 0)");
  }
  return {};
}

Status HandEGripper::read(GripperState& state) {
  if (Status s = requireActive("read"); !s) return s;
  HandERegisters r;
  if (Status s = readInputs(r); !s) return fault(s);
  return toState(r, state);
}

}  // namespace palpate::hw

#include "palpate/hardware/sim/sim_hande.h"

#include "palpate/core/error.h"

namespace palpate::hw {

SimHandE::SimHandE(std::shared_ptr<HandEModel> model, ClockPtr clock, HandEGripperParams params)
    : HandEGripper("sim_hande", std::move(clock), params), model_(std::move(model)) {
  if (!model_) throw Error("SimHandE: no HandEModel given");
}

Status SimHandE::writeOutputs(const HandERegisters& registers) {
  if (link_down_) {
    clock()->sleepFor(params().poll_period);
    return Status::fail(FaultCode::kTimeout, name() + ": no reply from the gripper (link down)");
  }
  model_->writeOutputs(registers);
  return {};
}

Status SimHandE::readInputs(HandERegisters& registers) {
  if (link_down_) {
    clock()->sleepFor(params().poll_period);
    return Status::fail(FaultCode::kTimeout, name() + ": no reply from the gripper (link down)");
  }
  registers = model_->readInputs();
  return {};
}

}  // namespace palpate::hw

#pragma once

#include <memory>

#include "palpate/hardware/hande_gripper.h"
#include "palpate/hardware/sim/hande_model.h"

namespace palpate::hw {

// The in-process simulated Hand-E: the same registers as the real one, answered by a HandEModel
// (which the tests and the simulated world share). Link faults can be injected.
class SimHandE final : public HandEGripper {
 public:
  SimHandE(std::shared_ptr<HandEModel> model, ClockPtr clock, HandEGripperParams params = {});
  // While set, every register access fails as a dead link (kTimeout after one poll period).
  void setLinkDown(bool down) { link_down_ = down; }
  HandEModel& model() { return *model_; }

 protected:
  Status writeOutputs(const HandERegisters& registers) override;
  Status readInputs(HandERegisters& registers) override;
  bool linkOpen() const override { return true; }

 private:
  std::shared_ptr<HandEModel> model_;
  bool link_down_ = false;
};

}  // namespace palpate::hw

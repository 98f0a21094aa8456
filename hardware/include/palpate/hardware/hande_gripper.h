#pragma once

#include <string>

#include "palpate/hardware/gripper.h"
#include "palpate/hardware/hande_registers.h"

namespace palpate::hw {

struct HandEGripperParams {
  HandEGeometry geometry;
  Duration poll_period = std::chrono::milliseconds(10);   // status polling, > 0
  Duration activation_timeout = std::chrono::seconds(5);  // reset -> gSTA = 3
};

// The Hand-E protocol above the transport: activation sequence (clear, rACT, wait for gSTA = 3),
// motion requests, status decoding, gFLT -> kDeviceFault. Backends move the six register bytes:
// HandEModbus over a serial line (libmodbus); the simulator's SimHandE (palpate_hardware_sim) in
// process.
class HandEGripper : public Gripper {
 public:
  HandEGripper(std::string name, ClockPtr clock, HandEGripperParams params);
  Status command(const GripperCommand& command) override;
  Status read(GripperState& state) override;
  Status stop() override;
  const HandEGripperParams& params() const { return params_; }

 protected:
  virtual Status writeOutputs(const HandERegisters& registers) = 0;
  virtual Status readInputs(HandERegisters& registers) = 0;
  // Link opened (kUnconfigured -> kInactive)?
  virtual bool linkOpen() const = 0;

  Status onActivate() override;
  Status onDeactivate() override;
  void onError() override;

 private:
  Status toState(const HandERegisters& registers, GripperState& state);
  HandEGripperParams params_;
  HandECommand last_;
};

}  // namespace palpate::hw

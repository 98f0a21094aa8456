#pragma once

#include <memory>
#include <mutex>

#include "palpate/hardware/clock.h"
#include "palpate/hardware/hande_registers.h"

namespace palpate::hw {

// What the jaws squeeze: the force (N) the object pushes back with when the pads are `width`
// apart; 0 when free, +inf when a rigid part is hit. The simulated world implements it from the
// object mesh and the foam model; tests use simple stand-ins.
class JawLoad {
 public:
  virtual ~JawLoad() = default;
  virtual double force(double width) const = 0;
};

struct HandEModelParams {
  HandEGeometry geometry;
  Duration activation_time = std::chrono::milliseconds(1500);  // reset -> done (the real one
                                                               // opens and closes once)
  double initial_width = 0.050;                                // m, where the jaws are at power-up
  double width_step = 1e-4;  // m, integration step of the contact search, > 0
  // Injected fault: gFLT raised the moment the jaws stall on an object (e.g. 0x0E overcurrent);
  // 0 = none.
  std::uint8_t fault_on_contact = 0;
};

// The Hand-E as its registers see it: activation sequence, motion at the requested speed, stop on
// an object (gOBJ = 2) when the load reaches the requested force, faults. Time comes from the
// clock, read on every register access. Thread-safe (the pty server runs it in its own thread).
class HandEModel {
 public:
  HandEModel(ClockPtr clock, HandEModelParams params = {});

  void writeOutputs(const HandERegisters& registers);  // function 16 at 0x03E8
  HandERegisters readOutputs() const;
  HandERegisters readInputs();  // function 3/4 at 0x07D0
  HandEStatus status();
  double width();  // m, after advancing to now

  void setLoad(std::shared_ptr<const JawLoad> load);
  // Raises gFLT = code (e.g. 0x0E overcurrent): motion stops until a reset (rACT 0 -> 1).
  void injectFault(std::uint8_t code);
  const HandEModelParams& params() const { return params_; }

 private:
  void advance();  // integrates motion and activation up to clock->now(); lock held
  ClockPtr clock_;
  HandEModelParams params_;
  mutable std::mutex mutex_;
  HandECommand command_;
  HandEStatus status_;
  std::shared_ptr<const JawLoad> load_;
  double width_;
  TimePoint last_;
  TimePoint activation_start_{};
  bool motion_pending_ = false;
};

}  // namespace palpate::hw

#include "palpate/hardware/sim/hande_model.h"

#include <algorithm>
#include <cmath>

#include "palpate/core/error.h"

namespace palpate::hw {

HandEModel::HandEModel(ClockPtr clock, HandEModelParams params)
    : clock_(std::move(clock)), params_(params), width_(params.initial_width) {
  if (!clock_) throw Error("HandEModel: no clock given");
  if (!(params_.width_step > 0)) throw Error("HandEModelParams.width_step must be > 0 m");
  const auto& g = params_.geometry;
  if (!(g.open_width > g.closed_width)) {
    throw Error("HandEGeometry: open_width must exceed closed_width (m)");
  }
  width_ = std::clamp(width_, g.closed_width, g.open_width);
  last_ = clock_->now();
  status_.position = g.positionFor(width_);
}

void HandEModel::setLoad(std::shared_ptr<const JawLoad> load) {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  load_ = std::move(load);
}

void HandEModel::injectFault(std::uint8_t code) {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  status_.fault = code;
  motion_pending_ = false;
}

void HandEModel::writeOutputs(const HandERegisters& registers) {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  const HandECommand next = decodeCommand(registers);
  if (!next.activate) {
    // rACT = 0: reset. Clears faults, drops the activation, stops.
    status_.activated = false;
    status_.activation = HandEActivation::kReset;
    status_.fault = 0;
    motion_pending_ = false;
  } else if (!command_.activate) {
    status_.activation = HandEActivation::kActivating;
    status_.fault = 0;
    activation_start_ = clock_->now();
  }
  if (next.go && status_.fault == 0) {
    if (!next.activate) {
      status_.fault = 0x07;  // "activation bit must be set prior to action"
    } else if (status_.activation != HandEActivation::kDone) {
      status_.fault = 0x05;  // "action delayed, activation must complete"
    } else if (!command_.go || next.position != command_.position) {
      motion_pending_ = true;
      status_.object = HandEObject::kMoving;
    }
  }
  if (!next.go) motion_pending_ = false;
  status_.going = next.go;
  status_.position_echo = next.position;
  command_ = next;
}

HandERegisters HandEModel::readOutputs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return encodeCommand(command_);
}

HandERegisters HandEModel::readInputs() {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  return encodeStatus(status_);
}

HandEStatus HandEModel::status() {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  return status_;
}

double HandEModel::width() {
  std::lock_guard<std::mutex> lock(mutex_);
  advance();
  return width_;
}

void HandEModel::advance() {
  const TimePoint now = clock_->now();
  const double dt = std::max(0.0, toSeconds(now - last_));
  last_ = now;
  const auto& g = params_.geometry;
  if (status_.activation == HandEActivation::kActivating &&
      now - activation_start_ >= params_.activation_time) {
    status_.activation = HandEActivation::kDone;
    status_.activated = true;
  }
  std::uint8_t current = 0;
  if (motion_pending_ && status_.activated && status_.fault == 0 && dt > 0) {
    const double target = g.widthFor(command_.position);
    const double force_limit = g.forceFor(command_.force);
    double travel = g.speedFor(command_.speed) * dt;
    const bool closing = target < width_;
    auto blocked = [&](double w) { return closing && load_ && load_->force(w) >= force_limit; };
    if (std::abs(target - width_) < 1e-9) {
      width_ = target;
      status_.object = HandEObject::kAtPosition;
      motion_pending_ = false;
    } else if (blocked(width_)) {
      status_.object = HandEObject::kContactClosing;
      motion_pending_ = false;
      if (params_.fault_on_contact != 0) status_.fault = params_.fault_on_contact;
    }
    while (motion_pending_ && travel > 0) {
      const double step = std::min({travel, params_.width_step, std::abs(target - width_)});
      const double next = width_ + (closing ? -step : step);
      if (blocked(next)) {
        double free = width_, stuck = next;  // bisect the stall width to 1 um
        while (std::abs(free - stuck) > 1e-6) {
          const double mid = 0.5 * (free + stuck);
          (blocked(mid) ? stuck : free) = mid;
        }
        width_ = free;
        status_.object = HandEObject::kContactClosing;
        motion_pending_ = false;
        if (params_.fault_on_contact != 0) status_.fault = params_.fault_on_contact;
        break;
      }
      width_ = next;
      travel -= step;
      if (std::abs(target - width_) < 1e-9) {
        width_ = target;
        status_.object = HandEObject::kAtPosition;
        motion_pending_ = false;
      }
    }
    current = motion_pending_ ? 20 : 0;  // ~0.2 A while moving
  }
  if (status_.object == HandEObject::kContactClosing && status_.going) {
    current = static_cast<std::uint8_t>(
        std::lround(80.0 * g.forceFor(command_.force) / g.max_force));  // holding current
  } else if (motion_pending_) {
    current = 20;
  }
  status_.current = current;
  status_.position = g.positionFor(width_);
}

}  // namespace palpate::hw

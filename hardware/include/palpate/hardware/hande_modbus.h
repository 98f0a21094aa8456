#pragma once

#include <string>

#include "palpate/hardware/hande_gripper.h"

struct _modbus;  // libmodbus context (modbus_t), kept out of the public headers

namespace palpate::hw {

struct HandEModbusParams {
  std::string device;  // serial device path, e.g. /dev/ttyUSB0 (or a pty slave)
  int baud = 115200;   // 8N1 (docs/method.md)
  std::uint8_t slave = kHandESlave;
  Duration response_timeout = std::chrono::milliseconds(200);  // per transaction, > 0
  int retries = 2;  // extra attempts after a timeout or bad CRC, >= 0
  HandEGripperParams gripper;
};

// The real Robotiq Hand-E on Modbus RTU through libmodbus. Configure opens the line and reads the
// status once (a gripper that does not answer fails here with kTimeout); activate runs the
// activation sequence. Transport errors are retried, then fault as kTimeout (no reply) or
// kCommunication (bad CRC, exception reply, line failure).
class HandEModbus final : public HandEGripper {
 public:
  HandEModbus(HandEModbusParams params, ClockPtr clock);
  ~HandEModbus() override;

  int crcErrors() const { return crc_errors_; }  // seen, recovered or not
  int timeouts() const { return timeouts_; }
  const HandEModbusParams& linkParams() const { return link_; }

 protected:
  Status onConfigure() override;
  Status onCleanup() override;
  Status writeOutputs(const HandERegisters& registers) override;
  Status readInputs(HandERegisters& registers) override;
  bool linkOpen() const override { return ctx_ != nullptr; }

 private:
  template <typename Call>
  Status transact(const char* what, Call&& call);
  void close();
  HandEModbusParams link_;
  _modbus* ctx_ = nullptr;
  int crc_errors_ = 0;
  int timeouts_ = 0;
};

}  // namespace palpate::hw

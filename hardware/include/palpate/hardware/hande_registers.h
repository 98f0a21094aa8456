#pragma once

#include <array>
#include <cstdint>

namespace palpate::hw {

// Robotiq Hand-E register map (docs/method.md "Hardware facts"; Hand-E manual, Modbus RTU, slave 9).
constexpr std::uint8_t kHandESlave = 9;
constexpr std::uint16_t kHandEOutputAddress = 0x03E8;  // action requests, function 16
constexpr std::uint16_t kHandEInputAddress = 0x07D0;   // status, function 3 or 4
constexpr int kHandERegisters = 3;                     // 6 bytes each way
using HandERegisters = std::array<std::uint16_t, kHandERegisters>;

// Output bytes: 0 action request (rACT bit 0, rGTO bit 3, rATR bit 4, rARD bit 5), 1-2 reserved,
// 3 position request (0 open .. 255 closed), 4 speed, 5 force. Byte 2k is the high byte of
// register k (Modbus is big-endian).
struct HandECommand {
  bool activate = false;      // rACT: 0 resets (clears faults), 1 activates
  bool go = false;            // rGTO: 1 moves to the requested position, 0 stops
  bool auto_release = false;  // rATR: emergency auto-release
  bool release_open = false;  // rARD: auto-release direction (1 = open)
  std::uint8_t position = 0;  // rPR, 0 open .. 255 closed
  std::uint8_t speed = 0;     // rSP, 0 slowest .. 255 fastest
  std::uint8_t force = 0;     // rFR, 0 least .. 255 most
  bool operator==(const HandECommand& o) const;
};
HandERegisters encodeCommand(const HandECommand& command);
HandECommand decodeCommand(const HandERegisters& registers);

enum class HandEActivation : std::uint8_t { kReset = 0, kActivating = 1, kUnused = 2, kDone = 3 };
enum class HandEObject : std::uint8_t {
  kMoving = 0,          // moving to the requested position, no object detected
  kContactOpening = 1,  // stopped by an object while opening
  kContactClosing = 2,  // stopped by an object while closing
  kAtPosition = 3,      // at the requested position, no object detected
};
const char* toString(HandEObject object);

// Input bytes: 0 status (gACT bit 0, gGTO bit 3, gSTA bits 4-5, gOBJ bits 6-7), 1 reserved,
// 2 fault (gFLT), 3 position request echo (gPR), 4 position (gPO), 5 current (gCU, ~10 mA/count).
struct HandEStatus {
  bool activated = false;                                // gACT
  bool going = false;                                    // gGTO
  HandEActivation activation = HandEActivation::kReset;  // gSTA
  HandEObject object = HandEObject::kMoving;             // gOBJ
  std::uint8_t fault = 0;                                // gFLT, 0 = none
  std::uint8_t position_echo = 0;                        // gPR
  std::uint8_t position = 0;                             // gPO
  std::uint8_t current = 0;                              // gCU
  bool operator==(const HandEStatus& o) const;
};
HandERegisters encodeStatus(const HandEStatus& status);
HandEStatus decodeStatus(const HandERegisters& registers);
// The manual's meaning of a gFLT code.
const char* describeHandEFault(std::uint8_t code);

// Mapping between register values and physical units. Widths are the separation of the pad
// surfaces (m); the Hand-E stroke is 50 mm, 0.15 m/s, up to 130 N (docs/method.md).
struct HandEGeometry {
  double open_width = 0.050;  // m at position 0
  double closed_width = 0.0;  // m at position 255
  double min_speed = 0.020;   // m/s at speed 0 (per jaw separation)
  double max_speed = 0.150;   // m/s at speed 255
  double min_force = 20.0;    // N at force 0 (docs/method.md "Gripper force")
  double max_force = 130.0;   // N at force 255 (about 130 N: docs/method.md "Robotiq Hand-E")

  double widthFor(std::uint8_t position) const;
  std::uint8_t positionFor(double width) const;  // clamped to the stroke
  double speedFor(std::uint8_t speed) const;
  std::uint8_t speedByte(double speed) const;
  double forceFor(std::uint8_t force) const;
  std::uint8_t forceByte(double force) const;
};

}  // namespace palpate::hw

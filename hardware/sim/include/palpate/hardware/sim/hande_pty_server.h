#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "palpate/hardware/modbus_rtu.h"
#include "palpate/hardware/sim/hande_model.h"

namespace palpate::hw {

// Faults of the serial link, injected into the replies of the simulated Hand-E.
enum class LinkFault {
  kNone,
  kSilent,     // no reply (the master times out)
  kBadCrc,     // the reply's CRC is corrupted
  kException,  // a Modbus exception reply (illegal data value)
};

// A simulated Hand-E on a pseudo-terminal: the master side is served by a thread that parses
// Modbus RTU requests (modbus_rtu.h) and answers from a HandEModel, so a driver opening
// devicePath() talks to it over a real serial line (termios, libmodbus framing and CRC).
class HandEPtyServer {
 public:
  explicit HandEPtyServer(std::shared_ptr<HandEModel> model, std::uint8_t slave = 9);
  ~HandEPtyServer();
  HandEPtyServer(const HandEPtyServer&) = delete;
  HandEPtyServer& operator=(const HandEPtyServer&) = delete;

  const std::string& devicePath() const { return path_; }
  // Applies `fault` to the next `replies` replies (-1: until set back to kNone).
  void setLinkFault(LinkFault fault, int replies = -1);
  std::vector<modbus::Bytes> receivedFrames() const;  // CRC-valid requests, in order
  std::vector<modbus::Bytes> sentFrames() const;      // replies as sent (after faults)
  int badCrcRequests() const { return bad_crc_requests_; }

 private:
  void run();
  void handle(const modbus::Request& request, const modbus::Bytes& raw);
  std::shared_ptr<HandEModel> model_;
  std::uint8_t slave_;
  int master_ = -1;
  int slave_fd_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  LinkFault fault_ = LinkFault::kNone;
  int fault_replies_ = 0;
  std::vector<modbus::Bytes> received_, sent_;
  std::atomic<int> bad_crc_requests_{0};
  std::thread thread_;
};

}  // namespace palpate::hw

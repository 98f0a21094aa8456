#include "palpate/hardware/sim/hande_pty_server.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "palpate/core/error.h"
#include "palpate/hardware/hande_registers.h"

namespace palpate::hw {

HandEPtyServer::HandEPtyServer(std::shared_ptr<HandEModel> model, std::uint8_t slave)
    : model_(std::move(model)), slave_(slave) {
  if (!model_) throw Error("HandEPtyServer: no HandEModel given");
  char name[256] = {0};
  termios raw{};
  cfmakeraw(&raw);
  if (openpty(&master_, &slave_fd_, name, &raw, nullptr) != 0) {
    throw Error(std::string("HandEPtyServer: openpty failed: ") + std::strerror(errno) +
                " (is /dev/pts mounted?)");
  }
  path_ = name;
  // The slave end stays open here too, so the master never sees a hang-up between clients.
  thread_ = std::thread([this] { run(); });
}

HandEPtyServer::~HandEPtyServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) ::close(master_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
}

void HandEPtyServer::setLinkFault(LinkFault fault, int replies) {
  std::lock_guard<std::mutex> lock(mutex_);
  fault_ = fault;
  fault_replies_ = replies;
}

std::vector<modbus::Bytes> HandEPtyServer::receivedFrames() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

std::vector<modbus::Bytes> HandEPtyServer::sentFrames() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

void HandEPtyServer::handle(const modbus::Request& req, const modbus::Bytes& raw) {
  using namespace modbus;
  Bytes reply;
  if (req.function == kWriteMultiple && req.address == kHandEOutputAddress &&
      req.count == kHandERegisters) {
    model_->writeOutputs({req.values[0], req.values[1], req.values[2]});
    reply = encodeWriteReply(slave_, req.address, req.count);
  } else if ((req.function == kReadHolding || req.function == kReadInput) &&
             req.address == kHandEInputAddress && req.count >= 1 && req.count <= kHandERegisters) {
    const HandERegisters r = model_->readInputs();
    reply = encodeReadReply(slave_, req.function,
                            std::vector<std::uint16_t>(r.begin(), r.begin() + req.count));
  } else if ((req.function == kReadHolding || req.function == kReadInput) &&
             req.address == kHandEOutputAddress && req.count >= 1 && req.count <= kHandERegisters) {
    const HandERegisters r = model_->readOutputs();
    reply = encodeReadReply(slave_, req.function,
                            std::vector<std::uint16_t>(r.begin(), r.begin() + req.count));
  } else {
    reply = encodeExceptionReply(slave_, req.function, kIllegalAddress);
  }
  LinkFault fault = LinkFault::kNone;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    received_.push_back(raw);
    if (fault_ != LinkFault::kNone && fault_replies_ != 0) {
      fault = fault_;
      if (fault_replies_ > 0 && --fault_replies_ == 0) fault_ = LinkFault::kNone;
    }
  }
  if (fault == LinkFault::kSilent) return;
  if (fault == LinkFault::kBadCrc) reply.back() ^= 0x5A;
  if (fault == LinkFault::kException)
    reply = encodeExceptionReply(slave_, req.function, kIllegalValue);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sent_.push_back(reply);
  }
  std::size_t done = 0;
  while (done < reply.size()) {
    const ssize_t n = ::write(master_, reply.data() + done, reply.size() - done);
    if (n <= 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

void HandEPtyServer::run() {
  modbus::Bytes buffer;
  std::uint8_t chunk[256];
  while (!stop_) {
    pollfd pfd{master_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 10);
    if (ready <= 0) {
      // RTU frames end with 3.5 characters of silence: a stale partial frame is dropped.
      buffer.clear();
      continue;
    }
    if (!(pfd.revents & POLLIN)) continue;
    const ssize_t n = ::read(master_, chunk, sizeof(chunk));
    if (n <= 0) continue;
    buffer.insert(buffer.end(), chunk, chunk + n);
    for (;;) {
      modbus::Request req;
      std::size_t consumed = 0;
      const auto result = modbus::parseRequest(buffer.data(), buffer.size(), req, consumed);
      if (result == modbus::ParseResult::kIncomplete) break;
      const modbus::Bytes raw(buffer.begin(), buffer.begin() + consumed);
      buffer.erase(buffer.begin(), buffer.begin() + consumed);
      if (result == modbus::ParseResult::kBadCrc) {
        ++bad_crc_requests_;  // a slave ignores a frame with a bad CRC
        continue;
      }
      if (result == modbus::ParseResult::kComplete && req.slave == slave_) handle(req, raw);
    }
  }
}

}  // namespace palpate::hw

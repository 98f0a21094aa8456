#include <gtest/gtest.h>

#include "palpate/hardware/hande_registers.h"
#include "palpate/hardware/modbus_rtu.h"

namespace palpate::hw {
namespace {

using modbus::Bytes;

std::vector<std::uint16_t> regs(const HandERegisters& r) { return {r.begin(), r.end()}; }

// Frames from the Hand-E manual (docs/method.md "Hardware facts").
const Bytes kClear = {0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x00,
                      0x00, 0x00, 0x00, 0x00, 0x00, 0x73, 0x30};
const Bytes kActivate = {0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x01,
                         0x00, 0x00, 0x00, 0x00, 0x00, 0x72, 0xE1};
const Bytes kReadStatus = {0x09, 0x03, 0x07, 0xD0, 0x00, 0x03, 0x04, 0x0E};

TEST(ModbusRtu, ManualClearFrameEncodesByteForByte) {
  HandECommand clear;
  EXPECT_EQ(
      modbus::encodeWriteRequest(kHandESlave, kHandEOutputAddress, regs(encodeCommand(clear))),
      kClear);
}

TEST(ModbusRtu, ManualActivationFrameEncodesByteForByte) {
  HandECommand act;
  act.activate = true;
  EXPECT_EQ(modbus::encodeWriteRequest(kHandESlave, kHandEOutputAddress, regs(encodeCommand(act))),
            kActivate);
}

TEST(ModbusRtu, ManualReadStatusFrameEncodesByteForByte) {
  EXPECT_EQ(modbus::encodeReadRequest(kHandESlave, modbus::kReadHolding, kHandEInputAddress, 3),
            kReadStatus);
}

TEST(ModbusRtu, CrcOfTheManualFramesIsTheirLastTwoBytesLowFirst) {
  for (const Bytes& f : {kClear, kActivate, kReadStatus}) {
    const std::uint16_t crc = modbus::crc16(f.data(), f.size() - 2);
    EXPECT_EQ(f[f.size() - 2], crc & 0xFF);
    EXPECT_EQ(f[f.size() - 1], crc >> 8);
    EXPECT_TRUE(modbus::hasValidCrc(f));
  }
  // Check value of the CRC-16/MODBUS catalogue: "123456789" -> 0x4B37.
  const std::string check = "123456789";
  EXPECT_EQ(modbus::crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()),
            0x4B37);
}

TEST(ModbusRtu, ManualFramesDecodeBackToTheirRequests) {
  modbus::Request req;
  std::size_t used = 0;
  ASSERT_EQ(modbus::parseRequest(kActivate.data(), kActivate.size(), req, used),
            modbus::ParseResult::kComplete);
  EXPECT_EQ(used, kActivate.size());
  EXPECT_EQ(req.slave, 9);
  EXPECT_EQ(req.function, 0x10);
  EXPECT_EQ(req.address, 0x03E8);
  ASSERT_EQ(req.values.size(), 3u);
  const HandECommand c = decodeCommand({req.values[0], req.values[1], req.values[2]});
  EXPECT_TRUE(c.activate);
  EXPECT_FALSE(c.go);
  ASSERT_EQ(modbus::parseRequest(kReadStatus.data(), kReadStatus.size(), req, used),
            modbus::ParseResult::kComplete);
  EXPECT_EQ(req.function, 0x03);
  EXPECT_EQ(req.address, 0x07D0);
  EXPECT_EQ(req.count, 3);
}

TEST(ModbusRtu, TruncatedAndCorruptedFramesAreReported) {
  modbus::Request req;
  std::size_t used = 0;
  EXPECT_EQ(modbus::parseRequest(kActivate.data(), 10, req, used),
            modbus::ParseResult::kIncomplete);
  Bytes bad = kActivate;
  bad[9] ^= 0x01;
  EXPECT_EQ(modbus::parseRequest(bad.data(), bad.size(), req, used), modbus::ParseResult::kBadCrc);
  EXPECT_EQ(used, bad.size());
  const Bytes junk = {0x09, 0x2B, 0x00};
  EXPECT_EQ(modbus::parseRequest(junk.data(), junk.size(), req, used),
            modbus::ParseResult::kUnsupported);
}

TEST(ModbusRtu, ReadReplyRoundTrips) {
  const Bytes reply = modbus::encodeReadReply(9, 0x03, {0x3100, 0x00FF, 0xFF00});
  std::vector<std::uint16_t> v;
  ASSERT_TRUE(modbus::decodeReadReply(reply, 9, 0x03, v));
  EXPECT_EQ(v, (std::vector<std::uint16_t>{0x3100, 0x00FF, 0xFF00}));
  Bytes broken = reply;
  broken.back() ^= 1;
  EXPECT_FALSE(modbus::decodeReadReply(broken, 9, 0x03, v));
  EXPECT_FALSE(modbus::decodeReadReply(reply, 8, 0x03, v));
  const Bytes ex = modbus::encodeExceptionReply(9, 0x03, 0x02);
  EXPECT_EQ(ex[1], 0x83);
  EXPECT_FALSE(modbus::decodeReadReply(ex, 9, 0x03, v));
}

TEST(HandERegisters, CommandBitsAndBytesArePlacedAsTheManualSays) {
  HandECommand c;
  c.activate = true;
  c.go = true;
  c.auto_release = true;
  c.release_open = true;
  c.position = 0xAB;
  c.speed = 0x12;
  c.force = 0x34;
  const HandERegisters r = encodeCommand(c);
  EXPECT_EQ(r[0], 0x3900);  // rACT | rGTO | rATR | rARD in byte 0
  EXPECT_EQ(r[1], 0x00AB);  // byte 3 = position
  EXPECT_EQ(r[2], 0x1234);  // byte 4 speed, byte 5 force
  EXPECT_EQ(decodeCommand(r), c);
}

TEST(HandERegisters, StatusFieldsDecodeFromTheirBits) {
  // gACT = 1, gGTO = 1, gSTA = 3, gOBJ = 2 -> 0b1011'1001 = 0xB9.
  const HandEStatus s = decodeStatus({0xB900, 0x0EC8, 0xC40A});
  EXPECT_TRUE(s.activated);
  EXPECT_TRUE(s.going);
  EXPECT_EQ(s.activation, HandEActivation::kDone);
  EXPECT_EQ(s.object, HandEObject::kContactClosing);
  EXPECT_EQ(s.fault, 0x0E);
  EXPECT_EQ(s.position_echo, 0xC8);
  EXPECT_EQ(s.position, 0xC4);
  EXPECT_EQ(s.current, 0x0A);
  EXPECT_EQ(encodeStatus(s), (HandERegisters{0xB900, 0x0EC8, 0xC40A}));
}

TEST(HandEGeometry, PositionCountsMapTheStrokeLinearly) {
  const HandEGeometry g;
  EXPECT_DOUBLE_EQ(g.widthFor(0), 0.050);
  EXPECT_DOUBLE_EQ(g.widthFor(255), 0.0);
  EXPECT_EQ(g.positionFor(0.025), 128);
  EXPECT_EQ(g.positionFor(-1.0), 255);  // clamped
  EXPECT_EQ(g.forceByte(130.0), 255);
  EXPECT_EQ(g.speedByte(0.0), 0);
}

}  // namespace
}  // namespace palpate::hw

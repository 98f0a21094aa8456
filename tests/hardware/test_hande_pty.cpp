// End-to-end tests of the real Hand-E driver (libmodbus) against the simulated Hand-E over a
// pseudo-terminal: real termios, real RTU framing and CRC, time on a shared manual clock.

#include <algorithm>
#include <limits>

#include <gtest/gtest.h>

#include "palpate/hardware/hande_modbus.h"
#include "palpate/hardware/sim/hande_pty_server.h"

namespace palpate::hw {
namespace {

using modbus::Bytes;

class WallAt final : public JawLoad {
 public:
  explicit WallAt(double w) : w_(w) {}
  double force(double width) const override {
    return width < w_ ? std::numeric_limits<double>::infinity() : 0.0;
  }

 private:
  double w_;
};

class HandEPty : public ::testing::Test {
 protected:
  HandEPty()
      : clock_(makeManualClock()),
        model_(std::make_shared<HandEModel>(clock_)),
        server_(model_),
        driver_(params(), clock_) {}

  HandEModbusParams params() {
    HandEModbusParams p;
    p.device = server_.devicePath();
    // Generous for a loaded machine (the simulated device is a thread); time on the manual clock
    // does not depend on it.
    p.response_timeout = std::chrono::milliseconds(150);
    p.retries = 2;
    return p;
  }

  std::shared_ptr<ManualClock> clock_;
  std::shared_ptr<HandEModel> model_;
  HandEPtyServer server_;
  HandEModbus driver_;
};

const Bytes kClear = {0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x00,
                      0x00, 0x00, 0x00, 0x00, 0x00, 0x73, 0x30};
const Bytes kActivate = {0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x01,
                         0x00, 0x00, 0x00, 0x00, 0x00, 0x72, 0xE1};
const Bytes kReadStatus = {0x09, 0x03, 0x07, 0xD0, 0x00, 0x03, 0x04, 0x0E};

TEST_F(HandEPty, ActivationPutsTheManualFramesOnTheSerialLine) {
  ASSERT_TRUE(driver_.configure()) << driver_.lastFault().message;
  ASSERT_TRUE(driver_.activate()) << driver_.lastFault().message;
  EXPECT_EQ(driver_.state(), LifecycleState::kActive);
  const auto frames = server_.receivedFrames();
  ASSERT_GE(frames.size(), 4u);
  EXPECT_EQ(frames[0], kReadStatus);  // configure checks that the gripper answers
  EXPECT_EQ(frames[1], kClear);
  EXPECT_EQ(frames[2], kActivate);
  EXPECT_EQ(frames[3], kReadStatus);
  // Activation takes 1.5 s of simulated time, polled every 10 ms.
  EXPECT_GE(clock_->now().time_since_epoch(), std::chrono::milliseconds(1500));
  const HandEStatus s = model_->status();
  EXPECT_TRUE(s.activated);
  EXPECT_EQ(s.activation, HandEActivation::kDone);
}

TEST_F(HandEPty, MoveEndsAtThePosition) {
  ASSERT_TRUE(driver_.bringUp()) << driver_.lastFault().message;
  ASSERT_TRUE(driver_.command({0.020, 0.05, 40.0}));
  GripperState st;
  ASSERT_TRUE(waitForGripper(driver_, std::chrono::seconds(3), std::chrono::milliseconds(10), &st))
      << driver_.lastFault().message;
  EXPECT_EQ(st.object, HandEObject::kAtPosition);
  EXPECT_NEAR(st.width, 0.020, 0.0002);  // one count is 0.196 mm
  EXPECT_NEAR(st.requested_width, 0.020, 0.0002);
}

TEST_F(HandEPty, ObjectDetectedWhileClosing) {
  model_->setLoad(std::make_shared<WallAt>(0.031));
  ASSERT_TRUE(driver_.bringUp()) << driver_.lastFault().message;
  ASSERT_TRUE(driver_.command({0.0, 0.10, 20.0}));
  GripperState st;
  ASSERT_TRUE(waitForGripper(driver_, std::chrono::seconds(3), std::chrono::milliseconds(10), &st));
  EXPECT_EQ(st.object, HandEObject::kContactClosing);
  EXPECT_NEAR(st.width, 0.031, 0.0002);
  EXPECT_GT(st.current, 0.0);
  // Opening again is free.
  ASSERT_TRUE(driver_.command({0.05, 0.10, 20.0}));
  ASSERT_TRUE(waitForGripper(driver_, std::chrono::seconds(3), std::chrono::milliseconds(10), &st));
  EXPECT_EQ(st.object, HandEObject::kAtPosition);
}

TEST_F(HandEPty, SilentGripperTimesOutAndFaults) {
  ASSERT_TRUE(driver_.bringUp());
  server_.setLinkFault(LinkFault::kSilent);
  GripperState st;
  const Status s = driver_.read(st);
  EXPECT_EQ(s.code, FaultCode::kTimeout) << s.message;
  EXPECT_EQ(driver_.state(), LifecycleState::kError);
  EXPECT_GE(driver_.timeouts(), 3);  // the first attempt and two retries
}

TEST_F(HandEPty, ConfigureFailsWhenNothingAnswers) {
  server_.setLinkFault(LinkFault::kSilent);
  const Status s = driver_.configure();
  EXPECT_EQ(s.code, FaultCode::kTimeout) << s.message;
  EXPECT_EQ(driver_.state(), LifecycleState::kError);
  server_.setLinkFault(LinkFault::kNone);
  ASSERT_TRUE(driver_.recover());
  EXPECT_TRUE(driver_.bringUp()) << driver_.lastFault().message;
}

TEST_F(HandEPty, OneBadCrcIsRecoveredByTheRetry) {
  ASSERT_TRUE(driver_.bringUp());
  server_.setLinkFault(LinkFault::kBadCrc, 1);
  GripperState st;
  EXPECT_TRUE(driver_.read(st)) << driver_.lastFault().message;
  EXPECT_EQ(driver_.crcErrors(), 1);
  EXPECT_EQ(driver_.state(), LifecycleState::kActive);
}

TEST_F(HandEPty, PersistentBadCrcIsACommunicationFault) {
  ASSERT_TRUE(driver_.bringUp());
  server_.setLinkFault(LinkFault::kBadCrc);
  GripperState st;
  const Status s = driver_.read(st);
  EXPECT_EQ(s.code, FaultCode::kCommunication);
  EXPECT_NE(s.message.find("CRC"), std::string::npos) << s.message;
  EXPECT_EQ(driver_.state(), LifecycleState::kError);
  EXPECT_GE(driver_.crcErrors(), 3);  // the read and its two retries (then the stop on error)
}

TEST_F(HandEPty, ExceptionReplyIsACommunicationFault) {
  ASSERT_TRUE(driver_.bringUp());
  server_.setLinkFault(LinkFault::kException);
  EXPECT_EQ(driver_.command({0.01, 0.05, 20.0}).code, FaultCode::kCommunication);
}

TEST_F(HandEPty, GripperFaultIsReportedAndClearedByReactivation) {
  ASSERT_TRUE(driver_.bringUp());
  model_->injectFault(0x0E);
  GripperState st;
  const Status s = driver_.read(st);
  EXPECT_EQ(s.code, FaultCode::kDeviceFault);
  EXPECT_NE(s.message.find("overcurrent"), std::string::npos) << s.message;
  EXPECT_EQ(st.device_fault, 0x0E);
  ASSERT_TRUE(driver_.recover());
  ASSERT_TRUE(driver_.bringUp()) << driver_.lastFault().message;  // rACT 0 -> 1 clears gFLT
  EXPECT_TRUE(driver_.read(st));
  EXPECT_EQ(st.device_fault, 0);
}

TEST_F(HandEPty, MotionBeforeActivationIsRefused) {
  GripperState st;
  EXPECT_EQ(driver_.command({0.01, 0.05, 20.0}).code, FaultCode::kWrongState);
  EXPECT_EQ(driver_.read(st).code, FaultCode::kWrongState);
  EXPECT_EQ(driver_.state(), LifecycleState::kUnconfigured);
}

TEST_F(HandEPty, ActivationTimesOutWhenTheGripperNeverFinishes) {
  HandEModelParams slow;
  slow.activation_time = std::chrono::seconds(60);
  auto model = std::make_shared<HandEModel>(clock_, slow);
  HandEPtyServer server(model);
  HandEModbusParams p = params();
  p.device = server.devicePath();
  HandEModbus driver(p, clock_);
  ASSERT_TRUE(driver.configure());
  const Status s = driver.activate();
  EXPECT_EQ(s.code, FaultCode::kTimeout) << s.message;
  EXPECT_EQ(driver.state(), LifecycleState::kError);
}

TEST(HandEModbusConfig, MissingSerialPortIsACommunicationFault) {
  HandEModbusParams p;
  p.device = "/dev/palpate-no-such-port";
  HandEModbus driver(p, makeManualClock());
  const Status s = driver.configure();
  EXPECT_EQ(s.code, FaultCode::kCommunication);
  EXPECT_NE(s.message.find("/dev/palpate-no-such-port"), std::string::npos);
}

}  // namespace
}  // namespace palpate::hw

// A probe asked to record longer than its timeout allows (docs/robustness.md): refused before the
// arm moves, and a pressure frame without values is never drawn.

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "hardware_test_util.h"
#include "palpate/core/error.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/sim_rig.h"
#include "palpate/hardware/tactile.h"
#include "temp_dir.h"

namespace palpate::hw {
namespace {

TEST(ProbeLimits, MoreFramesThanTheRecordTimeoutHoldsAreRefusedBeforeAnyMotion) {
  ProbeParams p;
  EXPECT_EQ(maxRecordFrames(p), 200);  // 2 s at 10 ms
  p.frames = 205;
  SimRig rig = makeSimRig(test::boxBvh(0.04, 0.06, 0.10));
  Grasp g;
  g.id = 1;
  g.width = 0.04;
  g.frame =
      graspFrame(Eigen::Vector3d(0, 0, 0.075), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  const ProbeRecord rec = probeGrasp(rig.devices(), g, p);
  EXPECT_EQ(rec.outcome, ProbeOutcome::kFault);
  EXPECT_EQ(rec.fault_step, ProbeStep::kPrepare);
  EXPECT_NE(rec.fault.message.find("at most 200 frames"), std::string::npos) << rec.fault.message;
  EXPECT_TRUE(rec.pads[0].frames.empty());
  p.frames = 200;
  EXPECT_EQ(probeGrasp(rig.devices(), g, p).outcome, ProbeOutcome::kContact);
}

TEST(ProbeLimits, AnEmptyPressureFrameIsAnErrorNotAnImage) {
  const palpate::testing::TempDir tmp("palpate-png");
  const std::filesystem::path dir = tmp.fsPath();
  PressureFrame empty;  // what a probe that faulted while recording has as its mean
  EXPECT_THROW(writePressurePng((dir / "empty.png").string(), empty, 34.47), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "empty.png"));
}

}  // namespace
}  // namespace palpate::hw

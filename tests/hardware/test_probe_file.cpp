// The one probe-file layout (file_formats.h, "palpate probe 1"): a probe on the simulated rig,
// written as its probe file and read back, gives exactly the observation the probe recorded, so
// `palpate probe`, a lab's runner and the study's external backend all mean the same thing by a
// file. A faulted probe stays faulted (and is missing, with its fault, in the tactile figures).

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hardware_test_util.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/trial_metrics.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/sim_rig.h"
#include "temp_dir.h"

namespace palpate::hw {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

Grasp boxGrasp(int id, const Eigen::Vector3d& centre) {
  Grasp g;
  g.id = id;
  g.width = 0.04;
  g.frame = graspFrame(centre, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  return g;
}

TEST(ProbeFile, AProbeWrittenAndReadBackIsTheObservationTheProbeRecorded) {
  palpate::testing::TempDir dir("probe_file");
  SimRig rig = makeSimRig(test::boxBvh(0.04, 0.06, 0.10), {});
  const ProbeRecord rec = probeGrasp(rig.devices(), boxGrasp(3, {0, 0, 0.075}));
  ASSERT_EQ(rec.outcome, ProbeOutcome::kContact) << rec.fault.message;
  const std::string path = (fs::path(dir.path()) / probeFileName(3)).string();
  writeProbeFile(path, probeFileOf(rec, ""));

  const ProbeFile f = readProbeFile(path, std::nullopt);
  EXPECT_EQ(f.trial_id, "");
  EXPECT_EQ(f.device.at("outcome"), "contact");
  ASSERT_EQ(f.device.at("pads").size(), 2u);
  const ProbeObservation o = observationOf(f, ProbeParams{});
  const ProbeObservation& want = rec.observation;
  EXPECT_EQ(o.grasp_id, 3);
  EXPECT_TRUE(o.ok);
  EXPECT_DOUBLE_EQ(o.width_m, want.width_m);
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(f.frames[k].size(), rec.pads[k].frames.size());
    ASSERT_EQ(o.pads[k].pressure_kpa.rows(), 10);
    ASSERT_EQ(o.pads[k].pressure_kpa.cols(), 18);
    // JSON keeps doubles to the last bit (nlohmann writes the shortest exact form).
    EXPECT_EQ((o.pads[k].pressure_kpa - want.pads[k].pressure_kpa).cwiseAbs().maxCoeff(), 0.0)
        << "pad " << k;
    ASSERT_EQ(o.pads[k].contact_points.size(), want.pads[k].contact_points.size()) << "pad " << k;
    ASSERT_GT(o.pads[k].contact_points.size(), 50u);
    for (std::size_t i = 0; i < o.pads[k].contact_points.size(); ++i) {
      EXPECT_LT((o.pads[k].contact_points[i] - want.pads[k].contact_points[i]).norm(), 1e-12);
    }
  }
}

TEST(ProbeFile, AFaultStaysAFaultAndIsMissingWithItsReasonInTheTactileFigures) {
  palpate::testing::TempDir dir("probe_fault");
  SimRig rig = makeSimRig(test::boxBvh(0.04, 0.06, 0.10), {});
  const ProbeRecord good = probeGrasp(rig.devices(), boxGrasp(3, {0, 0, 0.075}));
  const ProbeRecord far = probeGrasp(rig.devices(), boxGrasp(4, {0, 1.5, 0.05}));  // 2 m away
  ASSERT_EQ(good.outcome, ProbeOutcome::kContact);
  ASSERT_EQ(far.outcome, ProbeOutcome::kFault);
  const std::string path = (fs::path(dir.path()) / probeFileName(4)).string();
  writeProbeFile(path, probeFileOf(far, "T7"));
  // Inside a study the trial id must be the plan's.
  try {
    readProbeFile(path, std::string("T8"));
    ADD_FAILURE() << "a probe file of trial T7 was read as one of T8";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("trial_id"));
    EXPECT_THAT(e.what(), HasSubstr("T8"));
  }
  const ProbeObservation o = observationOf(readProbeFile(path, std::string("T7")), ProbeParams{});
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.fault_step, "pre_grasp");  // the move to the pre-grasp, a step of its own
  EXPECT_THAT(o.fault, HasSubstr("workspace"));

  // Compared as a human set (grasp 4, faulted) against an algorithm set (grasp 3): the faulted
  // probe has no entropy and no cosine, and says why, instead of counting as a flat pad.
  const std::vector<Grasp> human = {boxGrasp(4, {0, 0, 0.075})};
  const std::vector<Grasp> algorithm = {boxGrasp(3, {0, 0, 0.075})};
  const TrialMetrics m = computeTrialMetrics(human, algorithm);
  const TactileComparison c = compareTactile(m, human, algorithm, {o}, {good.observation});
  ASSERT_EQ(c.matches.size(), 1u);
  EXPECT_TRUE(std::isnan(c.matches[0].cosine));
  EXPECT_THAT(c.matches[0].missing_reason, HasSubstr("human probe faulted at pre_grasp"));
  EXPECT_TRUE(std::isnan(c.human_probes[0].entropy.probe));
  EXPECT_THAT(c.human_probes[0].missing_reason, HasSubstr("workspace"));
  EXPECT_TRUE(std::isfinite(c.algorithm_probes[0].entropy.probe));
}

}  // namespace
}  // namespace palpate::hw

// Soak and fault drills on the simulated robot (docs/robustness.md): the paper's 11-object x
// 2-trial study run headless through the sim backend (the real method), killed with SIGKILL 50
// times at random moments and resumed, must end with the same store and the same analysis as an
// uninterrupted run; and a study with every injectable fault completes with each fault recorded
// on its trial and nothing lost.

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/study/analysis.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/simulation_backends.h"
#include "process_util.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::spawnPalpate;
using testing::TempDir;
using testing::timedRun;
using testing::waitExit;

std::string paperStudy() { return std::string(PALPATE_SAMPLES) + "/../studies/paper_study.yaml"; }

std::string tableOneText(const SessionStore& store) {
  AnalysisOptions ao;
  ao.include_scripted = true;
  const TableOne t = computeTableOne(loadMetricRecords(store), loadObjectColumns(store), 2, ao);
  std::string out;
  char buf[256];
  for (const auto& c : t.cells) {
    std::snprintf(buf, sizeof(buf), "%s/%s/%d: %zu grasps, %.17g m, %.17g rad\n",
                  c.condition.c_str(), c.object.c_str(), c.trial, c.grasps, c.position_error_m,
                  c.orientation_error_phi);
    out += buf;
  }
  return out;
}

TEST(Soak, PaperStudyKilledFiftyTimesThenResumedEqualsAnUninterruptedRun) {
  TempDir dir;
  auto runArgs = [&](const std::string& store) {
    return std::vector<std::string>{"study", "run", paperStudy(), "--store", store,
                                    "--participant", "scripted:policy", "--unattended", "2"};
  };
  const double startup_ms = timedRun({"--version"}).second;
  const auto [ref_code, full_ms] = timedRun(runArgs(dir / "reference"));
  ASSERT_EQ(ref_code, 0);
  const double work_ms = std::max(full_ms - startup_ms, 100.0);

  auto sessions = [&]() -> std::int64_t {
    if (!SessionStore::exists(dir / "crashed")) return 0;
    try {
      StoreOptions ro;
      ro.read_only = true;
      SessionStore s(dir / "crashed", ro);
      return std::get<std::int64_t>(testing::sql(s, "SELECT COUNT(*) FROM sessions").rows[0][0]);
    } catch (const std::exception&) {
      return 0;
    }
  };
  std::mt19937_64 rng(20261214);
  int kills = 0;
  for (int k = 0; k < 50; ++k) {
    const std::int64_t before = sessions();
    const std::string log = dir / ("run_" + std::to_string(k) + ".log");
    const pid_t pid = spawnPalpate(runArgs(dir / "crashed"), log);
    ASSERT_GT(pid, 0);
    int status = 0;
    bool exited = false;
    while (sessions() == before) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (exited) {
      // The study finished before this kill: nothing left to interrupt. A run that failed is no
      // finished study.
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
          << "run " << k << " after " << kills << " kills: " << std::ifstream(log).rdbuf();
      break;
    }
    // A random moment within about 2/100 of a run's work (mean 1/100): the 50 kills cover about
    // half a run (redone steps included), so that all of them land in a running study.
    const double delay_ms =
        (0.05 + 1.95 * static_cast<double>(rng() >> 11) * 0x1.0p-53) * work_ms / 100.0;
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(delay_ms * 1000)));
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ++kills;
    }
  }
  const pid_t last = spawnPalpate(
      {"study", "resume", paperStudy(), "--store", dir / "crashed", "--participant",
       "scripted:policy", "--unattended", "2"},
      dir / "resume.log");
  ASSERT_EQ(waitExit(last), 0) << std::ifstream(dir / "resume.log").rdbuf();
  std::cout << "SIGKILLs that hit a running study: " << kills << " of 50 (full run " << full_ms
            << " ms)\n";
  EXPECT_GE(kills, 45);
  RecordProperty("kills", kills);

  SessionStore reference(dir / "reference"), crashed(dir / "crashed");
  EXPECT_EQ(crashed.integrityCheck(), "ok");
  ASSERT_EQ(crashed.trials().size(), 22u);
  for (const auto& t : crashed.trials()) {
    EXPECT_TRUE(t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped) << t.object;
  }
  const std::string dump_a = testing::comparableDump(reference);
  const std::string dump_b = testing::comparableDump(crashed);
  EXPECT_GT(dump_a.size(), 1000000u);
  EXPECT_TRUE(dump_a == dump_b) << testing::firstDifference(dump_a, dump_b);
  const std::string a = tableOneText(reference), b = tableOneText(crashed);
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << testing::firstDifference(a, b);
}

TEST(Soak, EveryInjectedFaultIsRecordedOnItsTrialAndNothingIsLost) {
  TempDir dir;
  const std::string objects =
      "  - {name: mug, abbreviation: mug, mesh: " + testing::ycb("025_mug.ply") + "}\n" +
      "  - {name: box, abbreviation: box, mesh: " + testing::ycb("003_cracker_box.ply") + "}\n";
  const std::string yaml = testing::writeFile(
      dir / "study.yaml",
      "palpate_study: 1\ntitle: Fault drill\nseed: 5\nbackend: sim\ntrials_per_object: 2\n"
      "hand: " + std::string(PALPATE_SAMPLES) + "/../hands/robotiq_hand_e_offset_fingers.json\n"
      "conditions: [algorithm, random]\n"
      "backend_params:\n"
      "  sim_faults:\n"
      "    - {object: mug, trial: 1, kind: arm_abort}\n"
      "    - {object: mug, trial: 2, kind: emergency_stop}\n"
      "    - {object: box, trial: 1, kind: gripper_timeout}\n"
      "    - {object: box, trial: 2, kind: tactile_saturation}\n"
      "    - {object: box, trial: 2, kind: camera_empty}\n"
      "objects:\n" + objects + "participants:\n  - id: P01\n");
  SessionStore::create(dir / "store", loadStudyDefinition(yaml));
  SessionStore store(dir / "store");
  registerSimulationBackends();
  auto backend = makeTrialBackend("sim", store.definition());
  ProtocolEngine engine(store, *backend);
  RunOptions ro;
  ro.unattended_attempts = 2;
  const RunSummary s = runStudy(
      engine, [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); }, ro);
  EXPECT_EQ(s.trials_remaining, 0u);
  EXPECT_EQ(s.recaptures, 1u);  // the empty capture, redone once
  EXPECT_EQ(s.trials_skipped, 0u);

  std::map<std::string, std::string> expected = {{"mug/1", "aborted"},
                                                 {"mug/2", "emergency stop"},
                                                 {"box/1", "timeout"},
                                                 {"box/2", "saturated"}};
  for (const auto& t : store.trials()) {
    EXPECT_EQ(t.status, TrialStatus::kDone) << t.object << " " << t.trial_index;
    const std::string key = t.object + "/" + std::to_string(t.trial_index + 1);
    const auto probes = store.probes(t.id);
    ASSERT_FALSE(probes.empty()) << key;
    int faulted = 0;
    for (const auto& p : probes) {
      if (p.ok) continue;
      ++faulted;
      // Besides the injected fault, about 2% of the pool's grasps fail on the straight-line
      // approach (the pool checks IK at the pre-grasp and grasp poses only): a fault too.
      EXPECT_THAT(p.fault + " " + p.fault_step,
                  ::testing::AnyOf(HasSubstr(expected[key]),
                                   HasSubstr("straight line to")))
          << key;
    }
    // The injected fault hits (nearly) every probe of its trial and each carries its reason. A
    // probe whose close ends within the gripper's 1 ms timeout may still finish, and a deep
    // squeeze on a rounded edge clips too few taxels to count as saturated (192 of 213 do).
    EXPECT_GE(faulted, static_cast<int>(0.8 * probes.size())) << key;
  }
  // The empty capture is a fault event on the box's second trial (each faulted probe is one
  // too); its redo succeeded.
  const auto faults = testing::sql(
      store,
      "SELECT o.name, e.payload_json FROM events e JOIN trials t ON t.id = e.trial_id "
      "JOIN objects o ON o.id = t.object_id WHERE e.kind = 'device_fault' AND e.payload_json "
      "LIKE '%capture%'");
  ASSERT_EQ(faults.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(faults.rows[0][0]), "box");
  EXPECT_THAT(std::get<std::string>(faults.rows[0][1]), HasSubstr("empty cloud"));
  EXPECT_EQ(store.integrityCheck(), "ok");
}

}  // namespace
}  // namespace palpate::study

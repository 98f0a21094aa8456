// Crash safety: `palpate study run` killed with SIGKILL at 20 random moments, then resumed,
// must finish with the same database as an uninterrupted run (timestamps aside).

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/study/session_store.h"
#include "process_util.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using testing::spawnPalpate;
using testing::TempDir;
using testing::timedRun;
using testing::waitExit;

TEST(CrashSafety, KilledTwentyTimesThenResumedEqualsAnUninterruptedRun) {
  TempDir dir;
  // 2 participants x 3 objects x 2 trials; 2 ms per backend step so kills land in every step.
  const std::string yaml =
      testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(2, "", 2.0));
  auto runArgs = [&](const std::string& store) {
    return std::vector<std::string>{"study",   "run",           yaml,
                                    "--store", store,           "--backend",
                                    "fake",    "--participant", "scripted:policy"};
  };

  // Process start-up (dynamic loading of PCL and VTK) is no part of the run: measure it so that
  // the kills land in the run itself.
  const double startup_ms = timedRun({"--version"}).second;
  const auto [ref_code, full_ms] = timedRun(runArgs(dir / "reference"));
  ASSERT_EQ(ref_code, 0);
  const double work_ms = std::max(full_ms - startup_ms, 50.0);

  auto count = [&](const char* table) -> std::int64_t {
    if (!SessionStore::exists(dir / "crashed")) return 0;
    try {
      StoreOptions ro;
      ro.read_only = true;
      SessionStore s(dir / "crashed", ro);
      return std::get<std::int64_t>(
          testing::sql(s, std::string("SELECT COUNT(*) FROM ") + table).rows[0][0]);
    } catch (const std::exception&) {
      return 0;  // being created right now
    }
  };
  std::mt19937_64 rng(20261212);
  int mid_run_kills = 0;  // killed after the attempt had committed something, before the end
  std::string moments;
  for (int k = 0; k < 20; ++k) {
    const std::int64_t events_before = count("events"), sessions_before = count("sessions");
    const pid_t pid = spawnPalpate(runArgs(dir / "crashed"));
    ASSERT_GT(pid, 0);
    // Wait until this process has opened the store (its session row), so that start-up time,
    // which varies with the machine's load, does not decide where the kill lands.
    int status = 0;
    bool exited = false;
    while (count("sessions") == sessions_before) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_FALSE(exited) << "attempt " << k << " ended before opening the store";
    // Then a random moment within about 1/10 of a run's work (mean 1/20): the 20 kills cover
    // about one run.
    const double delay_ms =
        (0.05 + 1.95 * static_cast<double>(rng() >> 11) * 0x1.0p-53) * work_ms / 20.0;
    moments += std::to_string(static_cast<int>(delay_ms)) + " ";
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(delay_ms * 1000)));
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      if (count("events") > events_before) ++mid_run_kills;
      StoreOptions ro;
      ro.read_only = true;
      if (SessionStore::exists(dir / "crashed")) {
        const SqlTable active = testing::sql(SessionStore(dir / "crashed", ro),
                                             "SELECT step FROM trials WHERE status = 'active'");
        moments += "(" +
                   (active.rows.empty() ? std::string("between trials")
                                        : std::get<std::string>(active.rows[0][0])) +
                   ") ";
      }
    }
  }
  std::cout << "mid-run kills: " << mid_run_kills << " of 20; moments (ms): " << moments << "\n";
  // Resume to the end.
  const pid_t last = spawnPalpate({"study", "resume", yaml, "--store", dir / "crashed", "--backend",
                                   "fake", "--participant", "scripted:policy"},
                                  dir / "resume.log");
  ASSERT_EQ(waitExit(last), 0) << std::ifstream(dir / "resume.log").rdbuf();
  // Most kills must have hit a running process, or the test proves little.
  EXPECT_GE(mid_run_kills, 10) << "kill moments (ms): " << moments << "; full run " << full_ms
                               << " ms, start-up " << startup_ms << " ms";

  SessionStore reference(dir / "reference"), crashed(dir / "crashed");
  EXPECT_EQ(crashed.integrityCheck(), "ok");
  for (const auto& t : crashed.trials()) EXPECT_EQ(t.status, TrialStatus::kDone);
  const std::string a = testing::comparableDump(reference), b = testing::comparableDump(crashed);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << testing::firstDifference(a, b) << "\nkill moments (ms): " << moments;
  // One session per process that got as far as opening the store.
  EXPECT_GE(
      std::get<std::int64_t>(testing::sql(crashed, "SELECT COUNT(*) FROM sessions").rows[0][0]), 2);
  // Every referenced cloud exists and matches its checksum; the files equal the reference's.
  for (const auto& t : crashed.trials()) {
    const auto c = crashed.currentCapture(t.id);
    const auto r = reference.currentCapture(t.id);
    ASSERT_TRUE(c && r);
    EXPECT_TRUE(fs::exists(c->file));
    EXPECT_EQ(c->checksum, r->checksum);
  }
}

TEST(CrashSafety, TermSignalPausesAtASafePointAndResumeFinishes) {
  TempDir dir;
  const std::string yaml =
      testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1, "", 5.0));
  const pid_t pid =
      spawnPalpate({"study", "run", yaml, "--backend", "fake", "--participant", "scripted:policy"});
  ASSERT_GT(pid, 0);
  // Wait until the run is inside a trial (polling the store read-only, as `status` does).
  const std::string db = SessionStore::databasePath(dir / "study.study");
  for (int i = 0; i < 3000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!fs::exists(db)) continue;
    try {
      StoreOptions ro;
      ro.read_only = true;
      SessionStore s(dir / "study.study", ro);
      if (std::get<std::int64_t>(testing::sql(s, "SELECT COUNT(*) FROM events").rows[0][0]) >= 3)
        break;
    } catch (const std::exception&) {
    }
  }
  kill(pid, SIGTERM);
  EXPECT_EQ(waitExit(pid), 0);  // a clean pause, not a crash
  const std::string store_dir = dir / "study.study";
  {
    StoreOptions ro;
    ro.read_only = true;
    SessionStore store(store_dir, ro);
    const auto paused = testing::sql(store, "SELECT COUNT(*) FROM events WHERE kind = 'pause'");
    const auto done = testing::sql(store, "SELECT COUNT(*) FROM trials WHERE status = 'done'");
    EXPECT_LT(std::get<std::int64_t>(done.rows[0][0]), 6);
    EXPECT_EQ(std::get<std::int64_t>(paused.rows[0][0]), 1);
  }
  const pid_t resume = spawnPalpate(
      {"study", "resume", yaml, "--backend", "fake", "--participant", "scripted:policy"});
  ASSERT_EQ(waitExit(resume), 0);
  SessionStore store(store_dir);
  for (const auto& t : store.trials()) EXPECT_EQ(t.status, TrialStatus::kDone);
}

}  // namespace
}  // namespace palpate::study

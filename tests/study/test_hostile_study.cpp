// Issue 24's hostile cases of the study commands (docs/robustness.md "Hostile input, third pass"):
// a misspelt or out-of-range backend_params key, a run refused before it starts (nothing may be
// written), a checkpoint that fails after the trial was committed.

#include <filesystem>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <SQLiteCpp/Exception.h>
#include <sqlite3.h>

#include "cli_runner.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/study_definition.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

// The line (1-based) of the first line of `yaml` that starts with `text`.
int lineOf(const std::string& yaml, const std::string& text) {
  int line = 1;
  for (std::size_t at = 0; at < yaml.size(); at = yaml.find('\n', at) + 1, ++line) {
    if (yaml.compare(at, text.size(), text) == 0) return line;
    if (yaml.find('\n', at) == std::string::npos) break;
  }
  return -1;
}

// S5: `backend_params.fake_fault_rat: 0.5` was accepted by `study new` and `run`; the fake
// backend's ranges were checked only at run time, without a line, as "[0.000000, 1.000000]".
TEST(HostileStudy, AMisspeltBackendParamIsRefusedAtStudyNewWithItsLineAndTheNearestKey) {
  TempDir dir;
  std::string yaml = testing::smallStudyYaml();
  yaml.replace(yaml.find("  fake_fault_rate: 0.1"), 21, "  fake_fault_rat: 0.5");
  const std::string file = testing::writeFile(dir / "s.yaml", yaml);
  const auto r = palpate::testing::runCli("study new " + file + " --store " + (dir / "store"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(file + ":" + std::to_string(lineOf(yaml, "  fake_fault_rat")) +
                                  ": field 'backend_params.fake_fault_rat': unknown key; did "
                                  "you mean 'fake_fault_rate'?"));
  EXPECT_FALSE(fs::exists(dir / "store"));

  yaml = testing::smallStudyYaml();
  yaml.replace(yaml.find("  fake_fault_rate: 0.1"), 21, "  fake_fault_rate: 1.5");
  testing::writeFile(file, yaml);
  const auto range =
      palpate::testing::runCli("study run " + file + " --backend fake " +
                               "--participant scripted:policy --store " + (dir / "store"));
  EXPECT_EQ(range.code, 2) << range.output;
  EXPECT_THAT(range.output,
              HasSubstr(": field 'backend_params.fake_fault_rate': must be a number in [0, 1] "
                        "(probability that a probe faults), got 1.5"));
  EXPECT_THAT(range.output, Not(HasSubstr("0.000000")));
  EXPECT_FALSE(fs::exists(dir / "store"));
}

// The registry's declarations are what the check knows: the keys of every registered backend.
TEST(HostileStudy, EveryRegisteredBackendDeclaresTheKeysItReads) {
  registerSimulationBackends();
  std::set<std::string> keys;
  for (const auto& [backend, spec] : backendParamSpecs()) keys.insert(spec.key);
  for (const char* k : {"fake_latency_ms", "fake_fault_rate", "fake_pool_size", "fake_cloud_points",
                        "sim_faults", "sim_fault_rate", "sim_fault_kinds"}) {
    EXPECT_TRUE(keys.count(k)) << k;
  }
  TempDir dir;
  std::string yaml = testing::smallStudyYaml();
  yaml.replace(yaml.find("  fake_pool_size: 220"), 21, "  fake_pol_size: 220");
  const StudyDefinition def = loadStudyDefinition(testing::writeFile(dir / "s.yaml", yaml));
  EXPECT_THAT(testing::errorOf([&] { checkBackendParams(def); }),
              HasSubstr("did you mean 'fake_pool_size'?"));
}

// S6: a run refused before it started recorded a session, which tied the store to its backend
// (`--participant scripted:polcy`, then `--backend sim` was refused); `--only P99` left a store.
TEST(HostileStudy, ARunRefusedBeforeItStartsWritesNothing) {
  TempDir dir;
  const std::string file = testing::writeFile(dir / "s.yaml", testing::smallStudyYaml(2));
  const std::string store = dir / "store";
  const auto typo = palpate::testing::runCli("study run " + file +
                                             " --backend fake --participant scripted:polcy "
                                             "--store " +
                                             store);
  EXPECT_EQ(typo.code, 2) << typo.output;
  EXPECT_THAT(typo.output, HasSubstr("participant 'scripted:polcy'"));
  EXPECT_THAT(typo.output, HasSubstr("did you mean scripted:policy?"));
  EXPECT_FALSE(fs::exists(store)) << typo.output;
  const auto nobody = palpate::testing::runCli("study run " + file +
                                               " --backend fake --participant scripted:policy "
                                               "--only P99 --store " +
                                               store);
  EXPECT_EQ(nobody.code, 2) << nobody.output;
  EXPECT_THAT(nobody.output, HasSubstr("--only P99: no such participant"));
  EXPECT_THAT(nobody.output, HasSubstr("(participants: P01, P02)"));
  EXPECT_FALSE(fs::exists(store)) << nobody.output;
}

// U8: after a checkpoint failed on a full disk the message said "This step was not written",
// while the trial was committed (to the WAL) and `study status` counted it finished.
TEST(HostileStudy, AFailedCheckpointSaysTheTrialIsRecorded) {
  const SQLite::Exception full("database or disk is full", SQLITE_FULL);
  const std::string e =
      testing::errorOf([&] { detail::rethrowCheckpointFailure(full, "/s/study.sqlite"); });
  EXPECT_THAT(e,
              HasSubstr("the finished trial is recorded (in the journal '/s/study.sqlite-wal')"));
  EXPECT_THAT(e, HasSubstr("the disk is full"));
  EXPECT_THAT(e, Not(HasSubstr("was not written")));
  // Other failures keep their own message.
  const SQLite::Exception locked("database is locked", SQLITE_BUSY);
  EXPECT_THAT(
      testing::errorOf([&] { detail::rethrowCheckpointFailure(locked, "/s/study.sqlite"); }),
      HasSubstr("locked by another process"));
}

}  // namespace
}  // namespace palpate::study

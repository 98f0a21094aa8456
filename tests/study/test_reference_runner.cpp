// The reference runner (examples/runner/palpate_runner.py) in fake-data mode runs the sample
// study's first participant with `--backend external` end to end, as a lab would from
// docs/external_runner.md: a waiting `study run` picks up the runner's files; the runner faults
// every 7th grasp and is killed mid-trial; the run then exits 75 (waiting, no error), `study
// status` names the waiting trial and its plan, and a resume with a new runner finishes the
// participant. A second store fed the same probe files by `study import-probes` gives the same
// export and report.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/session_store.h"
#include "process_util.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

const std::string kRunner =
    (fs::path(PALPATE_TEST_DATA) / "../../examples/runner/palpate_runner.py").lexically_normal();

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// python3 RUNNER ARGS, output to `log`.
pid_t spawnRunner(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all{kRunner};
  all.insert(all.end(), args.begin(), args.end());
  return testing::spawnProgram("python3", all, log);
}

void killAndReap(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

// The sample study as shipped, its mesh paths made absolute (it is copied out of the tree).
std::string sampleStudy(const TempDir& dir) {
  std::string text = readText(std::string(PALPATE_SAMPLES) + "/../studies/sample_study.yaml");
  const std::string rel = "../samples/";
  for (auto at = text.find(rel); at != std::string::npos; at = text.find(rel, at)) {
    text.replace(at, rel.size(), std::string(PALPATE_SAMPLES) + "/");
  }
  return testing::writeFile(dir / "sample_study.yaml", text);
}

std::vector<fs::path> jsonFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The trial whose plan still lacks probe files: its folder, or "" when none.
fs::path trialInProgress(const std::string& store) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(store) / "execution", ec)) {
    if (!fs::exists(e.path() / "plan.json")) continue;
    const ExecutionPlan plan = readExecutionPlan(e.path() / "plan.json");
    if (jsonFiles(e.path() / "probes").size() < plan.grasps.size()) return e.path();
  }
  return "";
}

std::int64_t waitingTrial(const std::string& store) {
  StoreOptions so;
  so.read_only = true;
  SessionStore s(store, so);
  for (const auto& t : s.trials()) {
    if (t.participant == "P01" && t.step == TrialStep::kExecute) return t.id;
  }
  return -1;
}

// Copies A's probe files of `trial` into `to`, with store B's study id in them: the same files as
// the runner wrote, given to another store (which, rightly, refuses them unchanged).
void copyProbes(const std::string& from_store, std::int64_t trial, const std::string& study_id,
                const fs::path& to) {
  fs::create_directories(to);
  const fs::path from =
      fs::path(from_store) / "execution" / ("trial_" + std::to_string(trial)) / "probes";
  for (const auto& f : jsonFiles(from)) {
    nlohmann::json j = nlohmann::json::parse(readText(f));
    j["study_id"] = study_id;
    std::ofstream(to / f.filename()) << j.dump();
  }
}

TEST(ReferenceRunner, FakeDataRunOfTheSampleStudysFirstParticipantEqualsAnImportOfItsFiles) {
  TempDir dir;
  const std::string study = sampleStudy(dir);
  const std::string a = dir / "a", b = dir / "b";
  const std::string who = " --backend external --participant scripted:policy --only P01";
  const std::vector<std::string> runner_args = {
      "--watch",   a + "/execution", "--fake",   "--fault-every", "7",
      "--grasp-s", "0.02",           "--poll-s", "0.05"};
  // 1. The runner watches the store; the run waits up to 20 s per trial for its files.
  pid_t runner = spawnRunner(runner_args, dir / "runner1.log");
  ASSERT_GT(runner, 0) << "python3 could not be started";
  const pid_t run = testing::spawnPalpate(
      {"study", "run", study, "--store", a, "--backend", "external", "--participant",
       "scripted:policy", "--only", "P01", "--wait-s", "20", "--poll-s", "0.05"},
      dir / "run.log");
  ASSERT_GT(run, 0);
  // 2. Killed mid-trial: in the third plan, with some of its probe files written.
  fs::path killed_in;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (killed_in.empty() && std::chrono::steady_clock::now() < give_up) {
    const fs::path current = trialInProgress(a);
    if (!current.empty() && current.filename() != "trial_1" && current.filename() != "trial_2" &&
        jsonFiles(current / "probes").size() >= 2) {
      kill(runner, SIGKILL);
      killed_in = current;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  killAndReap(runner);
  ASSERT_FALSE(killed_in.empty()) << readText(dir / "runner1.log") << readText(dir / "run.log");
  const ExecutionPlan plan = readExecutionPlan(killed_in / "plan.json");
  const auto written = jsonFiles(killed_in / "probes");
  ASSERT_LT(written.size(), plan.grasps.size()) << "the runner was not killed mid-trial";
  // Atomic writes: whatever the kill interrupted, every *.json there is a whole probe file.
  for (const auto& f : written) EXPECT_NO_THROW(readProbeFile(f, plan.trial_key, plan.study_id));
  EXPECT_THAT(readText(dir / "runner1.log"), HasSubstr("FAKE DATA"));

  // 3. The run gives up waiting: exit 75, not an error, and no fault recorded.
  EXPECT_EQ(testing::waitExit(run), kExitTryAgainLater) << readText(dir / "run.log");
  EXPECT_THAT(readText(dir / "run.log"), HasSubstr("waits for the external runner"));
  EXPECT_THAT(readText(dir / "run.log"), Not(HasSubstr("\r")));  // a file, not a terminal
  const std::string trial = killed_in.filename().string().substr(6);
  const auto status = palpate::testing::runCli("study status " + study + " --store " + a);
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_THAT(status.output, HasSubstr("trial " + trial + " waits for the external runner"));
  EXPECT_THAT(status.output, HasSubstr((killed_in / "plan.json").string()));

  // 4. A new runner and a resume finish the participant.
  runner = spawnRunner(runner_args, dir / "runner2.log");
  const auto resumed = palpate::testing::runCli("study resume " + study + " --store " + a + who +
                                                " --wait-s 120 --poll-s 0.05");
  killAndReap(runner);
  ASSERT_EQ(resumed.code, 0) << resumed.output << readText(dir / "runner2.log");
  std::size_t faults = 0, probes = 0;
  {
    StoreOptions so;
    so.read_only = true;
    SessionStore store(a, so);
    for (const auto& t : store.trials()) {
      if (t.participant != "P01") continue;
      EXPECT_EQ(t.status, TrialStatus::kDone) << t.object << " " << t.trial_index;
      for (const auto& p : store.probes(t.id)) {
        ++probes;
        faults += !p.ok;
      }
    }
  }
  EXPECT_GT(faults, probes / 10);  // a fault every 7th grasp of each runner's life
  EXPECT_LT(faults, probes / 5);

  // 5. Store B: the same study, each trial's probe files imported when it waits.
  int rounds = 0;
  for (std::string cmd = "run";; cmd = "resume", ++rounds) {
    ASSERT_LT(rounds, 30);
    const auto r = palpate::testing::runCli("study " + cmd + " " + study + " --store " + b + who +
                                            " --wait-s 0");
    if (r.code == 0) break;
    ASSERT_EQ(r.code, kExitTryAgainLater) << r.output;
    const std::int64_t id = waitingTrial(b);
    ASSERT_GT(id, 0) << r.output;
    const std::string b_id =
        readExecutionPlan(b + "/execution/trial_" + std::to_string(id) + "/plan.json").study_id;
    const fs::path folder = dir / ("import_" + std::to_string(id));
    copyProbes(a, id, b_id, folder);
    const auto imp =
        palpate::testing::runCli("study import-probes " + study + " --store " + b + " --trial " +
                                 std::to_string(id) + " " + folder.string());
    ASSERT_EQ(imp.code, 0) << imp.output;
  }
  EXPECT_GE(rounds, 20);

  // 6. The same export and report.
  for (const std::string& s : {a, b}) {
    const auto e = palpate::testing::runCli("study export " + study + " --store " + s + " --out " +
                                            s + "_export");
    ASSERT_EQ(e.code, 0) << e.output;
    const auto r =
        palpate::testing::runCli("study report " + study + " --store " + s + " --out " + s +
                                 "_report --include-scripted "
                                 "--include-pilot");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  for (const char* f : {"_export/probes.csv", "_export/metrics.csv", "_export/grasps.csv",
                        "_report/table1.csv", "_report/fig7.csv", "_report/report.md"}) {
    const std::string x = readText(a + f), y = readText(b + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << ": " << testing::firstDifference(x, y);
  }
  // A wait is no device fault.
  EXPECT_THAT(readText(a + "_export/events.csv"), Not(HasSubstr("waits for the external")));
}

}  // namespace
}  // namespace palpate::study

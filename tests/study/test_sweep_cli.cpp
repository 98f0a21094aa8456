// `palpate study sweep` and `sweep-report` as processes (docs/analysis.md "Sweeps"): a 2 x 2 sweep
// run as two shards in parallel gives the report of the unsharded sweep byte for byte; a shard
// killed at a random moment and run again finishes with the same report; combinations not run
// are listed as missing.

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "process_util.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::spawnPalpate;
using testing::TempDir;
using testing::waitExit;

std::vector<std::string> sweepArgs(const std::string& yaml, const std::string& out,
                                   const std::string& shard) {
  // Two method keys (4 stores); the fake backend's data depend on the seeds, not on them, but
  // each store is a study run of its own.
  return {"study",
          "sweep",
          yaml,
          "--vary",
          "method.selection.n_per_pose=2,3",
          "--vary",
          "method.pool.samples=300,400",
          "--out",
          out,
          "--shard",
          shard,
          "--backend",
          "fake",
          "--participant",
          "scripted:policy"};
}

std::string readAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

// Every file of a report folder, by name.
std::map<std::string, std::string> reportFiles(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    out[e.path().filename().string()] = readAll(e.path());
  }
  return out;
}

std::map<std::string, std::string> reportOf(const fs::path& sweep, const fs::path& out) {
  EXPECT_EQ(
      waitExit(spawnPalpate({"study", "sweep-report", sweep.string(), "--out", out.string()})), 0);
  return reportFiles(out);
}

void expectSameReport(const std::map<std::string, std::string>& a,
                      const std::map<std::string, std::string>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, text] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(text == b.at(name)) << name << ": " << testing::firstDifference(text, b.at(name));
  }
}

TEST(SweepCli, TwoShardsInParallelGiveTheUnshardedReportAndAKilledShardResumes) {
  TempDir dir;
  const std::string yaml =
      testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1, "", 1.0));
  ASSERT_EQ(waitExit(spawnPalpate(sweepArgs(yaml, dir / "whole", "1/1"))), 0);
  const auto whole = reportOf(dir / "whole", dir / "report_whole");
  ASSERT_TRUE(whole.count("sweep_report.md"));
  EXPECT_THAT(whole.at("sweep_report.md"), HasSubstr("4 combination(s), 4 finished"));
  EXPECT_THAT(whole.at("sweep_report.md"),
              HasSubstr("## Missing or unfinished combinations\n\nNone."));
  ASSERT_TRUE(whole.count("cosine.csv"));

  // Two shards started at the same moment into one folder.
  const pid_t a = spawnPalpate(sweepArgs(yaml, dir / "sharded", "1/2"));
  const pid_t b = spawnPalpate(sweepArgs(yaml, dir / "sharded", "2/2"));
  ASSERT_GT(a, 0);
  ASSERT_GT(b, 0);
  EXPECT_EQ(waitExit(a), 0);
  EXPECT_EQ(waitExit(b), 0);
  expectSameReport(whole, reportOf(dir / "sharded", dir / "report_sharded"));

  // Shard 1 alone: shard 2's combinations are listed as not run.
  ASSERT_EQ(waitExit(spawnPalpate(sweepArgs(yaml, dir / "killed", "1/2"))), 0);
  const auto half = reportOf(dir / "killed", dir / "report_half");
  EXPECT_THAT(half.at("sweep_report.md"), HasSubstr("4 combination(s), 2 finished"));
  EXPECT_THAT(half.at("sweep_report.md"),
              HasSubstr("- selection.n_per_pose=2__pool.samples=400: not run"));

  // Shard 2 killed at a random moment once it has a store, then run again.
  std::mt19937_64 rng(20261223);
  const pid_t k = spawnPalpate(sweepArgs(yaml, dir / "killed", "2/2"));
  ASSERT_GT(k, 0);
  const fs::path stores = fs::path(dir / "killed") / "stores";
  for (int i = 0;
       i < 20000 && std::distance(fs::directory_iterator(stores), fs::directory_iterator{}) < 3;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 400));
  ::kill(k, SIGKILL);
  waitExit(k);
  // The kill landed before the shard's end: some of its results were still to be written.
  int results = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir / "killed") / "results")) {
    results += e.path().extension() == ".json";  // not a temporary file the kill left
  }
  EXPECT_LT(results, 4) << "the kill came after shard 2 had finished";
  ASSERT_EQ(waitExit(spawnPalpate(sweepArgs(yaml, dir / "killed", "2/2"))), 0);
  expectSameReport(whole, reportOf(dir / "killed", dir / "report_killed"));
}

TEST(SweepCli, AnotherSweepInTheSameFolderIsRefused) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", testing::smallStudyYaml());
  std::vector<std::string> args = {
      "study",          "sweep",   yaml,        "--vary", "analysis.glcm.levels=8,16",
      "--out",          dir / "s", "--backend", "fake",   "--participant",
      "scripted:policy"};
  ASSERT_EQ(waitExit(spawnPalpate(args)), 0);
  args[4] = "analysis.glcm.levels=8,32";
  EXPECT_EQ(waitExit(spawnPalpate(args, dir / "err.txt")), 2);
  EXPECT_THAT(readAll(dir / "err.txt"), HasSubstr("holds another sweep"));
  const std::vector<std::string> report = {"study", "sweep-report", dir / "none", "--out",
                                           dir / "r"};
  EXPECT_EQ(waitExit(spawnPalpate(report, dir / "err2.txt")), 2);
}

}  // namespace
}  // namespace palpate::study

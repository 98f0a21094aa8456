// Every command-line mistake exits 2 with a message naming the flag or input and the remedy:
// values of the wrong type or out of range (no unsigned wrap), unknown flags, missing options,
// missing files or folders where a file is expected.
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using palpate::testing::runCli;
using ::testing::HasSubstr;
using ::testing::Not;

class CliValidation : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string mug() { return std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply"; }
  static std::string scene() {
    return std::string(PALPATE_SAMPLES) + "/scenes/realsense/red_mug.pcd";
  }
  // Runs `args`, expects exit code 2, nothing written to the output folder, and every `words`
  // in the message.
  void expectRefused(const std::string& args, const std::vector<std::string>& words) {
    const auto r = runCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    for (const auto& w : words) EXPECT_THAT(r.output, HasSubstr(w)) << args;
    EXPECT_FALSE(fs::exists(path("out"))) << args << " wrote outputs";
  }
  std::string grasps(const std::string& flags) {
    return "grasps " + mug() + " --on-table --out " + path("out") + " " + flags;
  }
  palpate::testing::TempDir tmp_{"palpate-cli-validation"};
  fs::path dir_ = tmp_.fsPath();
};

TEST_F(CliValidation, NegativeSamplesDoNotWrap) {
  expectRefused(grasps("--samples -5"), {"--samples", "negative", "[1, 1000000]"});
}

TEST_F(CliValidation, NegativeSeedDoesNotWrap) {
  expectRefused(grasps("--seed -1"), {"--seed", "negative"});
}

TEST_F(CliValidation, NegativeMinDoesNotWrap) {
  expectRefused(grasps("--min -1"), {"--min", "negative"});
}

TEST_F(CliValidation, HugeSamplesAreOutOfRange) {
  expectRefused(grasps("--samples 99999999999999999999"), {"--samples", "out of range"});
}

TEST_F(CliValidation, FractionalCountIsNotAWholeNumber) {
  expectRefused(grasps("--samples 5.5"), {"--samples", "whole number"});
}

TEST_F(CliValidation, ThreadsAreCapped) {
  expectRefused(grasps("--threads 100000"), {"--threads", "[0, 1024]"});
  expectRefused("batch " + dir_.string() + " --out " + path("out") + " --threads 1025",
                {"--threads", "[0, 1024]"});
}

TEST_F(CliValidation, SeedThatIsNotANumber) {
  expectRefused(grasps("--seed abc"), {"--seed", "'abc' is not a whole number"});
}

TEST_F(CliValidation, SegmentObjectMustNotBeNegative) {
  expectRefused("segment " + scene() + " --out " + path("out") + " --object -1",
                {"--object", "negative"});
}

TEST_F(CliValidation, SaliencyRangesComeFromTheDescription) {
  expectRefused("saliency " + mug() + " --out " + path("out") + " --normal-k 2",
                {"--normal-k", "[3, 200]"});
  expectRefused("saliency " + mug() + " --out " + path("out") + " --object -2",
                {"--object", "negative"});
}

TEST_F(CliValidation, SelectRangesComeFromTheDescription) {
  std::ofstream(path("pool.json")) << R"({"grasps": []})";
  expectRefused("select " + mug() + " --pool " + path("pool.json") + " --out " + path("out") +
                    " --radius -0.1",
                {"--radius", "out of range"});
  expectRefused("select " + mug() + " --pool " + path("pool.json") + " --out " + path("out") +
                    " --per-pose 0",
                {"--per-pose", "[1, 100]"});
  expectRefused("select " + mug() + " --pool " + path("pool.json") + " --out " + path("out") +
                    " --ranking euler",
                {"--ranking"});
}

TEST_F(CliValidation, UnknownFlagExitsTwoWithTheRemedy) {
  expectRefused(grasps("--bogus 3"), {"--bogus", "palpate grasps --help"});
}

TEST_F(CliValidation, MissingOutExitsTwo) {
  expectRefused("grasps " + mug(), {"--out", "required", "palpate grasps --help"});
}

TEST_F(CliValidation, DirectoryWhereAFileIsExpected) {
  expectRefused("grasps " + dir_.string() + " --out " + path("out"), {"directory"});
}

TEST_F(CliValidation, MissingFile) {
  expectRefused("grasps " + path("no_such.pcd") + " --out " + path("out"),
                {"no_such.pcd", "does not exist"});
}

TEST_F(CliValidation, EmptyIdListSaysSoNotThatThePoolIsEmpty) {
  std::ofstream(path("pool.json"))
      << R"({"grasps": [{"id": 0, "position": [0, -0.45, 0.05], "quaternion_wxyz": [0, 1, 0, 0],
                         "width": 0.05}]})";
  const auto r = runCli("probe --object " + mug() + " --grasps " + path("pool.json") +
                        " --ids ,,, --out " + path("out"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--ids: ',,,' lists no grasp id"));
  EXPECT_THAT(r.output, Not(HasSubstr("pool")));
}

TEST_F(CliValidation, ProbeAndCompareSeedsDoNotWrap) {
  expectRefused(
      "probe --object " + mug() + " --grasps " + mug() + " --seed -1 --out " + path("out"),
      {"--seed", "negative"});
  expectRefused("compare --human " + mug() + " --algorithm " + mug() + " --seed -1",
                {"--seed", "negative"});
}

TEST_F(CliValidation, HelpStillExitsZero) {
  const auto r = runCli("grasps --help");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--samples"));
}

}  // namespace

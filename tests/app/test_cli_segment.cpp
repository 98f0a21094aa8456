// The command line as scripts and other tools use it: exit codes, messages, stable JSON keys.

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "temp_dir.h"

namespace {

using palpate::testing::CliResult;
using palpate::testing::readJsonFile;
using palpate::testing::runCli;
using palpate::testing::TempDir;

TEST(Cli, VersionAndHelp) {
  const CliResult v = runCli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("palpate "), std::string::npos) << v.output;
  const CliResult h = runCli("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("segment"), std::string::npos) << h.output;
}

TEST(CliSegment, MugSceneWritesTheStableSummary) {
  const TempDir tmp;
  const std::string out = tmp / "cli_segment_mug";
  const CliResult r = runCli("segment " + std::string(PALPATE_SAMPLES) +
                    "/scenes/pcl/table_scene_mug_stereo_textured.pcd --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 object(s) on the table"), std::string::npos) << r.output;
  const auto s = readJsonFile(out + "/summary.json");
  for (const char* key : {"input", "points", "finite_points", "base_from_camera", "table_plane",
                          "objects", "object_of_interest"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["points"], 307200);
  EXPECT_EQ(s["base_from_camera"].size(), 16u);
  EXPECT_EQ(s["table_plane"].size(), 4u);
  ASSERT_EQ(s["objects"].size(), 1u);
  EXPECT_EQ(s["object_of_interest"], 0);
  const auto& obj = s["objects"][0];
  for (const char* key : {"index", "points", "centroid", "extent", "file"}) {
    EXPECT_TRUE(obj.contains(key)) << key;
  }
  EXPECT_TRUE(std::ifstream(out + "/" + obj["file"].get<std::string>()).good());
  EXPECT_TRUE(std::ifstream(out + "/objects.ply").good());
}

TEST(CliSegment, SeveralScenesGiveATable) {
  const std::string samples = PALPATE_SAMPLES;
  const TempDir tmp;
  const std::string out = tmp / "cli_segment_many";
  const CliResult r = runCli("segment " + samples + "/scenes/realsense/mustard.pcd " + samples +
                    "/scenes/realsense/red_mug.pcd --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("OOI size"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("red_mug.pcd"), std::string::npos) << r.output;
  EXPECT_TRUE(std::ifstream(out + "/mustard/summary.json").good());
}

TEST(CliSegment, BadInputExitsNonZeroWithTheFileAndTheRemedy) {
  const TempDir tmp;
  const std::string bad = tmp / "cli_not_a_cloud.pcd";
  std::ofstream(bad) << "hello";
  const CliResult r = runCli("segment " + bad + " --out " + tmp / "cli_bad");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(bad), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a PCD file"), std::string::npos) << r.output;
  const CliResult units = runCli("segment " + std::string(PALPATE_SAMPLES) +
                                 "/scenes/realsense/mustard.pcd --units inches --out " + tmp / "x");
  EXPECT_EQ(units.code, 2);
  EXPECT_NE(units.output.find("use m or mm"), std::string::npos) << units.output;
  const CliResult missing = runCli("segment");
  EXPECT_NE(missing.code, 0);
}

}  // namespace

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using palpate::testing::TempDir;

int run(const std::string& args, std::string* out = nullptr) {
  const TempDir tmp;
  const std::string log = tmp / "palpate_saliency_cli.log";
  const int rc =
      std::system((std::string(PALPATE_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  if (out) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
  }
  return rc;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(SaliencyCommand, WritesMapsPosesAndTheStableSummaryKeys) {
  const TempDir tmp;
  const fs::path dir = tmp / "out";
  std::string out;
  ASSERT_EQ(
      run("saliency " + std::string(PALPATE_TEST_DATA) + "/milk_color.pcd --out " + dir.string(),
          &out),
      0)
      << out;
  EXPECT_NE(out.find("milk_color.pcd: 13704 points, regions 2 large / 5 small"), std::string::npos)
      << out;
  const auto summary = readJson(dir / "summary.json");
  for (const char* key : {"points", "regions_large", "regions_small", "edge_points", "supervoxels",
                          "salient_points", "tactile_poses", "timings_ms"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["points"], 13704);
  EXPECT_EQ(summary["regions_large"], 2);
  for (const char* stage : {"normals", "regions", "supervoxels", "saliency", "total"})
    EXPECT_TRUE(summary["timings_ms"].contains(stage)) << stage;
  const auto poses = readJson(dir / "tactile_poses.json");
  ASSERT_EQ(poses.size(), summary["tactile_poses"].get<std::size_t>());
  for (const auto& p : poses) {
    for (const char* key : {"id", "origin", "position", "quaternion_wxyz", "radius"})
      ASSERT_TRUE(p.contains(key)) << key;
    EXPECT_TRUE(p["origin"] == "region" || p["origin"] == "supervoxel");
    EXPECT_EQ(p["quaternion_wxyz"].size(), 4u);
  }
  for (const char* ply : {"saliency.ply", "regions.ply", "supervoxels.ply", "tactile_poses.ply"}) {
    std::ifstream in(dir / ply, std::ios::binary);
    std::string header((std::istreambuf_iterator<char>(in)), {});
    header = header.substr(0, header.find("end_header"));
    EXPECT_NE(header.find("element vertex"), std::string::npos) << ply;
    if (std::string(ply) == "saliency.ply") {
      EXPECT_NE(header.find("property float saliency"), std::string::npos);
    }
  }
}

TEST(SaliencyCommand, SceneWithObjectIndexIsSegmentedFirst) {
  const TempDir tmp;
  const fs::path dir = tmp / "out";
  std::string out;
  ASSERT_EQ(run("saliency " + std::string(PALPATE_SAMPLES) +
                    "/scenes/realsense/red_mug.pcd --object 0 --out " + dir.string(),
                &out),
            0)
      << out;
  EXPECT_TRUE(fs::exists(dir / "object.pcd"));
  EXPECT_GT(readJson(dir / "summary.json")["supervoxels"].get<int>(), 0);
}

TEST(SaliencyCommand, FailsWithAMessageOnBadInput) {
  const TempDir tmp;
  const fs::path dir = tmp / "out";
  const fs::path bad = tmp / "palpate_saliency_line.pcd";
  {
    std::ofstream f(bad);
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA ascii\n";
    for (int i = 0; i < 5; ++i) f << 0.01 * i << " 0 0\n";
  }
  std::string out;
  EXPECT_NE(run("saliency " + bad.string() + " --out " + dir.string(), &out), 0);
  EXPECT_NE(out.find("line"), std::string::npos) << out;
}

}  // namespace

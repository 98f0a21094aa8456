// `palpate probe` end to end: a box mesh, a two-grasp pool, probe files and images on disk.

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "palpate/core/cloud_io.h"
#include "palpate/core/file_formats.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/sim_camera.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;

void writeBoxPly(const fs::path& path) {
  // 4 x 6 x 10 cm, standing on z = 0, outward faces.
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n"
         "-0.02 -0.03 0\n0.02 -0.03 0\n0.02 0.03 0\n-0.02 0.03 0\n"
         "-0.02 -0.03 0.1\n0.02 -0.03 0.1\n0.02 0.03 0.1\n-0.02 0.03 0.1\n"
         "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n"
         "3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
}

TEST(CmdProbe, WritesRecordsAndPressureImagesForTheChosenIds) {
  if (!fs::exists(PALPATE_BINARY)) GTEST_SKIP() << "build the palpate target first";
  const palpate::testing::TempDir tmp;
  const fs::path dir = tmp.fsPath();
  writeBoxPly(dir / "box.ply");
  {
    // Grasp 3 squeezes the box across its 4 cm side from above; 7 closes on air; 8 is not asked.
    std::ofstream pool(dir / "pool.json");
    pool << R"({"grasps": [
      {"id": 3, "position": [0, 0, 0.075], "quaternion_wxyz": [0.5, 0.5, 0.5, -0.5], "width": 0.04},
      {"id": 7, "position": [0.2, 0, 0.075], "approach": [0, 0, -1], "closing": [1, 0, 0], "width": 0.04},
      {"id": 8, "position": [0, 0, 0.075], "approach": [0, 0, -1], "closing": [1, 0, 0], "width": 0.04}]})";
  }
  const std::string cmd = std::string(PALPATE_BINARY) + " probe --object " +
                          (dir / "box.ply").string() + " --grasps " + (dir / "pool.json").string() +
                          " --ids 3,7 --out " + (dir / "out").string() + " > " +
                          (dir / "stdout.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream s(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  ASSERT_EQ(summary["probes"].size(), 2u);
  // Probe files in the one layout (file_formats.h): what a lab's runner writes too.
  const palpate::ProbeFile p3 = palpate::readProbeFile((dir / "out" / "probe_3.json").string(), "");
  EXPECT_EQ(p3.observation.grasp_id, 3);
  EXPECT_TRUE(p3.observation.ok);
  EXPECT_EQ(p3.device["outcome"], "contact");
  EXPECT_NEAR(p3.device["contact_width_m"].get<double>(), 0.04, 0.0005);
  const palpate::ProbeObservation o3 = palpate::hw::observationOf(p3, palpate::hw::ProbeParams{});
  for (int k = 0; k < 2; ++k) {
    // 17 of 18 columns x 10 rows face the box; the foam spreads load from column 1 onto column
    // 0 (1 mm above the top face) too (docs/tactile_model.md "Foam"): all 180 carry pressure.
    EXPECT_EQ(o3.pads[k].contact_points.size(), 180u);
    EXPECT_EQ(p3.device["pads"][k]["contacts"].size(), 180u);
    EXPECT_EQ(p3.frames[k].size(), 10u);
    EXPECT_TRUE(fs::exists(dir / "out" / p3.device["pads"][k]["image"].get<std::string>()));
  }
  const palpate::ProbeFile p7 = palpate::readProbeFile((dir / "out" / "probe_7.json").string(), "");
  EXPECT_EQ(p7.device["outcome"], "no_contact");
  EXPECT_TRUE(p7.observation.ok);
  EXPECT_FALSE(fs::exists(dir / "out" / "probe_8.json"));
  // An id that is not in the pool is the caller's mistake: exit 2 with a message.
  const std::string bad = std::string(PALPATE_BINARY) + " probe --object " +
                          (dir / "box.ply").string() + " --grasps " + (dir / "pool.json").string() +
                          " --ids 42 --out " + (dir / "out2").string() + " 2> " +
                          (dir / "stderr.txt").string();
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
  std::ifstream err(dir / "stderr.txt");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("42"), std::string::npos);
}

TEST(CmdSegment, SegmentsASavedSimulatedCaptureUnchanged) {
  if (!fs::exists(PALPATE_BINARY)) GTEST_SKIP() << "build the palpate target first";
  const palpate::testing::TempDir tmp;
  const fs::path dir = tmp.fsPath();
  palpate::hw::SimDepthCamera camera(
      std::make_shared<const palpate::hw::MeshBvh>(
          palpate::loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/005_tomato_soup_can.ply")),
      palpate::hw::makeManualClock());
  ASSERT_TRUE(camera.bringUp());
  palpate::hw::Capture cap;
  ASSERT_TRUE(camera.capture(cap));
  palpate::saveCloud((dir / "capture.pcd").string(), *cap.cloud);
  {
    std::ofstream pose(dir / "camera_pose.txt");
    pose << cap.base_from_camera->matrix().format(Eigen::IOFormat(Eigen::FullPrecision)) << "\n";
  }
  const std::string cmd = std::string(PALPATE_BINARY) + " segment " +
                          (dir / "capture.pcd").string() + " --camera-pose " +
                          (dir / "camera_pose.txt").string() + " --out " + (dir / "out").string() +
                          " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream s(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  ASSERT_EQ(summary["objects"].size(), 1u);
  const auto extent = summary["objects"][0]["extent"];
  // The can is 0.102 m tall; segment drops the lowest 1 cm as table (ScenePrep::min_height).
  EXPECT_NEAR(extent[2].get<double>(), 0.102 - 0.01, 0.004);
}

}  // namespace

// Issue 24's hostile cases on the command line (docs/robustness.md "Hostile input, third pass"):
// output folders that take no file and full disks (capture, segment, grasps), a depth bomb and a
// key given twice in the files `compare --probes` reads, a misspelt --segmentation mode. A full
// disk is a file-size limit here (`ulimit -f`, with SIGXFSZ ignored): every write past it fails
// with EFBIG, as one on a full disk fails with ENOSPC.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::runCli;

// A shell prefix that limits every file palpate writes to `kb` kB.
std::string fileSizeLimit(int kb) {
  return "trap '' XFSZ; ulimit -f " + std::to_string(kb * 2) + "; ";  // dash: 512-byte blocks
}

class CliHostile : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string mug() { return std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply"; }
  static std::string scene() {
    return std::string(PALPATE_SAMPLES) + "/scenes/realsense/red_mug.pcd";
  }
  // Every file under `dir`, with its size: no partial or 0-byte output, no temporary left.
  void expectNoFileIn(const std::string& dir) {
    if (!fs::exists(dir)) return;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      EXPECT_FALSE(e.is_regular_file()) << e.path() << " (" << fs::file_size(e.path()) << " bytes)";
    }
  }
  palpate::testing::TempDir tmp_{"palpate-cli-hostile"};
  fs::path dir_ = tmp_.fsPath();
};

// U2: a full disk left a 0-byte capture/object .pcd behind, with PCL's "Error during open!".
TEST_F(CliHostile, SegmentOnAFullDiskLeavesNoPartialCloudAndSaysWhy) {
  const auto r = runCli("segment " + scene() + " --out " + path("seg"), fileSizeLimit(1));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot write '" + path("seg") + "/object_"));
  EXPECT_THAT(r.output, HasSubstr("File too large"));
  EXPECT_THAT(r.output, Not(HasSubstr("PCDWriter")));
  expectNoFileIn(path("seg"));
}

// U2: the camera was connected before the output folder was checked.
TEST_F(CliHostile, CaptureChecksItsOutputFolderBeforeTheCamera) {
  std::ofstream(path("file")) << "x";
  const auto r = runCli("capture --camera rtsp://127.0.0.1:9 --out " + path("file/cap"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot create the output folder '" + path("file/cap") + "'"));
  EXPECT_THAT(r.output, HasSubstr("is a file, not a folder"));
  EXPECT_THAT(r.output, Not(HasSubstr("rtsp://"))) << "the camera was contacted first";
}

// U3: "cannot write the grasp pool file" without the reason, and a 0-byte pool.json left.
TEST_F(CliHostile, GraspsOnAFullDiskSaysWhyAndLeavesNoPoolFile) {
  const auto r =
      runCli("grasps " + mug() + " --on-table --samples 300 --out " + path("g"), fileSizeLimit(8));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot write '" + path("g") + "/pool.json': File too large"));
  EXPECT_THAT(r.output, HasSubstr("free space or choose a writable folder"));
  expectNoFileIn(path("g"));
}

// C1, S4 on the command line: `compare --probes` read a depth bomb (SIGSEGV) and a repeated key.
TEST_F(CliHostile, CompareRefusesADepthBombAndARepeatedKeyInAProbe) {
  const std::string set =
      R"({"grasps": [{"id": 1, "position": [0, 0, 0.1], "quaternion_wxyz": [1, 0, 0, 0],
                      "width": 0.05}]})";
  std::ofstream(path("human.json")) << set;
  std::ofstream(path("algorithm.json")) << set;
  fs::create_directories(path("probes/human"));
  const std::string compare = "compare --human " + path("human.json") + " --algorithm " +
                              path("algorithm.json") + " --probes " + path("probes") + " --out " +
                              path("c");
  std::ofstream(path("probes/human/probe_1.json"))
      << std::string(200000, '[') + std::string(200000, ']');
  const auto deep = runCli(compare);
  EXPECT_EQ(deep.code, 2) << deep.output;
  EXPECT_THAT(deep.output, HasSubstr("nested too deep"));
  std::ofstream(path("probes/human/probe_1.json"), std::ios::trunc)
      << R"({"format": "palpate probe 1", "grasp_id": 99999, "grasp_id": 1})";
  const auto twice = runCli(compare);
  EXPECT_EQ(twice.code, 2) << twice.output;
  EXPECT_THAT(twice.output, HasSubstr("gives the key 'grasp_id' twice"));
}

// U8: `--segmentation magic` showed CLI11's "Check magic value in {...} FAILED".
TEST_F(CliHostile, AnUnknownSegmentationModeNamesTheModes) {
  const auto r = runCli("segment " + scene() + " --segmentation magic --out " + path("s"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("'magic' is not a segmentation mode; use convexity"));
  EXPECT_THAT(r.output, Not(HasSubstr("FAILED")));
  const auto upper = runCli("segment " + scene() + " --segmentation EUCLIDEAN --out " + path("e"));
  EXPECT_EQ(upper.code, 0) << upper.output;
}

// U8: batch said "no tactile poses; compute the saliency map ... first" though it had computed the
// map. A rod 2 mm thick: a pool of grasps across it, but every supervoxel's points lie so nearly on
// a line that none gives a surface normal, so the map has no tactile pose.
TEST_F(CliHostile, BatchSaysTheMapItComputedGaveNoTactilePose) {
  fs::create_directories(dir_ / "in");
  {
    std::ofstream f(dir_ / "in" / "rod.pcd");
    const int n = 2000;
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n";
    for (int i = 0; i < n; ++i) {
      f << i * 0.0001 << " " << 0.001 * std::cos(i * 0.7) << " " << 0.02 + 0.001 * std::sin(i * 0.7)
        << "\n";
    }
  }
  const auto r = runCli("batch " + path("in") + " --out " + path("out"));
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("FAILED at selection: the saliency map of this cloud (2000 "
                                  "points) gives no tactile pose"));
  EXPECT_THAT(r.output, HasSubstr("'palpate saliency' shows the map"));
  EXPECT_THAT(r.output, Not(HasSubstr("first")));
}

}  // namespace
}  // namespace palpate

// Hostile use of the commands (docs/robustness.md): a probe longer than its record timeout, the
// same grasp probed three times, `compare --probes` on what `probe` writes, a human pick listed
// three times or a wrong n_a, output folders that would collide (batch, segment), a truncated
// output that done.json still vouched for.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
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
using testing::readJsonFile;
using testing::runCli;

class CliRobustness : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // A 4 x 6 x 10 cm box standing on z = 0 and a pool with grasp 3 squeezing it from above.
  void writeBoxAndPool() {
    std::ofstream(path("box.ply"))
        << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
           "property float z\nelement face 12\nproperty list uchar int vertex_indices\n"
           "end_header\n-0.02 -0.03 0\n0.02 -0.03 0\n0.02 0.03 0\n-0.02 0.03 0\n"
           "-0.02 -0.03 0.1\n0.02 -0.03 0.1\n0.02 0.03 0.1\n-0.02 0.03 0.1\n"
           "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n"
           "3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
    std::ofstream(path("pool.json")) << R"({"grasps": [
      {"id": 3, "position": [0, 0, 0.075], "quaternion_wxyz": [0.5, 0.5, 0.5, -0.5], "width": 0.04},
      {"id": 7, "position": [0, 0, 0.07], "quaternion_wxyz": [0.5, 0.5, 0.5, -0.5], "width": 0.04}]})";
  }
  std::string probe(const std::string& args) const {
    return "probe --object " + path("box.ply") + " --grasps " + path("pool.json") + " " + args;
  }
  palpate::testing::TempDir tmp_{"palpate-cli"};
  fs::path dir_ = tmp_.fsPath();
};

TEST_F(CliRobustness, OutOfMemoryIsAClearErrorNotStdBadAlloc) {
  // A process limited in address space runs out of memory while it segments a scene (307,200
  // points; the PCL module is loaded on the way, docs/architecture.md "The two executables"): the
  // user reads what to do (exit 2), never "std::bad_alloc" (exit 3), an abort, or "reinstall"
  // because the module's segments did not fit. How much address space the binary needs just to
  // load depends on the build, and below that the loader fails before main, where nothing can be
  // caught. So the limit is stepped up from where `palpate --version` first starts until the job
  // fits; every limit in between must give the clear message.
  int out_of_memory = 0;
  bool fitted = false;
  const std::string scene =
      std::string(PALPATE_SAMPLES) + "/scenes/pcl/table_scene_mug_stereo_textured.pcd";
  for (int mb = 60; mb <= 1200 && !fitted; mb += 8) {
    const std::string limit = "ulimit -v " + std::to_string(mb * 1000) + "; ";
    if (runCli("--version", limit).code != 0) continue;  // does not load at this limit
    const auto r = runCli("segment " + scene + " --out " + path("oom"), limit);
    if (r.code == 0) {
      fitted = true;
      break;
    }
    // Where only a few MB are left after loading, OpenMP's runtime may fail to create its
    // threads; it ends the process itself (exit 1) naming the resource, before any of our code
    // can answer. That is the one outcome besides palpate's own message.
    if (r.code == 1 && r.output.find("libgomp: Thread creation failed") != std::string::npos) {
      continue;
    }
    ++out_of_memory;
    EXPECT_EQ(r.code, 2) << mb << " MB: " << r.output;
    EXPECT_THAT(r.output, HasSubstr("(ulimit -v)")) << mb << " MB";
    EXPECT_THAT(r.output, HasSubstr("out of memory")) << mb << " MB";
    EXPECT_THAT(r.output, HasSubstr("downsample or crop")) << mb << " MB";
    EXPECT_THAT(r.output, Not(HasSubstr("bad_alloc"))) << mb << " MB";
    EXPECT_THAT(r.output, Not(HasSubstr("reinstall"))) << mb << " MB";
  }
  EXPECT_TRUE(fitted) << "the job did not fit in 1.2 GB of address space";
  EXPECT_GE(out_of_memory, 3) << "fewer than 3 limits between loading and fitting: the test "
                                 "tested little";
}

TEST_F(CliRobustness, AProbeLongerThanItsRecordTimeoutIsRefusedNotACrash) {
  writeBoxAndPool();
  const auto r = runCli(probe("--ids 3 --frames 205 --out " + path("p")));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--frames 205"));
  EXPECT_THAT(r.output, HasSubstr("use at most --frames 200"));
  const auto ok = runCli(probe("--ids 3 --frames 200 --out " + path("p")));
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST_F(CliRobustness, TheSameGraspListedThreeTimesIsRefused) {
  writeBoxAndPool();
  const auto r = runCli(probe("--ids 3,3,3 --out " + path("p")));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("grasp 3 is listed 3 times"));
  EXPECT_FALSE(fs::exists(path("p")));
}

TEST_F(CliRobustness, CompareReadsWhatProbeWritesAndRefusesRepeatedPicksAndAWrongNa) {
  writeBoxAndPool();
  ASSERT_EQ(runCli(probe("--ids 3,7 --out " + path("probes/human"))).code, 0);
  ASSERT_EQ(runCli(probe("--ids 3,7 --out " + path("probes/algorithm"))).code, 0);
  std::ofstream(path("human.json")) << R"({"grasp_ids": [3, 7]})";
  std::ofstream(path("algorithm.json")) << R"({"n_a": 2, "grasp_ids": [7, 3]})";
  const auto r = runCli("compare --human " + path("human.json") + " --algorithm " +
                        path("algorithm.json") + " --pool " + path("pool.json") + " --probes " +
                        path("probes") + " --out " + path("cmp"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cosine"));
  const auto cmp = readJsonFile(path("cmp/compare.json"));
  EXPECT_EQ(cmp["tactile"]["cosine"]["n"], 2) << cmp["tactile"].dump();
  EXPECT_EQ(cmp["tactile"]["human_entropy_bits"]["n"], 2);

  std::ofstream(path("thrice.json")) << R"({"grasp_ids": [3, 3, 3]})";
  const auto thrice = runCli("compare --human " + path("thrice.json") + " --algorithm " +
                             path("algorithm.json") + " --pool " + path("pool.json"));
  EXPECT_EQ(thrice.code, 2) << thrice.output;
  EXPECT_THAT(thrice.output, HasSubstr("grasp 3 is listed 3 times"));
  std::ofstream(path("wrong_na.json")) << R"({"n_a": 5, "grasp_ids": [3, 7]})";
  const auto wrong = runCli("compare --human " + path("human.json") + " --algorithm " +
                            path("wrong_na.json") + " --pool " + path("pool.json"));
  EXPECT_EQ(wrong.code, 2) << wrong.output;
  EXPECT_THAT(wrong.output, HasSubstr("declares n_a = 5 but holds 2 grasps"));
  std::ofstream(path("one.json")) << R"({"grasp_ids": [3]})";
  const auto fewer = runCli("compare --human " + path("one.json") + " --algorithm " +
                            path("algorithm.json") + " --pool " + path("pool.json"));
  EXPECT_EQ(fewer.code, 2) << fewer.output;
  EXPECT_THAT(fewer.output, HasSubstr("the subject picks exactly n_a grasps"));
}

// The folders under OUT that hold `marker`, relative to OUT.
std::set<std::string> foldersWith(const fs::path& out, const std::string& marker) {
  std::set<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.path().filename() == marker) {
      found.insert(e.path().parent_path().lexically_relative(out).generic_string());
    }
  }
  return found;
}

TEST_F(CliRobustness, BatchOutputFoldersNeverCollide) {
  // obj.pcd and obj.ply both want OUT/obj, and then OUT/obj_pcd, which obj_pcd.pcd has. Every
  // cloud here fails to load (quickly), and each must get its own error.json.
  fs::create_directories(path("in"));
  for (const char* name : {"obj.pcd", "obj.ply", "obj_pcd.pcd"}) {
    std::ofstream(path("in/") + name) << "not a cloud\n";
  }
  const auto r = runCli("batch " + path("in") + " --out " + path("out"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(foldersWith(path("out"), "error.json"),
            (std::set<std::string>{"obj.pcd", "obj_ply", "obj_pcd"}));
  EXPECT_EQ(readJsonFile(path("out/obj.pcd/error.json"))["input"], "obj.pcd");
  EXPECT_EQ(readJsonFile(path("out/obj_pcd/error.json"))["input"], "obj_pcd.pcd");
  EXPECT_EQ(readJsonFile(path("out/obj_ply/error.json"))["input"], "obj.ply");
}

TEST_F(CliRobustness, BatchRedoesACloudWhoseOutputWasTruncated) {
  fs::create_directories(path("in"));
  fs::copy_file(fs::path(PALPATE_TEST_DATA) / "krylon.pcd", path("in/krylon.pcd"));
  const std::string cmd = "batch " + path("in") + " --out " + path("out") +
                          " --samples 150 --min 0 --max 80 --no-table";
  ASSERT_EQ(runCli(cmd).code, 0);
  const auto again = runCli(cmd);
  EXPECT_THAT(again.output, HasSubstr("0 done, 1 skipped"));
  fs::resize_file(path("out/krylon/pool.json"), fs::file_size(path("out/krylon/pool.json")) / 2);
  const auto redo = runCli(cmd);
  EXPECT_EQ(redo.code, 0) << redo.output;
  EXPECT_THAT(redo.output, HasSubstr("1 done, 0 skipped")) << redo.output;
  EXPECT_NO_THROW(readJsonFile(path("out/krylon/pool.json")));
}

TEST_F(CliRobustness, SegmentingTwoScenesOfTheSameNameKeepsBoth) {
  const std::string scene =
      std::string(PALPATE_SAMPLES) + "/scenes/pcl/table_scene_mug_stereo_textured.pcd";
  fs::create_directories(path("x1"));
  fs::create_directories(path("x2"));
  fs::copy_file(scene, path("x1/scene.pcd"));
  fs::copy_file(scene, path("x2/scene.pcd"));
  const auto r = runCli("segment " + path("x1/scene.pcd") + " " + path("x2/scene.pcd") + " --out " +
                        path("O"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readJsonFile(path("O/x1_scene/summary.json"))["input"], path("x1/scene.pcd"));
  EXPECT_EQ(readJsonFile(path("O/x2_scene/summary.json"))["input"], path("x2/scene.pcd"));
  // The same file twice is a mistake, said before any work.
  const auto twice = runCli("segment " + path("x1/scene.pcd") + " " + path("x1/scene.pcd") +
                            " --out " + path("T"));
  EXPECT_EQ(twice.code, 2) << twice.output;
  EXPECT_THAT(twice.output, HasSubstr("is given twice"));
  EXPECT_FALSE(fs::exists(path("T")));
}

TEST_F(CliRobustness, AMeshPathToASystemFileDoesNotShowItsBytes) {
  writeBoxAndPool();
  const auto r = runCli("probe --object /etc/passwd --grasps " + path("pool.json") +
                        " --ids 3 --out " + path("p"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("/etc/passwd"));
  EXPECT_THAT(r.output, Not(HasSubstr("root:")));
}

}  // namespace
}  // namespace palpate

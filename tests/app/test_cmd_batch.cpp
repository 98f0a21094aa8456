// palpate batch: outputs per cloud, resumability (done.json), sharding, failing clouds.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "cli_runner.h"
#include "palpate/core/grasp_pool_io.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using testing::readJsonFile;
using testing::runCli;
using testing::TempDir;

// Cheap pool settings: the pipeline is what is tested here, not the pool's size.
const std::string kFast = " --samples 150 --min 0 --max 80 --no-table";

// A folder of three clouds (sorted: broken.ply, krylon.pcd, nested/milk_color.pcd) and a file
// that is not a cloud.
fs::path makeInput(const TempDir& tmp) {
  const fs::path root = tmp.fsPath();
  const fs::path in = root / "in";
  fs::create_directories(in / "nested");
  fs::copy_file(fs::path(PALPATE_TEST_DATA) / "krylon.pcd", in / "krylon.pcd");
  fs::copy_file(fs::path(PALPATE_TEST_DATA) / "milk_color.pcd", in / "nested" / "milk_color.pcd");
  // A PLY whose header promises 500 binary vertices that are not there.
  std::ofstream(in / "broken.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 500\n"
                                      "property float x\nproperty float y\nproperty float z\n"
                                      "end_header\n\x01\x02\x03";
  std::ofstream(in / "notes.txt") << "not a cloud\n";
  return root;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The stems (relative output folders) that hold a done.json or an error.json.
std::set<std::string> stemsWith(const fs::path& out, const std::string& marker) {
  std::set<std::string> stems;
  if (!fs::exists(out)) return stems;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.path().filename() == marker) {
      stems.insert(e.path().parent_path().lexically_relative(out).generic_string());
    }
  }
  return stems;
}

void expectCompleteOutputs(const fs::path& dir, const fs::path& input) {
  for (const char* f :
       {"summary.json", "tactile_poses.json", "pool.json", "selection.json", "done.json"}) {
    ASSERT_TRUE(fs::exists(dir / f)) << dir / f;
  }
  EXPECT_FALSE(fs::exists(dir / "error.json"));
  EXPECT_FALSE(fs::exists(dir / "done.json.tmp"));
  const auto done = readJsonFile((dir / "done.json").string());
  EXPECT_EQ(done["input_size"].get<std::uintmax_t>(), fs::file_size(input));
  EXPECT_EQ(done["params_hash"].get<std::string>().size(), 16u);
  const auto summary = readJsonFile((dir / "summary.json").string());
  const auto poses = readJsonFile((dir / "tactile_poses.json").string());
  EXPECT_GT(summary["points"].get<int>(), 1000);
  ASSERT_EQ(poses.size(), summary["tactile_poses"].get<std::size_t>());
  ASSERT_GT(poses.size(), 0u);
  // The pool is written in core's format and reads back; the selection refers to its grasps.
  const GraspPool pool = loadGraspPoolJson((dir / "pool.json").string());
  ASSERT_GT(pool.grasps.size(), 0u);
  EXPECT_EQ(done["pool"].get<std::size_t>(), pool.grasps.size());
  const auto selection = readJsonFile((dir / "selection.json").string());
  EXPECT_EQ(selection["n_a"].get<std::size_t>(), selection["grasp_ids"].size());
  EXPECT_EQ(selection["grasps"].size(), selection["grasp_ids"].size());
  std::set<int> ids;
  for (const Grasp& g : pool.grasps) ids.insert(g.id);
  for (const auto& id : selection["grasp_ids"]) EXPECT_TRUE(ids.count(id.get<int>())) << id;
}

TEST(BatchCommand, WritesEveryOutputReportsTheBadFileAndResumes) {
  const TempDir tmp;
  const fs::path root = makeInput(tmp);
  const fs::path in = root / "in", out = root / "out";
  const auto first = runCli("batch " + in.string() + " --out " + out.string() + kFast);
  // The broken file fails; the batch goes on and exits 1 at the end.
  EXPECT_EQ(first.code, 1) << first.output;
  expectCompleteOutputs(out / "krylon", in / "krylon.pcd");
  expectCompleteOutputs(out / "nested" / "milk_color", in / "nested" / "milk_color.pcd");
  EXPECT_EQ(stemsWith(out, "done.json"), (std::set<std::string>{"krylon", "nested/milk_color"}));
  EXPECT_FALSE(fs::exists(out / "notes"));

  ASSERT_TRUE(fs::exists(out / "broken" / "error.json")) << first.output;
  EXPECT_FALSE(fs::exists(out / "broken" / "done.json"));
  const auto error = readJsonFile((out / "broken" / "error.json").string());
  EXPECT_EQ(error["input"], "broken.ply");
  EXPECT_EQ(error["stage"], "load");
  EXPECT_NE(error["error"].get<std::string>().find("broken.ply"), std::string::npos);
  EXPECT_NE(error["error"].get<std::string>().find("truncated"), std::string::npos) << error;

  // Progress lines in sorted order, then the summary table.
  const std::string& log = first.output;
  const auto p1 = log.find("[1/3] broken.ply: FAILED at load");
  const auto p2 = log.find("[2/3] krylon.pcd: 4467 points");
  const auto p3 = log.find("[3/3] nested/milk_color.pcd: 13704 points");
  ASSERT_NE(p1, std::string::npos) << log;
  ASSERT_NE(p2, std::string::npos) << log;
  ASSERT_NE(p3, std::string::npos) << log;
  EXPECT_LT(p1, p2);
  EXPECT_LT(p2, p3);
  EXPECT_NE(log.find("ETA"), std::string::npos);
  EXPECT_NE(log.find("3 of 3 clouds; 2 done, 0 skipped, 1 failed"), std::string::npos) << log;

  // A second run skips what is done (the markers stay byte-identical) and retries the failure.
  const std::string krylon_done = slurp(out / "krylon" / "done.json");
  const std::string milk_done = slurp(out / "nested" / "milk_color" / "done.json");
  const auto second = runCli("batch " + in.string() + " --out " + out.string() + kFast);
  EXPECT_EQ(second.code, 1) << second.output;
  EXPECT_NE(second.output.find("[2/3] krylon.pcd: done earlier"), std::string::npos)
      << second.output;
  EXPECT_NE(second.output.find("0 done, 2 skipped, 1 failed"), std::string::npos) << second.output;
  EXPECT_EQ(slurp(out / "krylon" / "done.json"), krylon_done);
  EXPECT_EQ(slurp(out / "nested" / "milk_color" / "done.json"), milk_done);

  // A newer input (same bytes, later mtime) is redone; different params redo everything.
  fs::last_write_time(in / "krylon.pcd",
                      fs::last_write_time(in / "krylon.pcd") + std::chrono::seconds(5));
  fs::remove(in / "broken.ply");
  const auto third = runCli("batch " + in.string() + " --out " + out.string() + kFast);
  EXPECT_EQ(third.code, 0) << third.output;
  EXPECT_NE(third.output.find("2 of 2 clouds; 1 done, 1 skipped, 0 failed"), std::string::npos)
      << third.output;
  EXPECT_NE(slurp(out / "krylon" / "done.json"), krylon_done);
  expectCompleteOutputs(out / "krylon", in / "krylon.pcd");
  const auto other = runCli("batch " + in.string() + " --out " + out.string() + kFast +
                            " --per-pose 2 --shard 1/2");
  EXPECT_EQ(other.code, 0) << other.output;
  EXPECT_NE(other.output.find("1 of 2 clouds; 1 done, 0 skipped"), std::string::npos)
      << other.output;
}

TEST(BatchCommand, ShardsPartitionTheSortedFilesExactly) {
  const TempDir tmp;
  const fs::path root = makeInput(tmp);
  const fs::path in = root / "in";
  const auto one =
      runCli("batch " + in.string() + " --out " + (root / "s1").string() + " --shard 1/2" + kFast);
  const auto two =
      runCli("batch " + in.string() + " --out " + (root / "s2").string() + " --shard 2/2" + kFast);
  // Sorted: 0 broken.ply, 1 krylon.pcd, 2 nested/milk_color.pcd; shard i takes index % 2 == i-1.
  EXPECT_EQ(one.code, 1) << one.output;  // it holds the broken file
  EXPECT_EQ(two.code, 0) << two.output;
  std::set<std::string> s1 = stemsWith(root / "s1", "done.json");
  const std::set<std::string> e1 = stemsWith(root / "s1", "error.json");
  s1.insert(e1.begin(), e1.end());
  std::set<std::string> s2 = stemsWith(root / "s2", "done.json");
  const std::set<std::string> e2 = stemsWith(root / "s2", "error.json");
  s2.insert(e2.begin(), e2.end());
  EXPECT_EQ(s1, (std::set<std::string>{"broken", "nested/milk_color"}));
  EXPECT_EQ(s2, (std::set<std::string>{"krylon"}));
  EXPECT_NE(one.output.find("shard 1/2: 2 of 3 clouds"), std::string::npos) << one.output;
  EXPECT_NE(two.output.find("shard 2/2: 1 of 3 clouds"), std::string::npos) << two.output;
  // More shards than files: the extra shard has nothing to do and succeeds.
  const auto empty =
      runCli("batch " + in.string() + " --out " + (root / "s5").string() + " --shard 5/5" + kFast);
  EXPECT_EQ(empty.code, 0) << empty.output;
  EXPECT_NE(empty.output.find("shard 5/5: 0 of 3 clouds"), std::string::npos) << empty.output;
}

TEST(BatchCommand, RefusesBadShardsAndMissingFolders) {
  const TempDir tmp;
  const fs::path root = tmp.fsPath();
  fs::create_directories(root / "in");
  for (const char* shard : {"0/2", "3/2", "1/0", "two", "1/2/3"}) {
    const auto r = runCli("batch " + (root / "in").string() + " --out " + (root / "o").string() +
                          " --shard " + shard);
    EXPECT_EQ(r.code, 2) << shard << ": " << r.output;
    EXPECT_NE(r.output.find("--shard '" + std::string(shard) + "'"), std::string::npos) << r.output;
  }
  const auto none = runCli("batch " + (root / "in").string() + " --out " + (root / "o").string());
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("no .pcd or .ply file"), std::string::npos) << none.output;
  const auto missing =
      runCli("batch " + (root / "nope").string() + " --out " + (root / "o").string());
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("is not a folder"), std::string::npos) << missing.output;
}

TEST(BatchCommand, ScenesAreSegmentedAndTheirObjectProcessed) {
  const TempDir tmp;
  const fs::path root = tmp.fsPath();
  fs::create_directories(root / "in");
  fs::copy_file(fs::path(PALPATE_SAMPLES) / "scenes" / "realsense" / "red_mug.pcd",
                root / "in" / "red_mug.pcd");
  const auto r = runCli("batch " + (root / "in").string() + " --out " + (root / "out").string() +
                        " --scene --samples 150 --min 0 --max 80");
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path dir = root / "out" / "red_mug";
  expectCompleteOutputs(dir, root / "in" / "red_mug.pcd");
  const auto summary = readJsonFile((dir / "summary.json").string());
  ASSERT_TRUE(summary.contains("scene")) << summary;
  EXPECT_GE(summary["scene"]["objects"].get<int>(), 1);
  EXPECT_EQ(summary["scene"]["object"], 0);
  // The object, not the whole capture, went through the pipeline.
  const auto done = readJsonFile((dir / "done.json").string());
  EXPECT_EQ(done["points"], summary["scene"]["object_points"]);
  EXPECT_EQ(summary["points"], summary["scene"]["object_points"]);
  EXPECT_LT(done["points"].get<std::size_t>(),
            summary["scene"]["capture_points"].get<std::size_t>() / 2);
  EXPECT_TRUE(done["params"]["scene"].get<bool>());
  // The table comes from the capture: the object-cloud table flags make no sense here.
  const auto both = runCli("batch " + (root / "in").string() + " --out " + (root / "out").string() +
                           " --scene --on-table");
  EXPECT_EQ(both.code, 2) << both.output;
  EXPECT_NE(both.output.find("--on-table / --no-table are for object clouds"), std::string::npos)
      << both.output;
}

TEST(BatchCommand, ClashingStemsKeepTheirExtensions) {
  // x.pcd and x.ply would both write OUT/x: each keeps its extension instead (OUT/x_pcd, x_ply).
  const TempDir tmp;
  const fs::path root = tmp.fsPath();
  fs::create_directories(root / "in");
  fs::copy_file(fs::path(PALPATE_TEST_DATA) / "krylon.pcd", root / "in" / "x.pcd");
  fs::copy_file(fs::path(PALPATE_SAMPLES) / "objects" / "ycb" / "061_foam_brick.ply",
                root / "in" / "x.ply");
  const auto r = runCli("batch " + (root / "in").string() + " --out " + (root / "out").string() +
                        " --mesh-samples 3000" + kFast);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(stemsWith(root / "out", "done.json"), (std::set<std::string>{"x_pcd", "x_ply"}));
  EXPECT_EQ(readJsonFile((root / "out" / "x_ply" / "summary.json").string())["points"], 3000);
}

}  // namespace
}  // namespace palpate

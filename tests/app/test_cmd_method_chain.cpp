// The method's commands chained as a user's script would: grasps -> select (tactile poses
// computed from the object) -> compare, with their stable outputs and their errors.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using palpate::testing::readJsonFile;
using palpate::testing::runCli;
using ::testing::HasSubstr;

class MethodChain : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string krylon() { return std::string(PALPATE_TEST_DATA) + "/krylon.pcd"; }
  palpate::testing::TempDir tmp_;
  fs::path dir_ = tmp_.fsPath();
};

TEST_F(MethodChain, GraspsSelectCompareOnKrylon) {
  const auto grasps = runCli("grasps " + krylon() + " --on-table --out " + path("pool"));
  ASSERT_EQ(grasps.code, 0) << grasps.output;
  const auto pool = readJsonFile(path("pool/pool.json"));
  ASSERT_GE(pool.at("grasps").size(), 200u);
  std::set<int> ids;
  for (const auto& g : pool["grasps"]) ids.insert(g.at("id").get<int>());

  // --on-table moved the cloud; select must see the same frame: use the pool's own cloud.
  const std::string object = fs::exists(path("pool/object.pcd")) ? path("pool/object.pcd") : "";
  ASSERT_FALSE(object.empty()) << "grasps --on-table must write the cloud it planned on";
  // With each pose's own radius (1-5 cm around a supervoxel's centroid, docs/method.md) nothing on
  // the can matches: its grasps' origins lie between the pads, on the can's axis, 3 cm inside
  // the surface. The command says so and fails.
  const auto strict =
      runCli("select " + object + " --pool " + path("pool/pool.json") + " --out " + path("strict"));
  EXPECT_EQ(strict.code, 2) << strict.output;
  EXPECT_THAT(strict.output, HasSubstr("no pool grasp lies within the radius"));
  const auto select = runCli("select " + object + " --pool " + path("pool/pool.json") +
                             " --radius 0.05 --out " + path("sel"));
  ASSERT_EQ(select.code, 0) << select.output;
  EXPECT_THAT(select.output, HasSubstr("tactile poses"));
  const auto sel = readJsonFile(path("sel/selection.json"));
  const auto n_a = sel.at("n_a").get<std::size_t>();
  ASSERT_GE(n_a, 1u);
  ASSERT_EQ(sel.at("grasp_ids").size(), n_a);
  for (const auto& id : sel["grasp_ids"]) EXPECT_TRUE(ids.count(id.get<int>())) << id;
  ASSERT_EQ(sel.at("grasps").size(), n_a);  // pool-style entries, for compare and probe
  EXPECT_EQ(sel.at("n_a_before_cap").get<std::size_t>(), n_a);  // no cap by default

  // The cap keeps at most --max-grasps of the set (a subset of it), and says how many it had.
  ASSERT_GE(n_a, 2u);
  const std::size_t cap = std::min<std::size_t>(20, n_a - 1);
  const auto capped = runCli("select " + object + " --pool " + path("pool/pool.json") +
                             " --radius 0.05 --max-grasps " + std::to_string(cap) + " --out " +
                             path("capped"));
  ASSERT_EQ(capped.code, 0) << capped.output;
  const auto cj = readJsonFile(path("capped/selection.json"));
  EXPECT_EQ(cj.at("n_a").get<std::size_t>(), cap);
  EXPECT_EQ(cj.at("n_a_before_cap").get<std::size_t>(), n_a);
  EXPECT_EQ(cj.at("params").at("max_grasps").get<std::size_t>(), cap);
  std::set<int> all_ids;
  for (const auto& id : sel["grasp_ids"]) all_ids.insert(id.get<int>());
  for (const auto& id : cj["grasp_ids"]) EXPECT_TRUE(all_ids.count(id.get<int>())) << id;
  const auto negative = runCli("select " + object + " --pool " + path("pool/pool.json") +
                               " --max-grasps -3 --out " + path("neg"));
  EXPECT_EQ(negative.code, 2) << negative.output;
  EXPECT_THAT(negative.output, HasSubstr("--max-grasps"));

  // A "human" who picked the pool's first n_a grasps.
  nlohmann::json human = {{"grasps", nlohmann::json::array()}};
  for (std::size_t i = 0; i < n_a && i < pool["grasps"].size(); ++i) {
    human["grasps"].push_back(pool["grasps"][i]);
  }
  std::ofstream(path("human.json")) << human.dump();
  const auto compare = runCli("compare --human " + path("human.json") + " --algorithm " +
                              path("sel/selection.json") + " --out " + path("cmp"));
  ASSERT_EQ(compare.code, 0) << compare.output;
  EXPECT_THAT(compare.output, HasSubstr("position"));
  const auto cmp = readJsonFile(path("cmp/compare.json"));
  EXPECT_EQ(cmp.at("n_a").get<std::size_t>(), n_a);
  EXPECT_GT(cmp.at("position_error_m").get<double>(), 0.0);
  EXPECT_LT(cmp.at("position_error_m").get<double>(), 0.2);

  // Comparing a set with itself: zero error.
  const auto self = runCli("compare --human " + path("sel/selection.json") + " --algorithm " +
                           path("sel/selection.json") + " --out " + path("self"));
  ASSERT_EQ(self.code, 0) << self.output;
  const auto selfj = readJsonFile(path("self/compare.json"));
  EXPECT_NEAR(selfj.at("position_error_m").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(selfj.at("orientation_error_phi_rad").get<double>(), 0.0, 1e-9);
}

TEST_F(MethodChain, BadInputNamesTheFileAndTheRemedy) {
  std::ofstream(path("broken.json")) << "{\"grasps\": [{\"id\": 1, \"position\": [0, 0]}]}";
  const auto bad_pool =
      runCli("select " + krylon() + " --pool " + path("broken.json") + " --out " + path("s"));
  EXPECT_EQ(bad_pool.code, 2);
  EXPECT_THAT(bad_pool.output, HasSubstr("broken.json"));
  const auto no_object = runCli("select --pool " + path("broken.json") + " --out " + path("s"));
  EXPECT_EQ(no_object.code, 2);
  EXPECT_THAT(no_object.output, HasSubstr("--tactile-poses"));
  std::ofstream(path("empty.json")) << "{\"grasps\": []}";
  const auto empty = runCli("compare --human " + path("empty.json") + " --algorithm " +
                            path("empty.json"));
  EXPECT_EQ(empty.code, 2);
  EXPECT_THAT(empty.output, HasSubstr("empty.json"));
}

}  // namespace

// The method's parameter description, the pipeline and the file formats of core.
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/method_params.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/tactile_poses.h"
#include "saliency_shapes.h"
#include "temp_dir.h"

namespace palpate {
namespace {

using ::testing::HasSubstr;

struct Collect {
  std::vector<ParamSpec> specs;
  std::set<std::string> bools;  // section.key of the true/false fields
  template <typename T>
  void operator()(const ParamSpec& s, T&) {
    specs.push_back(s);
    if (std::is_same_v<T, bool>) bools.insert(std::string(s.section) + "." + s.key);
  }
};

Collect described() {
  MethodParams p;
  Collect c;
  serialize(p, c);
  return c;
}

std::vector<ParamSpec> specs() { return described().specs; }

std::string errorOf(const nlohmann::json& method) {
  try {
    methodParamsFromJson(method);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MethodParamsDescription, NamesEachFieldAndFlagOnce) {
  std::set<std::string> keys, flags;
  for (const ParamSpec& s : specs()) {
    EXPECT_TRUE(keys.insert(std::string(s.section) + "." + s.key).second) << s.key;
    if (s.flag) {
      EXPECT_TRUE(flags.insert(s.flag).second) << s.flag;
    }
    EXPECT_LE(s.lo, s.hi) << s.key;
    EXPECT_NE(std::string(s.help), "") << s.key;
    EXPECT_NE(std::string(s.paper), "") << s.key;
  }
  EXPECT_GE(keys.size(), 20u);
  EXPECT_EQ(findParamByFlag("--samples"), findParam("pool", "samples"));
  EXPECT_EQ(findParamByFlag("--no-such-flag"), nullptr);
}

TEST(MethodParamsDescription, DefaultsLieInTheirRanges) {
  EXPECT_NO_THROW(validateMethodParams(MethodParams{}));
  const MethodParams d = methodParamsFromJson(nlohmann::json::object());
  EXPECT_EQ(d.saliency.normals.k, SaliencyParams{}.normals.k);
  EXPECT_EQ(d.pool.samples, PoolParams{}.samples);
  EXPECT_EQ(d.selection.per_pose, SelectionParams{}.per_pose);
}

// Every study key takes the ends of its range and refuses a value past them, naming
// method.<section>.<key>; keys not in the study are refused as unknown.
TEST(MethodParamsDescription, StudyBlockTakesTheRangeEndsAndRefusesBeyond) {
  for (const ParamSpec& s : specs()) {
    const std::string name = std::string("method.") + s.section + "." + s.key;
    nlohmann::json m = {{s.section, nlohmann::json::object()}};
    if (!s.in_study) {
      m[s.section][s.key] = 1;
      EXPECT_THAT(errorOf(m), HasSubstr(name + " is not a parameter")) << name;
      continue;
    }
    if (std::string(s.key) == "ranking") {
      m[s.section][s.key] = "geodesic";
      EXPECT_EQ(methodParamsFromJson(m).selection.ranking, OrientationRanking::kGeodesic);
      m[s.section][s.key] = 3;
      EXPECT_THAT(errorOf(m), HasSubstr(name));
      continue;
    }
    if (described().bools.count(std::string(s.section) + "." + s.key)) {
      for (const bool b : {false, true}) {
        m[s.section][s.key] = b;
        EXPECT_EQ(errorOf(m), "no error") << name << " = " << b;
      }
      m[s.section][s.key] = 1;
      EXPECT_THAT(errorOf(m), HasSubstr(name + " must be true or false"));
      continue;
    }
    // A field whose `lo` means "none" (the cap on n_a: 0 = no cap) may not be written as `lo` in
    // a study file: leaving the key out says that.
    if (s.lo_means_none) {
      m[s.section][s.key] = s.lo;
      EXPECT_THAT(errorOf(m), HasSubstr(name + " must be a number in [1, "));
      EXPECT_THAT(errorOf(m), HasSubstr("leave the key out for none"));
    }
    // Cross-field rules: the supervoxel seed spacing stays >= the voxel resolution, the largest
    // match radius >= the smallest; test each end alone.
    for (double v : {s.lo_means_none ? s.lo + 1 : s.lo, s.hi}) {
      m[s.section][s.key] = v;
      const std::string key = s.key;
      const bool seed_cross = (key == "supervoxel_resolution_m" && v > 0.01) ||
                              (key == "seed_resolution_m" && v < 0.005);
      const bool radius_cross =
          (key == "min_radius_m" && v > 0.05) || (key == "max_radius_m" && v < 0.01);
      if (seed_cross) {
        EXPECT_THAT(errorOf(m), HasSubstr("seed_resolution_m must be >=")) << name;
      } else if (radius_cross) {
        EXPECT_THAT(errorOf(m), HasSubstr("max_radius_m must be >= min_radius_m")) << name;
      } else {
        EXPECT_EQ(errorOf(m), "no error") << name << " = " << v;
      }
    }
    m[s.section][s.key] = s.hi + 1.0;
    EXPECT_THAT(errorOf(m), HasSubstr(name + " must be a number in")) << name;
    m[s.section][s.key] = s.lo - 1.0;
    EXPECT_THAT(errorOf(m), HasSubstr(name)) << name;
  }
  EXPECT_THAT(errorOf({{"pool", {{"sampels", 3}}}}), HasSubstr("method.pool.sampels"));
  EXPECT_THAT(errorOf({{"selection", {{"n_per_pose", 2.5}}}}), HasSubstr("whole number"));
  EXPECT_THAT(errorOf({{"poses", {{"from_small_regions", false}, {"from_supervoxels", false}}}}),
              HasSubstr("no tactile pose"));
  EXPECT_THAT(
      errorOf({{"posses", nlohmann::json::object()}}),
      HasSubstr("method.posses is not a section (known: saliency, poses, pool, selection, probe)"));
}

TEST(MethodParamsDescription, ReadsTheTactilePoseKeys) {
  const MethodParams p = methodParamsFromJson(nlohmann::json::parse(
      R"({"poses": {"min_radius_m": 0.02, "max_radius_m": 0.03, "from_small_regions": false}})"));
  EXPECT_DOUBLE_EQ(p.poses.min_radius, 0.02);
  EXPECT_DOUBLE_EQ(p.poses.max_radius, 0.03);
  EXPECT_FALSE(p.poses.from_small_regions);
  EXPECT_TRUE(p.poses.from_supervoxels);
}

TEST(MethodParamsDescription, ReadsTheStudyKeysIntoTheFields) {
  const MethodParams p = methodParamsFromJson(nlohmann::json::parse(
      R"({"saliency": {"normal_k": 40, "supervoxel_resolution_m": 0.006, "color_weight": 0.3},
          "pool": {"samples": 300, "min_grasps": 7, "max_grasps": 9, "reachability": false},
          "selection": {"n_per_pose": 2, "radius_m": 0.02}})"));
  EXPECT_EQ(p.saliency.normals.k, 40);
  EXPECT_DOUBLE_EQ(p.saliency.supervoxels.voxel_resolution, 0.006);
  EXPECT_DOUBLE_EQ(p.saliency.supervoxels.color_weight, 0.3);
  EXPECT_EQ(p.pool.samples, 300u);
  EXPECT_EQ(p.pool.min_grasps, 7u);
  EXPECT_EQ(p.pool.max_grasps, 9u);
  EXPECT_FALSE(p.reachability);
  EXPECT_EQ(p.selection.per_pose, 2);
  EXPECT_DOUBLE_EQ(p.selection.radius_override, 0.02);
}

// The saliency summary's "params" keys are a stable output (scripts read them).
TEST(MethodParamsDescription, SaliencySummaryKeepsItsKeys) {
  SaliencyParams s;
  s.normals.k = 42;
  const nlohmann::json j = saliencySummaryJson(s);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  const std::set<std::string> want = {"normal_k",
                                      "normal_radius_m",
                                      "smoothness_angle_rad",
                                      "curvature_threshold",
                                      "region_k",
                                      "min_region_points",
                                      "patch_area_m2",
                                      "voxel_resolution_m",
                                      "seed_resolution_m",
                                      "interconnection_radius_m",
                                      "interconnection_k",
                                      "supervoxel_interconnections",
                                      "sigma_m",
                                      "thinning_m"};
  EXPECT_EQ(keys, want);
  EXPECT_EQ(j.at("normal_k"), 42);
  EXPECT_TRUE(j.at("supervoxel_interconnections").is_boolean());
}

TEST(MethodParamsDescription, CommandLineTextIsCheckedWithoutWrapping) {
  const ParamSpec& seed = *findParamByFlag("--seed");
  const ParamSpec& samples = *findParamByFlag("--samples");
  const ParamSpec& radius = *findParamByFlag("--radius");
  const ParamSpec& threads = *findParamByFlag("--threads");
  EXPECT_EQ(checkParamText(seed, "18446744073709551615", true), "");
  EXPECT_THAT(checkParamText(seed, "18446744073709551616", true), HasSubstr("out of range"));
  EXPECT_THAT(checkParamText(seed, "-1", true), HasSubstr("negative"));
  EXPECT_THAT(checkParamText(seed, "abc", true), HasSubstr("is not a whole number"));
  EXPECT_THAT(checkParamText(samples, "-5", true), HasSubstr("negative"));
  EXPECT_THAT(checkParamText(samples, "99999999999999999999", true), HasSubstr("out of range"));
  EXPECT_THAT(checkParamText(samples, "5.5", true), HasSubstr("whole number"));
  EXPECT_THAT(checkParamText(samples, "0", true), HasSubstr("out of range"));
  EXPECT_EQ(checkParamText(samples, "1000000", true), "");
  EXPECT_EQ(checkParamText(threads, std::to_string(kMaxPoolThreads), true), "");
  EXPECT_THAT(checkParamText(threads, "100000", true), HasSubstr("[0, 1024]"));
  EXPECT_EQ(checkParamText(radius, "0.05", false), "");
  EXPECT_EQ(checkParamText(radius, "5e-2", false), "");
  EXPECT_THAT(checkParamText(radius, "-0.1", false), HasSubstr("out of range"));
  EXPECT_THAT(checkParamText(radius, "nan", false), HasSubstr("out of range"));
  EXPECT_THAT(checkParamText(radius, "0.05m", false), HasSubstr("is not a number"));
}

TEST(PoolParams, RefusesMoreThreadsThanTheCap) {
  PoolParams p;
  p.threads = kMaxPoolThreads + 1;
  EXPECT_THROW(p.validate(), Error);
  p.threads = kMaxPoolThreads;
  EXPECT_NO_THROW(p.validate());
}

// The pipeline gives what the stages give when called one by one.
TEST(Pipeline, EqualsTheStagesCalledByHand) {
  auto cloud = std::make_shared<Cloud>(test::shapeBox({0.04, 0.03, 0.04}, 0.002));
  for (PointT& p : *cloud) p.z += 0.02f;  // resting on z = 0
  MethodParams params;
  params.pool.samples = 100;
  params.pool.min_grasps = 0;
  params.selection.radius_override = 0.03;
  std::vector<std::string> stages;
  PipelineOptions run;
  run.progress = [&stages](const char* s) { stages.push_back(s); };
  const PipelineResult r = runTactilePipeline(cloud, params, run);
  EXPECT_EQ(stages, (std::vector<std::string>{"saliency", "tactile poses", "pool", "selection"}));

  const SaliencyMap map = computeSaliency(*cloud, params.saliency);
  const std::vector<TactilePose> poses = tactilePoses(*cloud, map, params.poses);
  const GraspPool pool = generateGraspPool(*cloud, HandGeometry{}, params.pool);
  const Selection sel = selectTactileGrasps(poses, pool, params.selection);
  ASSERT_TRUE(r.saliency && r.pool && r.selection);
  EXPECT_EQ(r.saliency->labels, map.labels);
  ASSERT_EQ(r.tactile_poses.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_TRUE(r.tactile_poses[i].frame.isApprox(poses[i].frame, 0.0));
  }
  ASSERT_EQ(r.pool->grasps.size(), pool.grasps.size());
  EXPECT_EQ(r.selection->graspIds(), sel.graspIds());
  EXPECT_GT(r.timings.total, 0.0);

  // Given inputs replace their stages; no pose means no selection, with the reason.
  PipelineOptions given;
  given.given_pool = &pool;
  const std::vector<TactilePose> none;
  given.tactile_poses = &none;
  const PipelineResult g = runTactilePipeline(cloud, params, given);
  EXPECT_FALSE(g.saliency);
  EXPECT_FALSE(g.selection);
  EXPECT_EQ(g.selection_note, "no tactile pose on this cloud");

  MethodParams bad = params;
  bad.pool.samples = 0;
  try {
    runTactilePipeline(cloud, bad, run);
    ADD_FAILURE() << "samples = 0 was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("method.pool.samples"));
  }
}

class FileFormats : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  palpate::testing::TempDir tmp_{"palpate-file-formats"};
  std::filesystem::path dir_ = tmp_.fsPath();
};

TEST_F(FileFormats, TactilePosesRoundTrip) {
  std::vector<TactilePose> poses(2);
  poses[0].id = 0;
  poses[0].origin = TactileOrigin::kRegion;
  poses[0].source_label = 4;
  poses[0].radius = 0.02;
  poses[0].frame.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  poses[1].id = 1;
  poses[1].frame.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  saveTactilePoses(path("poses.json"), poses);
  const auto back = loadTactilePoses(path("poses.json"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].origin, TactileOrigin::kRegion);
  EXPECT_EQ(back[0].source_label, 4);
  EXPECT_DOUBLE_EQ(back[0].radius, 0.02);
  EXPECT_TRUE(back[0].frame.translation().isApprox(poses[0].frame.translation()));
  EXPECT_TRUE(back[1].frame.linear().isApprox(poses[1].frame.linear(), 1e-12));
  writeJsonFile(path("bad.json"), {{"poses", {{{"id", 0}, {"position", {0, 0}}}}}});
  EXPECT_THROW(loadTactilePoses(path("bad.json")), Error);
}

TEST_F(FileFormats, SelectionIdsAndGraspSets) {
  GraspPool pool;
  for (int i = 0; i < 3; ++i) {
    Grasp g;
    g.id = 10 + i;
    g.width = 0.04;
    g.frame.translation() = Eigen::Vector3d(0.01 * i, 0, 0.05);
    pool.grasps.push_back(g);
  }
  saveGraspPool(path("pool.json"), pool);
  writeJsonFile(path("ids.json"), {{"grasp_ids", {12, 10}}});
  EXPECT_EQ(loadSelectionIds(path("ids.json")), (std::vector<int>{12, 10}));
  const auto set = loadGraspSet(path("ids.json"), path("pool.json"), "human grasp");
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(set[0].id, 12);
  EXPECT_NEAR(set[0].frame.translation().x(), 0.02, 1e-15);
  try {
    loadGraspSet(path("ids.json"), "", "human grasp");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--pool"));
  }
}

TEST(GraspIdList, ParsesListsAndSaysWhenOneIsEmpty) {
  EXPECT_EQ(parseGraspIdList("3,7, 12", "--ids"), (std::vector<int>{3, 7, 12}));
  EXPECT_EQ(parseGraspIdList("-1", "--ids"), (std::vector<int>{-1}));
  for (const char* empty : {",,,", "", " , "}) {
    try {
      parseGraspIdList(empty, "--ids");
      ADD_FAILURE() << "'" << empty << "' was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("lists no grasp id"));
    }
  }
  EXPECT_THROW(parseGraspIdList("3,x", "--ids"), Error);
  EXPECT_THROW(parseGraspIdList("3.5", "--ids"), Error);
  EXPECT_THROW(parseGraspIdList("99999999999", "--ids"), Error);
}

TEST(CsvField, QuotesWhatWouldBreakARow) {
  EXPECT_EQ(csvField("plain"), "plain");
  EXPECT_EQ(csvField("a,b"), "\"a,b\"");
  EXPECT_EQ(csvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csvField("line\nbreak"), "\"line\nbreak\"");
  // Other control characters are escaped (docs/robustness.md S7), so no raw CR reaches a file.
  EXPECT_EQ(csvField("carriage\rreturn"), "carriage\\u000dreturn");
}

}  // namespace
}  // namespace palpate

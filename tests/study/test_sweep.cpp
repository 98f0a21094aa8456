// Parameter sweeps (palpate/study/sweep.h, docs/architecture.md "Sweeps"): the plan of
// combinations, stores and shards; the analysis section; an analysis key recomputed from the
// stored probes without probing (counted), equal to what a study run with that setting gives.

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/file_formats.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/sweep.h"
#include "palpate/study/sweep_report.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;

SweepSpec specOf(const std::vector<std::string>& vary, bool one_at_a_time = false) {
  SweepSpec s;
  s.one_at_a_time = one_at_a_time;
  for (const auto& v : vary) s.keys.push_back(parseSweepKey(v));
  return s;
}

std::vector<std::string> namesOf(const SweepPlan& plan) {
  std::vector<std::string> out;
  for (const auto& c : plan.combinations) out.push_back(c.name);
  return out;
}

TEST(Sweep, FactorialPlanNamesEachCombinationAndSharesStoresAcrossAnalysisKeys) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "s.yaml", testing::smallStudyYaml()));
  const SweepPlan plan =
      planSweep(def, specOf({"method.probe.squeeze_force_n=20,40", "analysis.glcm.levels=8,16"}));
  EXPECT_EQ(namesOf(plan), (std::vector<std::string>{"probe.squeeze_force_n=20__glcm.levels=8",
                                                     "probe.squeeze_force_n=20__glcm.levels=16",
                                                     "probe.squeeze_force_n=40__glcm.levels=8",
                                                     "probe.squeeze_force_n=40__glcm.levels=16"}));
  // Two stores: the analysis key is recomputed from the probes of its method combination.
  EXPECT_EQ(plan.stores,
            (std::vector<std::string>{"probe.squeeze_force_n=20", "probe.squeeze_force_n=40"}));
  EXPECT_EQ(plan.combinations[1].store, "probe.squeeze_force_n=20");
  // The study's values (20 N, 8 levels: not written in the file, so the defaults) are marked.
  EXPECT_TRUE(plan.combinations[0].is_default);
  EXPECT_FALSE(plan.combinations[1].is_default);
  EXPECT_EQ(plan.defaults[0].second, 20.0);
  EXPECT_EQ(plan.defaults[1].second, 8);
  // A combination's definition holds its values; its store's holds only the method keys.
  const StudyDefinition full = combinationDefinition(def, plan.combinations[3], false);
  EXPECT_EQ(full.method["probe"]["squeeze_force_n"], 40);
  EXPECT_EQ(analysisSettingsFromJson(full.analysis).glcm.levels, 16);
  const StudyDefinition store = combinationDefinition(def, plan.combinations[3], true);
  EXPECT_EQ(analysisSettingsFromJson(store.analysis).glcm.levels, 8);
  EXPECT_EQ(store.objects.size(), def.objects.size());
  EXPECT_EQ(store.objects[0].mesh, def.objects[0].mesh);  // paths still beside the original
  // The plan survives sweep.json.
  EXPECT_EQ(sweepPlanJson(sweepPlanFromJson(sweepPlanJson(plan))), sweepPlanJson(plan));
}

TEST(Sweep, OneAtATimeVariesEachKeyAroundTheStudysValues) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "s.yaml", testing::smallStudyYaml()));
  // n_per_pose is 3 in the file: 3 is the "default" combination, not repeated.
  const SweepPlan plan = planSweep(
      def, specOf({"method.selection.n_per_pose=1,3,5", "analysis.glcm.distance=1,2"}, true));
  EXPECT_EQ(namesOf(plan), (std::vector<std::string>{"default", "selection.n_per_pose=1",
                                                     "selection.n_per_pose=5", "glcm.distance=2"}));
  EXPECT_EQ(plan.stores, (std::vector<std::string>{"default", "selection.n_per_pose=1",
                                                   "selection.n_per_pose=5"}));
  EXPECT_EQ(plan.combinations[3].store, "default");
  EXPECT_TRUE(plan.combinations[0].is_default);
}

TEST(Sweep, ShardsTakeEveryNthStoreAndCoverEachOnce) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "s.yaml", testing::smallStudyYaml()));
  const SweepPlan plan =
      planSweep(def, specOf({"method.pool.samples=100,200,300", "method.selection.n_per_pose=1,2",
                             "analysis.glcm.levels=8,16"}));
  ASSERT_EQ(plan.stores.size(), 6u);
  std::multiset<std::string> seen;
  for (int i = 1; i <= 4; ++i) {
    for (const auto& s : shardStores(plan, parseSweepShard(std::to_string(i) + "/4"))) {
      seen.insert(s);
    }
  }
  EXPECT_EQ(seen, std::multiset<std::string>(plan.stores.begin(), plan.stores.end()));
  EXPECT_EQ(shardStores(plan, parseSweepShard("2/4")),
            (std::vector<std::string>{plan.stores[1], plan.stores[5]}));
  EXPECT_TRUE(shardStores(plan, parseSweepShard("4/8")).size() <= 1u);
  for (const char* bad : {"0/2", "3/2", "1", "a/b", "1/0", "-1/2", "1/2x"}) {
    EXPECT_THAT(testing::errorOf([&] { parseSweepShard(bad); }), HasSubstr("--shard")) << bad;
  }
}

TEST(Sweep, BadKeysAndValuesAreRefusedBeforeAnythingRuns) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "s.yaml", testing::smallStudyYaml()));
  auto planError = [&](const std::vector<std::string>& vary) {
    return testing::errorOf([&] { planSweep(def, specOf(vary)); });
  };
  // The Hand-E's force register starts at 20 N: 5 N is out of the parameter's range.
  EXPECT_THAT(planError({"method.probe.squeeze_force_n=5,20"}),
              HasSubstr("method.probe.squeeze_force_n"));
  EXPECT_THAT(planError({"method.probe.no_such_key=1,2"}), HasSubstr("method.probe.no_such_key"));
  EXPECT_THAT(planError({"analysis.glcm.angle_deg=0,30"}), HasSubstr("analysis.glcm.angle_deg"));
  EXPECT_THAT(planError({"analysis.glcm.colour=1,2"}), HasSubstr("analysis"));
  EXPECT_THAT(planError({"method.selection.n_per_pose=1,2", "method.selection.n_per_pose=3"}),
              HasSubstr("given twice"));
  EXPECT_THAT(testing::errorOf([] { parseSweepKey("method.probe.squeeze_force_n"); }),
              HasSubstr("KEY=V1,V2"));
  EXPECT_THAT(testing::errorOf([] { parseSweepKey("seed=1,2"); }),
              HasSubstr("method.<section>.<key>"));
  EXPECT_THAT(testing::errorOf([] { parseSweepKey("analysis.glcm.levels=8,,16"); }),
              HasSubstr("empty"));
  EXPECT_THAT(testing::errorOf([] { parseSweepKey("analysis.glcm.levels=8,../x"); }),
              HasSubstr("folder"));
  EXPECT_THAT(testing::errorOf([] { parseSweepKey("analysis.glcm.levels=8,8"); }),
              HasSubstr("twice"));
}

TEST(AnalysisSection, DefaultsAreCoresAndEveryKeyIsChecked) {
  const AnalysisSettings d = analysisSettingsFromJson(nlohmann::json::object());
  const GlcmParams g;
  const TactileDescriptorParams t;
  EXPECT_EQ(d.glcm.levels, g.levels);
  EXPECT_EQ(d.glcm.dx, g.dx);
  EXPECT_EQ(d.glcm.dy, g.dy);
  EXPECT_EQ(d.glcm.symmetric, g.symmetric);
  EXPECT_EQ(d.descriptor.grid_x, t.grid_x);
  EXPECT_EQ(d.descriptor.viewpoint_height, t.viewpoint_height);
  EXPECT_EQ(d.descriptor.min_contact_points, t.min_contact_points);
  const AnalysisSettings s =
      analysisSettingsFromJson({{"glcm", {{"levels", 16}, {"distance", 2}, {"angle_deg", 90}}},
                                {"descriptor", {{"grid_x", 10}}}});
  EXPECT_EQ(s.glcm.levels, 16);
  EXPECT_EQ(s.glcm.dx, 0);
  EXPECT_EQ(s.glcm.dy, -2);
  EXPECT_EQ(s.descriptor.grid_x, 10);
  EXPECT_EQ(analysisSettingsFromJson({{"glcm", {{"angle_deg", 45}}}}).glcm.dy, -1);
  EXPECT_EQ(analysisSettingsFromJson({{"glcm", {{"angle_deg", 135}}}}).glcm.dx, -1);
  auto err = [](const nlohmann::json& j) {
    return testing::errorOf([&] { analysisSettingsFromJson(j); });
  };
  EXPECT_THAT(err({{"glcm", {{"levels", 1}}}}), HasSubstr("analysis.glcm.levels"));
  EXPECT_THAT(err({{"glcm", {{"levels", 8.5}}}}), HasSubstr("whole number"));
  EXPECT_THAT(err({{"glcm", {{"distance", 10}}}}), HasSubstr("analysis.glcm.distance"));
  EXPECT_THAT(err({{"glcm", {{"angle_deg", 60}}}}), HasSubstr("0, 45, 90 or 135"));
  EXPECT_THAT(err({{"glcm", {{"levles", 8}}}}), HasSubstr("unknown key"));
  EXPECT_THAT(err({{"texture", 1}}), HasSubstr("unknown key"));
  EXPECT_THAT(err({{"descriptor", {{"viewpoint_height_m", -1}}}}),
              HasSubstr("analysis.descriptor.viewpoint_height_m"));
}

TEST(AnalysisSection, AStudyFileNamesTheBadKeyWithItsLine) {
  TempDir dir;
  const std::string yaml = testing::writeFile(
      dir / "s.yaml", testing::smallStudyYaml(1, "analysis:\n  glcm: {levels: 300}\n"));
  const std::string e = testing::errorOf([&] { loadStudyDefinition(yaml); });
  EXPECT_THAT(e, HasSubstr("analysis.glcm.levels"));
  EXPECT_THAT(e, HasSubstr("s.yaml:"));
  const StudyDefinition ok = loadStudyDefinition(testing::writeFile(
      dir / "ok.yaml", testing::smallStudyYaml(1, "analysis:\n  glcm: {levels: 16}\n")));
  EXPECT_EQ(analysisSettingsFromJson(ok.analysis).glcm.levels, 16);
}

// Counts every probe() a backend is asked for (the oracle's probes of the pool included).
class CountingBackend final : public TrialBackend {
 public:
  CountingBackend(std::unique_ptr<TrialBackend> inner, std::atomic<int>& probes)
      : inner_(std::move(inner)), probes_(probes) {}
  std::string name() const override { return inner_->name(); }
  CaptureResult capture(const CaptureRequest& r) override { return inner_->capture(r); }
  GraspPool computePool(const CaptureResult& c, std::uint64_t seed) override {
    return inner_->computePool(c, seed);
  }
  AlgorithmSelection selectAlgorithm(const CaptureResult& c, const GraspPool& p) override {
    return inner_->selectAlgorithm(c, p);
  }
  ProbeResult probe(const CaptureResult& c, const Grasp& g, std::uint64_t seed) override {
    ++probes_;
    return inner_->probe(c, g, seed);
  }
  std::vector<MatchMetrics> compare(const std::vector<Grasp>& a, const std::vector<ProbeResult>& b,
                                    const std::vector<Grasp>& c,
                                    const std::vector<ProbeResult>& d) override {
    return inner_->compare(a, b, c, d);
  }

 private:
  std::unique_ptr<TrialBackend> inner_;
  std::atomic<int>& probes_;
};

std::string oracleStudyYaml(const std::string& extra = "") {
  return "palpate_study: 1\ntitle: Sweep oracle test\nseed: 5\nbackend: sim\ntrials_per_object: 1\n"
         "conditions: [algorithm, random, top_ranked]\nmethod:\n  pool: {samples: 150}\n"
         "objects:\n  - {name: mug, abbreviation: mug, mesh: " +
         testing::ycb("025_mug.ply") + "}\nparticipants:\n  - id: P01\n" + extra;
}

std::int64_t count(const SessionStore& store, const std::string& table) {
  return std::get<std::int64_t>(
      testing::sql(store, "SELECT COUNT(*) FROM " + table).rows.at(0).at(0));
}

// On the simulator with the oracle: two GLCM levels cost the probes of one run, the study's own
// setting gives exactly the figures the study's report computes from its stored metrics, and
// the other equals a study run with that setting written in its file from the start.
TEST(SweepSim, AnAnalysisKeyIsRecomputedFromTheStoredProbesWithoutProbing) {
  TempDir dir;
  registerSimulationBackends();
  const std::string yaml = testing::writeFile(dir / "study.yaml", oracleStudyYaml());
  const StudyDefinition def = loadStudyDefinition(yaml);
  const SweepPlan plan = planSweep(def, specOf({"analysis.glcm.levels=8,16"}));
  ASSERT_EQ(plan.stores.size(), 1u);
  prepareSweepFolder(dir / "sweep", plan);
  std::atomic<int> probes{0};
  SweepRunOptions ro;
  ro.participant = "scripted:oracle";
  ro.make_backend = [&](const std::string& name, const StudyDefinition& d) {
    return std::make_unique<CountingBackend>(makeTrialBackend(name, d), probes);
  };
  const SweepRunSummary s = runSweepShard(def, plan, dir / "sweep", {}, ro);
  EXPECT_EQ(s.stores_finished, 1u);
  EXPECT_EQ(s.results_written, 2u);
  StoreOptions so;
  so.read_only = true;
  const SessionStore store(sweepStoreDir(dir / "sweep", "default"), so);
  // Every probe() went into the one store, once: the 16-level combination asked for none.
  EXPECT_EQ(probes.load(), count(store, "probes") + count(store, "oracle_probes"));
  EXPECT_GT(probes.load(), 0);

  const nlohmann::json r8 = readJsonFile(sweepResultsPath(dir / "sweep", "glcm.levels=8"), "results");
  const nlohmann::json r16 = readJsonFile(sweepResultsPath(dir / "sweep", "glcm.levels=16"), "results");
  // The study's own setting: the figures of the study's report, from its stored metric rows.
  AnalysisOptions ao;
  ao.include_scripted = true;
  ao.include_pilot = true;
  const InformativenessReport info = loadInformativeness(store, ao);
  ASSERT_EQ(info.conditions.size(), 3u);
  for (const auto& c : info.conditions) {
    const nlohmann::json& n = r8["conditions"][c.condition]["normalized"];
    EXPECT_EQ(n["mean"].get<double>(), c.mean) << c.condition;
    EXPECT_EQ(n["lower"].get<double>(), c.interval.lower) << c.condition;
    EXPECT_EQ(r8["conditions"][c.condition]["mean_entropy_bits"].get<double>(), c.mean_entropy)
        << c.condition;
  }
  EXPECT_NE(r8["conditions"], r16["conditions"]);  // 16 levels measure other entropies
  EXPECT_EQ(r16["analysis"]["glcm"]["levels"], 16);

  // A study run with 16 levels from the start probes everything again and gets the same figures.
  const std::string yaml16 = testing::writeFile(
      dir / "study16.yaml", oracleStudyYaml("analysis:\n  glcm: {levels: 16}\n"));
  const StudyDefinition def16 = loadStudyDefinition(yaml16);
  const SweepPlan plan16 = planSweep(def16, specOf({"analysis.glcm.levels=16"}));
  prepareSweepFolder(dir / "run16", plan16);
  runSweepShard(def16, plan16, dir / "run16", {}, ro);
  nlohmann::json direct = readJsonFile(sweepResultsPath(dir / "run16", "glcm.levels=16"), "results");
  nlohmann::json recomputed = r16;
  direct.erase("combination");
  recomputed.erase("combination");
  EXPECT_EQ(direct.dump(2), recomputed.dump(2));
  const SessionStore store16(sweepStoreDir(dir / "run16", "default"), so);
  // Same probes, yet the oracle ranked them with 16 levels: its picks are the recomputed ones.
  EXPECT_EQ(count(store16, "oracle_probes"), count(store, "oracle_probes"));
}

}  // namespace
}  // namespace palpate::study

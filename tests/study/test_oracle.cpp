// The informativeness oracle (scripted:oracle) and the normalized informativeness of the report
// (docs/tactile_model.md "Oracle").

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/export.h"
#include "palpate/study/informativeness.h"
#include "palpate/study/oracle_participant.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/trial_probes.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

OracleProbe probe(int id, double entropy, double area, bool ok = true) {
  OracleProbe p;
  p.grasp_id = id;
  p.ok = ok;
  p.entropy_bits = ok ? entropy : std::nan("");
  p.contact_area_m2 = area;
  if (!ok) p.fault = "arm: aborted";
  return p;
}

TEST(Oracle, RanksAHandBuiltPoolByEntropyThenContactArea) {
  const std::vector<OracleProbe> pool = {
      probe(0, 0.50, 1e-4),        probe(1, 1.20, 2e-4), probe(2, 1.20, 3e-4),
      probe(3, 2.00, 1e-4, false),  // faulted: never ranked, whatever it would have been
      probe(4, 0.90, 5e-4),        probe(5, 1.20, 3e-4), probe(6, 0.0, 0.0)};
  EXPECT_EQ(rankByInformativeness(pool), (std::vector<int>{2, 5, 1, 4, 0, 6}));
  EXPECT_TRUE(rankByInformativeness({}).empty());
}

TEST(Oracle, FiguresOfAProbeAreTheEntropyOfBothPadsAndTheContactArea) {
  ProbeResult r;
  r.grasp_id = 9;
  // Pad 0 flat: one GLCM cell, 0 bits. Pad 1 two halves at different levels: a transition
  // column, so above 0 bits.
  r.pads[0].pressure_kpa = Eigen::MatrixXd::Constant(10, 18, 10.0);
  r.pads[1].pressure_kpa = Eigen::MatrixXd::Zero(10, 18);
  r.pads[1].pressure_kpa.rightCols(9).setConstant(20.0);
  r.pads[0].contact_points.resize(180);
  r.pads[1].contact_points.resize(90);
  const OracleProbe o = oracleFigures(r, 1e-5);
  EXPECT_EQ(o.grasp_id, 9);
  EXPECT_DOUBLE_EQ(o.pad_entropy_bits[0], 0.0);
  EXPECT_GT(o.pad_entropy_bits[1], 0.0);
  EXPECT_DOUBLE_EQ(o.entropy_bits, 0.5 * o.pad_entropy_bits[1]);
  EXPECT_EQ(o.contact_taxels[0], 180);
  EXPECT_NEAR(o.contact_area_m2, 270 * 1e-5, 1e-12);
  r.ok = false;
  r.fault = "gripper: timeout";
  const OracleProbe f = oracleFigures(r, 1e-5);
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.entropy_bits));
}

TEST(Informativeness, NormalizedScoreOnSyntheticTrialsHasTheKnownAnswer) {
  EXPECT_DOUBLE_EQ(normalizedInformativeness(0.5, 0.2, 0.8), 0.5);
  EXPECT_DOUBLE_EQ(normalizedInformativeness(0.2, 0.2, 0.8), 0.0);
  EXPECT_DOUBLE_EQ(normalizedInformativeness(0.8, 0.2, 0.8), 1.0);
  EXPECT_DOUBLE_EQ(normalizedInformativeness(0.0, 0.2, 0.8), -1.0 / 3.0);
  EXPECT_TRUE(std::isnan(normalizedInformativeness(0.5, 0.7, 0.7)));  // nothing to tell apart
  EXPECT_TRUE(std::isnan(normalizedInformativeness(std::nan(""), 0.2, 0.8)));

  // Six trials t = 0..5: chance 1 + t/10, oracle = chance + 1; the algorithm a quarter of the
  // way up, the random control t/100 above chance, the top-ranked control at the oracle in
  // three trials and at chance in the other three.
  std::vector<InformativenessTrial> trials;
  for (int t = 0; t < 6; ++t) {
    InformativenessTrial it;
    it.object = "o" + std::to_string(t);
    it.chance = 1.0 + 0.1 * t;
    it.oracle = it.chance + 1.0;
    it.condition_entropy["algorithm"] = it.chance + 0.25;
    it.condition_entropy["random"] = it.chance + 0.01 * t;  // distinct gaps to the oracle
    it.condition_entropy["top_ranked"] = t < 3 ? it.oracle : it.chance;
    trials.push_back(it);
  }
  const InformativenessReport rep =
      summarizeInformativeness(trials, {"algorithm", "random", "top_ranked"}, 3);
  ASSERT_EQ(rep.conditions.size(), 3u);
  EXPECT_NEAR(rep.conditions[0].mean, 0.25, 1e-12);
  EXPECT_NEAR(rep.conditions[0].interval.lower, 0.25, 1e-12);  // no spread over trials
  EXPECT_NEAR(rep.conditions[0].interval.upper, 0.25, 1e-12);
  EXPECT_NEAR(rep.conditions[1].mean, 0.025, 1e-12);  // mean of t / 100
  EXPECT_NEAR(rep.conditions[2].mean, 0.5, 1e-12);
  EXPECT_LT(rep.conditions[2].interval.lower, 0.5);
  EXPECT_GT(rep.conditions[2].interval.upper, 0.5);
  EXPECT_GE(rep.conditions[2].interval.lower, 0.0);
  EXPECT_LE(rep.conditions[2].interval.upper, 1.0);
  EXPECT_EQ(rep.conditions[0].trials, 6u);
  // Positive control: the oracle beats random in all 6 trials (distinct gaps, no ties): exact
  // two-sided p = 2 / 2^6, V = 1 + ... + 6.
  EXPECT_EQ(rep.control.trials, 6u);
  EXPECT_NEAR(rep.control.test.p_value, 2.0 / 64.0, 1e-12);
  EXPECT_DOUBLE_EQ(rep.control.test.v_plus, 21.0);
}

TEST(Oracle, NeedsTheSimulatorAndTheStore) {
  EXPECT_THAT(
      [] {
        try {
          makeScriptedSubject("scripted:oracle", "P01");
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string("no error");
      }(),
      HasSubstr("--backend sim"));
}

// A small study on the simulator with the oracle in the subject's place: it probes the whole
// pool first (its own records), picks the n_a most informative, and the report places the
// conditions between chance and the oracle.
TEST(Oracle, SmallStudyOnTheSimulator) {
  TempDir dir;
  const std::string yaml = testing::writeFile(
      dir / "study.yaml",
      "palpate_study: 1\ntitle: Oracle test\nseed: 5\nbackend: sim\ntrials_per_object: 1\n"
      "conditions: [algorithm, random, top_ranked]\nobjects:\n"
      "  - {name: mug, abbreviation: mug, mesh: " +
          testing::ycb("025_mug.ply") + "}\nparticipants:\n  - id: P01\n");
  SessionStore::create(dir / "store", loadStudyDefinition(yaml));
  SessionStore store(dir / "store");
  registerSimulationBackends();
  auto backend = makeTrialBackend("sim", store.definition());
  ProtocolEngine engine(store, *backend);
  const ScriptedContext context{&store, backend.get()};
  const RunSummary s = runStudy(engine, [&](const ParticipantRow& p) {
    return makeScriptedSubject("scripted:oracle", p.code, context);
  });
  ASSERT_EQ(s.trials_remaining, 0u);
  const TrialRow t = store.trials().at(0);
  ASSERT_EQ(t.status, TrialStatus::kDone) << t.skip_reason;
  EXPECT_EQ(t.subject_kind, "scripted");
  EXPECT_EQ(t.subject_source, "oracle");

  const GraspPool pool = store.pool(*store.currentPoolId(t.id));
  const std::vector<OracleProbe> oracle = store.oracleProbes(t.id);
  ASSERT_EQ(oracle.size(), pool.grasps.size());  // every pool grasp, once
  // Its probes are its own: the conditions' probes cover only the executed sets.
  std::set<int> executed;
  for (const auto& sel : store.selections(t.id))
    executed.insert(sel.grasp_ids.begin(), sel.grasp_ids.end());
  EXPECT_EQ(store.probes(t.id).size(), executed.size());
  EXPECT_LT(executed.size(), oracle.size());
  // The operator's view of the trial lists the executed probes only, the oracle's apart.
  const TrialProbes listed = loadTrialProbes(store, t.id);
  EXPECT_EQ(listed.probes, executed.size());
  EXPECT_EQ(listed.oracle_probes, oracle.size());
  ASSERT_FALSE(listed.groups.empty());
  EXPECT_EQ(listed.groups[0].label, "Participant (scripted: oracle)");

  // It picked the n_a most informative grasps.
  std::vector<int> human;
  for (const auto& sel : store.selections(t.id)) {
    if (sel.condition == "human") human = sel.grasp_ids;
  }
  ASSERT_EQ(static_cast<int>(human.size()), t.n_a);
  const std::vector<int> ranked = rankByInformativeness(oracle);
  EXPECT_EQ(human, std::vector<int>(ranked.begin(), ranked.begin() + t.n_a));
  // The same seeds: the oracle's probe of a grasp is that grasp's executed probe.
  for (const ProbeResult& p : store.probes(t.id)) {
    for (const OracleProbe& o : oracle) {
      if (o.grasp_id != p.grasp_id) continue;
      EXPECT_EQ(o.ok, p.ok) << "grasp " << p.grasp_id;
      if (o.ok) {
        EXPECT_DOUBLE_EQ(o.entropy_bits, oracleFigures(p, 1.0).entropy_bits);
      }
    }
  }

  AnalysisOptions ao;
  ao.include_scripted = true;
  const InformativenessReport info = loadInformativeness(store, ao);
  ASSERT_EQ(info.trials.size(), 1u);
  const InformativenessTrial& it = info.trials[0];
  EXPECT_EQ(it.pool_probes + it.pool_faults, pool.grasps.size());
  EXPECT_GT(it.oracle, it.chance);
  for (const auto& [cond, x] : it.condition_entropy) {
    EXPECT_LE(x, it.oracle + 1e-12) << cond;  // nothing beats the best n_a of the pool
    EXPECT_LE(it.normalized.at(cond), 1.0 + 1e-12) << cond;
  }
  const ReportSummary rep = writeReport(store, dir / "report", ao);
  std::ifstream in(dir / "report/report.md");
  std::stringstream md;
  md << in.rdbuf();
  EXPECT_THAT(md.str(), HasSubstr("## Informativeness relative to chance"));
  EXPECT_THAT(md.str(), HasSubstr("Participant (scripted: oracle) vs."));
  EXPECT_THAT(md.str(), ::testing::Not(HasSubstr("Human baseline")));
  EXPECT_EQ(store.integrityCheck(), "ok");
}

}  // namespace
}  // namespace palpate::study

// The operator's workflow without a GUI: next steps, the pipeline up to the subject, the scene,
// the subject's actions (redo included), execution with its probe count, stop, the executed
// probes of a trial (by condition, with the analysis' entropy, pair and cosine), and the results.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>

#include "palpate/core/error.h"
#include "palpate/core/glcm.h"
#include "palpate/study/analysis.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/operator_workflow.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// The next step from a row alone (what the GUI's panel uses on the row it read while idle).
TEST(OperatorStepOf, FollowsTheStepAndTheStatus) {
  TrialRow t;
  const std::pair<TrialStep, OperatorStep> want[] = {
      {TrialStep::kCapture, OperatorStep::kRunPipeline},
      {TrialStep::kPool, OperatorStep::kRunPipeline},
      {TrialStep::kSelect, OperatorStep::kRunPipeline},
      {TrialStep::kSubject, OperatorStep::kSubject},
      {TrialStep::kExecute, OperatorStep::kExecute},
      {TrialStep::kMetrics, OperatorStep::kExecute},
      {TrialStep::kDone, OperatorStep::kResults}};
  for (TrialStatus status : {TrialStatus::kPending, TrialStatus::kActive, TrialStatus::kPaused}) {
    t.status = status;
    for (const auto& [step, next] : want) {
      t.step = step;
      EXPECT_EQ(operatorStepOf(t), next) << toString(step) << " " << toString(status);
    }
  }
  // A skipped trial is skipped and a done one is done, whatever step it stood at.
  t.step = TrialStep::kExecute;
  t.status = TrialStatus::kSkipped;
  EXPECT_EQ(operatorStepOf(t), OperatorStep::kSkipped);
  t.status = TrialStatus::kDone;
  EXPECT_EQ(operatorStepOf(t), OperatorStep::kResults);
}

class Workflow : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::writeFile(dir_ / "study.yaml", testing::smallStudyYaml(1));
    SessionStore::create(dir_ / "store", loadStudyDefinition(dir_ / "study.yaml"));
    store_ = std::make_unique<SessionStore>(dir_ / "store");
    workflow_ = std::make_unique<OperatorWorkflow>(*store_, backend_);
    id_ = store_->trials()[0].id;
  }
  // Picks the first n_a grasps of the pool and confirms.
  void pickAndConfirm() {
    const OperatorScene s = workflow_->scene(id_, false);
    for (int i = 0; i < s.n_a; ++i) {
      SubjectAction a;
      a.kind = SubjectEventKind::kSelect;
      a.grasp_id = s.pool.grasps[i].id;
      workflow_->apply(id_, a);
    }
    SubjectAction confirm;
    confirm.kind = SubjectEventKind::kConfirm;
    workflow_->apply(id_, confirm);
  }
  TempDir dir_;
  FakeTrialBackend backend_;
  std::unique_ptr<SessionStore> store_;
  std::unique_ptr<OperatorWorkflow> workflow_;
  std::int64_t id_ = 0;
};

TEST_F(Workflow, StepsFromPipelineToResults) {
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kRunPipeline);
  EXPECT_THROW(workflow_->scene(id_, false), Error);  // nothing captured yet
  ASSERT_TRUE(workflow_->runToSubject(id_));
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kSubject);
  EXPECT_THROW(workflow_->checkExecutable(id_), Error);  // the subject has not confirmed

  const OperatorScene s = workflow_->scene(id_, false);
  ASSERT_TRUE(s.cloud);
  EXPECT_GT(s.cloud->size(), 0u);
  EXPECT_FALSE(s.map);
  EXPECT_GT(s.n_a, 0);
  EXPECT_EQ(static_cast<int>(s.algorithm_ids.size()), s.n_a);
  EXPECT_EQ(s.algorithm_ids, workflow_->algorithmSet(id_));
  EXPECT_TRUE(s.picks.empty());

  pickAndConfirm();
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kExecute);
  const OperatorScene after = workflow_->scene(id_, false);
  EXPECT_EQ(static_cast<int>(after.picks.size()), s.n_a);
  EXPECT_EQ(after.picks, workflow_->humanPicks(id_));

  // Every grasp of every set once: the human's and the conditions' union.
  std::set<int> all;
  for (const auto& sel : store_->selections(id_))
    all.insert(sel.grasp_ids.begin(), sel.grasp_ids.end());
  const std::vector<int> todo = workflow_->checkExecutable(id_);
  EXPECT_EQ(std::set<int>(todo.begin(), todo.end()), all);
  EXPECT_EQ(todo.size(), all.size());

  ASSERT_TRUE(workflow_->execute(id_));
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kResults);
  EXPECT_EQ(store_->probes(id_).size(), all.size());
  EXPECT_THROW(workflow_->runToSubject(id_), Error);  // past the subject step

  AnalysisOptions with_gui_subject;  // the trial's subject is the human (GUI) one
  const ConditionResults r = workflow_->results("algorithm", with_gui_subject);
  EXPECT_EQ(r.condition, "algorithm");
  EXPECT_EQ(r.objects.size(), 3u);
  EXPECT_EQ(r.trials, 2);
  EXPECT_EQ(r.records, static_cast<std::size_t>(s.n_a));  // one metric row per algorithm grasp
  EXPECT_FALSE(r.table.cells.empty());
}

TEST_F(Workflow, RedoIsStoredAsTheActionItReapplies) {
  ASSERT_TRUE(workflow_->runToSubject(id_));
  const OperatorScene s = workflow_->scene(id_, false);
  ASSERT_GE(s.pool.grasps.size(), 2u);
  const int a = s.pool.grasps[0].id, b = s.pool.grasps[1].id;
  SubjectAction act;
  act.kind = SubjectEventKind::kSelect;
  act.grasp_id = a;
  workflow_->apply(id_, act);
  act.grasp_id = b;
  workflow_->apply(id_, act);
  act.kind = SubjectEventKind::kUndo;
  workflow_->apply(id_, act);  // b unpicked
  act.kind = SubjectEventKind::kRedo;
  act.grasp_id = b;
  act.picked = true;
  workflow_->apply(id_, act);  // b picked again, stored as a select
  EXPECT_EQ(workflow_->scene(id_, false).picks, (std::vector<int>{a, b}));
  const auto events = store_->subjectEvents(id_);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events.back(), std::make_pair(SubjectEventKind::kSelect, b));
  // The store refuses to record the two kinds that are not events of their own.
  EXPECT_THROW(store_->addSubjectEvent(id_, SubjectEventKind::kRedo, b, {}), InternalError);
  EXPECT_THROW(store_->addSubjectEvent(id_, SubjectEventKind::kConfirm, -1, {}), InternalError);
  // A confirm with the wrong count is refused with the store's message.
  act.kind = SubjectEventKind::kConfirm;
  if (s.n_a != 2) {
    try {
      workflow_->apply(id_, act);
      FAIL() << "a confirm of 2 picks with n_a = " << s.n_a << " was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("n_a = " + std::to_string(s.n_a)));
    }
  }
}

TEST_F(Workflow, StoppedExecutionIsPausedAndResumesWhereItStood) {
  ASSERT_TRUE(workflow_->runToSubject(id_));
  pickAndConfirm();
  const std::size_t todo = workflow_->checkExecutable(id_).size();
  ASSERT_GT(todo, 0u);
  std::atomic<bool> stop{true};
  EXPECT_FALSE(workflow_->execute(id_, &stop));
  EXPECT_EQ(store_->trial(id_).status, TrialStatus::kPaused);
  EXPECT_EQ(workflow_->checkExecutable(id_).size(), todo);  // nothing was probed
  stop = false;
  EXPECT_TRUE(workflow_->execute(id_, &stop));
  EXPECT_EQ(store_->probes(id_).size(), todo);
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kResults);
}

TEST_F(Workflow, SceneWithLayersHasTheSaliencyOfTheCapture) {
  std::atomic<bool> stop{true};
  EXPECT_FALSE(workflow_->runToSubject(id_, &stop));  // stopped before the first step
  EXPECT_EQ(workflow_->nextStep(id_), OperatorStep::kRunPipeline);
  ASSERT_TRUE(workflow_->runToSubject(id_));
  const OperatorScene s = workflow_->scene(id_, true);
  if (!s.map) FAIL() << s.layers_note;
  EXPECT_EQ(s.map->saliency.size(), s.cloud->size());
  EXPECT_EQ(s.map->regions.labels.size(), s.cloud->size());
  EXPECT_TRUE(s.layers_note.empty());
}

// Before execution a trial has its sets but no probe; each probe executed is listed live under
// every set that has it, in the set's order, without pairs until the metrics exist.
TEST_F(Workflow, ProbesOfATrialBeforeAndDuringExecution) {
  EXPECT_THROW(workflow_->probes(987654), Error);  // no such trial
  ASSERT_TRUE(workflow_->runToSubject(id_));
  pickAndConfirm();
  TrialProbes before = workflow_->probes(id_);
  EXPECT_TRUE(before.empty());
  EXPECT_FALSE(before.metrics);
  ASSERT_EQ(before.groups.size(), 4u);  // the participant's set and three conditions
  EXPECT_EQ(before.groups[0].condition, kHumanSelection);
  EXPECT_EQ(before.groups[0].label, "Human");  // runToSubject begins it for a person
  EXPECT_EQ(before.groups[1].label, "Ours");
  EXPECT_EQ(before.groups[2].label, "Random from pool");
  EXPECT_EQ(before.groups[3].label, "Top-ranked from pool");
  for (const auto& g : before.groups) EXPECT_TRUE(g.rows.empty()) << g.condition;

  ASSERT_TRUE(workflow_->execute(id_));
  const std::vector<ProbeResult> stored = store_->probes(id_);
  ASSERT_FALSE(stored.empty());
  // Fed back in reverse order, each lands in its sets in set order.
  for (auto it = stored.rbegin(); it != stored.rend(); ++it) {
    EXPECT_GE(addExecutedProbe(before, *it), 1u) << "grasp " << it->grasp_id;
  }
  EXPECT_EQ(addExecutedProbe(before, stored.front()), addExecutedProbe(before, stored.front()));
  EXPECT_EQ(before.probes, stored.size());  // a probe added twice is one probe
  ProbeResult stranger = stored.front();
  stranger.grasp_id = -7;  // in no set
  EXPECT_EQ(addExecutedProbe(before, stranger), 0u);
  const TrialProbes after = workflow_->probes(id_);
  ASSERT_EQ(after.groups.size(), before.groups.size());
  // A live probe that arrives after the store's rows were read keeps them (with their pairs).
  TrialProbes late = after;
  for (const auto& p : stored) EXPECT_GE(addExecutedProbe(late, p), 1u);
  EXPECT_EQ(late.probes, after.probes);
  for (std::size_t g = 1; g < late.groups.size(); ++g) {
    ASSERT_EQ(late.groups[g].rows.size(), after.groups[g].rows.size());
    for (const auto& r : late.groups[g].rows) {
      EXPECT_EQ(r.pairs.size(), 1u) << late.groups[g].condition << " grasp " << r.grasp_id;
    }
  }
  for (std::size_t g = 0; g < after.groups.size(); ++g) {
    ASSERT_EQ(before.groups[g].rows.size(), after.groups[g].rows.size());
    for (std::size_t i = 0; i < after.groups[g].rows.size(); ++i) {
      const TrialProbeRow& live = before.groups[g].rows[i];
      EXPECT_EQ(live.grasp_id, after.groups[g].rows[i].grasp_id);
      EXPECT_EQ(live.conditions, after.groups[g].rows[i].conditions);
      EXPECT_TRUE(live.pairs.empty());
      if (live.probe.ok) {
        EXPECT_THAT(live.pairing_note, HasSubstr("not computed yet"));
      }
    }
  }
}

// Equal taxel by taxel, a NaN (no reading) equal to a NaN.
bool sameImage(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.array() == b.array() || (a.array().isNaN() && b.array().isNaN())).all();
}

// A small study on the simulated robot: the executed probes of its finished trial, by
// condition, against the store's probes and the analysis' metric rows.
TEST(TrialProbes, FinishedSimTrialMatchesTheStoreAndTheAnalysis) {
  TempDir dir;
  const std::string yaml = testing::writeFile(
      dir / "study.yaml",
      "palpate_study: 1\ntitle: Probe inspector test\nseed: 11\nbackend: sim\n"
      "trials_per_object: 1\nconditions: [algorithm, random, top_ranked]\nobjects:\n"
      "  - {name: mug, abbreviation: mug, mesh: " +
          testing::ycb("025_mug.ply") + "}\nparticipants:\n  - id: P01\n");
  SessionStore::create(dir / "store", loadStudyDefinition(yaml));
  SessionStore store(dir / "store");
  registerSimulationBackends();
  auto backend = makeTrialBackend("sim", store.definition());
  {
    ProtocolEngine engine(store, *backend);
    const RunSummary s = runStudy(
        engine, [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); });
    ASSERT_EQ(s.trials_remaining, 0u);
  }
  const TrialRow t = store.trials().at(0);
  ASSERT_EQ(t.status, TrialStatus::kDone) << t.skip_reason;
  const TrialProbes tp = loadTrialProbes(store, t.id);
  EXPECT_TRUE(tp.metrics);
  EXPECT_EQ(tp.oracle_probes, 0u);
  const std::vector<ProbeResult> stored = store.probes(t.id);
  EXPECT_EQ(tp.probes, stored.size());
  std::map<int, const ProbeResult*> by_id;
  for (const auto& p : stored) by_id[p.grasp_id] = &p;

  const std::vector<StoredSelection> sels = store.selections(t.id);
  ASSERT_EQ(tp.groups.size(), sels.size());
  const std::vector<std::string> order{"human", "algorithm", "random", "top_ranked"};
  const std::vector<std::string> labels{"Participant (scripted: policy)", "Ours",
                                        "Random from pool", "Top-ranked from pool"};
  std::map<int, std::vector<std::string>> sets_of;
  for (const auto& name : order) {
    for (const auto& s : sels) {
      if (s.condition != name) continue;
      for (int id : s.grasp_ids) sets_of[id].push_back(name);
    }
  }
  const std::vector<MetricRecord> metrics = loadMetricRecords(store);
  ASSERT_FALSE(metrics.empty());
  std::size_t checked_pairs = 0, human_rows_with_entropy = 0;
  for (std::size_t g = 0; g < tp.groups.size(); ++g) {
    const TrialProbeGroup& group = tp.groups[g];
    EXPECT_EQ(group.condition, order.at(g));
    EXPECT_EQ(group.label, labels.at(g));
    const auto sel = std::find_if(sels.begin(), sels.end(), [&](const StoredSelection& s) {
      return s.condition == group.condition;
    });
    ASSERT_NE(sel, sels.end());
    EXPECT_EQ(group.grasp_ids, sel->grasp_ids);
    // One row per executed grasp of the set, in the set's order: every grasp here is executed.
    std::vector<int> want;
    for (int id : sel->grasp_ids) {
      if (by_id.count(id)) want.push_back(id);
    }
    EXPECT_EQ(want.size(), sel->grasp_ids.size()) << group.condition;
    ASSERT_EQ(group.rows.size(), want.size()) << group.condition;
    for (std::size_t i = 0; i < want.size(); ++i) {
      const TrialProbeRow& row = group.rows[i];
      const ProbeResult& p = *by_id.at(want[i]);
      EXPECT_EQ(row.grasp_id, want[i]);
      EXPECT_EQ(row.conditions, sets_of[row.grasp_id]);
      EXPECT_EQ(row.probe.ok, p.ok);
      EXPECT_EQ(row.probe.fault, p.fault);
      EXPECT_EQ(row.probe.fault_step, p.fault_step);
      for (int k = 0; k < 2; ++k) {
        EXPECT_TRUE(sameImage(row.probe.pads[k].pressure_kpa, p.pads[k].pressure_kpa))
            << "grasp " << row.grasp_id << " pad " << k;
        EXPECT_EQ(row.contact_taxels[k], static_cast<int>(p.pads[k].contact_points.size()));
      }
      if (group.condition != "human") {
        // The condition's own metric row: its entropy, its nearest participant grasp, cosine.
        const auto m = std::find_if(metrics.begin(), metrics.end(), [&](const MetricRecord& r) {
          return r.condition == group.condition && r.grasp_id == row.grasp_id;
        });
        ASSERT_NE(m, metrics.end()) << group.condition << " grasp " << row.grasp_id;
        EXPECT_TRUE(row.entropy_from_metrics);
        if (std::isfinite(m->entropy_bits)) {
          EXPECT_DOUBLE_EQ(row.entropy_bits, m->entropy_bits);
          EXPECT_TRUE(row.entropy_missing_reason.empty());
        } else {
          EXPECT_TRUE(std::isnan(row.entropy_bits));
          EXPECT_EQ(row.entropy_missing_reason, m->missing_reason.empty()
                                                    ? "the analysis recorded no entropy"
                                                    : m->missing_reason);
          EXPECT_FALSE(row.entropy_missing_reason.empty());
        }
        ASSERT_EQ(row.pairs.size(), 1u);
        EXPECT_EQ(row.pairs[0].condition, "human");
        EXPECT_EQ(row.pairs[0].grasp_id, m->human_grasp_id);
        ASSERT_FALSE(sets_of[m->human_grasp_id].empty());
        EXPECT_EQ(sets_of[m->human_grasp_id].front(), "human");
        if (std::isfinite(m->cosine_similarity)) {
          EXPECT_DOUBLE_EQ(row.pairs[0].cosine_similarity, m->cosine_similarity);
        } else {
          EXPECT_TRUE(std::isnan(row.pairs[0].cosine_similarity));
          EXPECT_EQ(row.pairs[0].missing_reason, m->missing_reason.empty()
                                                     ? "the analysis recorded no cosine"
                                                     : m->missing_reason);
        }
        ++checked_pairs;
      } else {
        // A participant grasp: every condition grasp matched to it, as the metric rows say.
        std::set<std::pair<std::string, int>> want_pairs, got_pairs;
        double finite_entropy = std::nan("");
        for (const auto& m : metrics) {
          if (m.human_grasp_id != row.grasp_id) continue;
          want_pairs.insert({m.condition, m.grasp_id});
          if (std::isfinite(m.human_entropy_bits)) finite_entropy = m.human_entropy_bits;
        }
        for (const auto& pr : row.pairs) got_pairs.insert({pr.condition, pr.grasp_id});
        EXPECT_EQ(got_pairs, want_pairs) << "participant grasp " << row.grasp_id;
        if (row.pairs.empty()) {
          EXPECT_FALSE(row.pairing_note.empty());
        }
        if (std::isfinite(finite_entropy)) {
          EXPECT_DOUBLE_EQ(row.entropy_bits, finite_entropy);
          ++human_rows_with_entropy;
        } else if (row.probe.ok && !row.entropy_from_metrics) {
          // Not in any metric row: core's probe entropy, as the comparison computes it.
          EXPECT_DOUBLE_EQ(row.entropy_bits, probeEntropy(p).probe);
        }
      }
    }
  }
  // Every condition grasp has its pair, and the study's figures are not all missing.
  std::size_t condition_rows = 0;
  for (const auto& m : metrics) condition_rows += m.condition != "human";
  EXPECT_EQ(checked_pairs, condition_rows);
  EXPECT_GT(human_rows_with_entropy, 0u);
  // A grasp in two sets is one probe listed under both.
  for (const auto& [id, sets] : sets_of) {
    for (const auto& name : sets) EXPECT_NE(tp.find(name, id), nullptr) << name << " " << id;
  }
}

}  // namespace
}  // namespace palpate::study

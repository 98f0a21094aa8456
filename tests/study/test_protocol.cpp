#include <cmath>
#include <filesystem>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/study/analysis.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/fake_backend.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;

std::unique_ptr<Subject> policy(const ParticipantRow&) {
  return std::make_unique<PolicyParticipant>();
}

// Creates a store for the small study and runs it headless to the end.
std::string runSmallStudy(const TempDir& dir, int participants, const std::string& store_name) {
  const std::string yaml = dir / "study.yaml";
  if (!fs::exists(yaml)) testing::writeFile(yaml, testing::smallStudyYaml(participants));
  const std::string store_dir = dir / store_name;
  SessionStore::create(store_dir, loadStudyDefinition(yaml));
  SessionStore store(store_dir);
  const StudyDefinition def = store.definition();
  FakeTrialBackend backend(fakeBackendParams(def.backend_params));
  ProtocolEngine engine(store, backend);
  const RunSummary s = runStudy(engine, policy);
  EXPECT_FALSE(s.stopped);
  EXPECT_EQ(s.trials_remaining, 0u);
  return store_dir;
}

TEST(Protocol, HeadlessThreeObjectTwoTrialStudyCompletesWithAFullTableOne) {
  TempDir dir;
  const std::string store_dir = runSmallStudy(dir, 1, "store");
  SessionStore store(store_dir);
  for (const auto& t : store.trials()) {
    EXPECT_EQ(t.status, TrialStatus::kDone) << t.object;
    EXPECT_EQ(t.subject_kind, "scripted");
    EXPECT_GE(t.n_a, 1);
    const auto sels = store.selections(t.id);
    ASSERT_EQ(sels.size(), 4u);  // algorithm, random, top_ranked, human
    for (const auto& s : sels) {
      EXPECT_EQ(static_cast<int>(s.grasp_ids.size()), t.n_a) << s.condition;  // same n_a
    }
    // Every grasp of every set was executed once.
    std::set<int> all;
    for (const auto& s : sels) all.insert(s.grasp_ids.begin(), s.grasp_ids.end());
    EXPECT_EQ(store.probes(t.id).size(), all.size());
  }
  EXPECT_EQ(store.integrityCheck(), "ok");

  AnalysisOptions with_scripted;
  with_scripted.include_scripted = true;
  const TableOne table =
      computeTableOne(loadMetricRecords(store), loadObjectColumns(store), 2, with_scripted);
  ASSERT_EQ(table.conditions.size(), 3u);
  for (const auto& cond : table.conditions) {
    for (const char* metric :
         {"position_error_m", "orientation_error_phi", "orientation_error_geodesic_rad"}) {
      const auto row = table.row(cond, metric);
      ASSERT_EQ(row.size(), 6u) << cond << " " << metric;
      for (double v : row) {
        EXPECT_TRUE(std::isfinite(v)) << cond << " " << metric;
        EXPECT_GE(v, 0.0);
      }
    }
  }
  // Scripted data stays out of human analyses unless asked for.
  EXPECT_TRUE(computeTableOne(loadMetricRecords(store), loadObjectColumns(store), 2).cells.empty());
}

TEST(Protocol, SameSeedGivesTheSameStudyAndAnotherSeedDoesNot) {
  TempDir dir;
  const std::string a = runSmallStudy(dir, 1, "a");
  const std::string b = runSmallStudy(dir, 1, "b");
  SessionStore sa(a), sb(b);
  EXPECT_EQ(testing::comparableDump(sa), testing::comparableDump(sb));
  TempDir other;
  testing::writeFile(other / "study.yaml", [] {
    std::string y = testing::smallStudyYaml(1);
    y.replace(y.find("seed: 7"), 7, "seed: 8");
    return y;
  }());
  SessionStore sc(runSmallStudy(other, 1, "c"));
  EXPECT_NE(std::get<std::string>(testing::sql(sa,
                                               "SELECT group_concat(grasp_id) FROM "
                                               "selection_grasps")
                                      .rows[0][0]),
            std::get<std::string>(testing::sql(sc,
                                               "SELECT group_concat(grasp_id) FROM "
                                               "selection_grasps")
                                      .rows[0][0]));
}

class SubjectStep : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::writeFile(dir_ / "study.yaml", testing::smallStudyYaml(1));
    SessionStore::create(dir_ / "store", loadStudyDefinition(dir_ / "study.yaml"));
    store_ = std::make_unique<SessionStore>(dir_ / "store");
    engine_ = std::make_unique<ProtocolEngine>(*store_, backend_);
    id_ = store_->trials()[0].id;
    engine_->begin(id_, "scripted", "test");
    ASSERT_EQ(engine_->advance(id_), TrialStep::kSubject);
  }
  TempDir dir_;
  FakeTrialBackend backend_;
  std::unique_ptr<SessionStore> store_;
  std::unique_ptr<ProtocolEngine> engine_;
  std::int64_t id_ = 0;
};

TEST_F(SubjectStep, WrongNumberOfPicksIsRefusedAndWritesNothing) {
  const SubjectView v = engine_->subjectView(id_);
  ASSERT_GE(v.n_a, 2);
  engine_->select(id_, v.pool->grasps[0].id);
  const std::string before = testing::comparableDump(*store_);
  try {
    engine_->confirm(id_);
    FAIL() << "confirming 1 pick of n_a = " << v.n_a << " was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("confirmed 1 grasp(s) but must pick exactly n_a = " +
                                    std::to_string(v.n_a)));
    EXPECT_THAT(e.what(), HasSubstr("Nothing was written"));
  }
  EXPECT_EQ(testing::comparableDump(*store_), before);
  EXPECT_EQ(store_->trial(id_).step, TrialStep::kSubject);
  // Too many is refused as well.
  for (int k = 1; k <= v.n_a; ++k) engine_->select(id_, v.pool->grasps[k].id);
  const std::string before2 = testing::comparableDump(*store_);
  EXPECT_THROW(engine_->confirm(id_), Error);
  EXPECT_EQ(testing::comparableDump(*store_), before2);
  // A grasp outside the pool cannot be picked at all.
  EXPECT_THROW(engine_->select(id_, 999999), Error);
  // Exactly n_a is accepted.
  engine_->deselect(id_, v.pool->grasps[0].id);
  engine_->confirm(id_);
  EXPECT_EQ(store_->trial(id_).step, TrialStep::kExecute);
}

TEST_F(SubjectStep, SubjectIsToldOnlyNa) {
  const auto ev = testing::sql(
      *store_, "SELECT payload_json FROM events WHERE kind = 'selection_start' AND trial_id = " +
                   std::to_string(id_));
  ASSERT_EQ(ev.rows.size(), 1u);
  const auto payload = nlohmann::json::parse(std::get<std::string>(ev.rows[0][0]));
  EXPECT_EQ(payload.size(), 1u);
  EXPECT_EQ(payload["n_a"], store_->trial(id_).n_a);
}

TEST_F(SubjectStep, SelectionInProgressComesBackWithItsPicks) {
  const SubjectView v = engine_->subjectView(id_);
  const int a = v.pool->grasps[3].id, b = v.pool->grasps[7].id, c = v.pool->grasps[9].id;
  engine_->viewChange(id_, Pose::Identity());
  engine_->select(id_, a);
  engine_->select(id_, b);
  engine_->select(id_, c);
  engine_->undo(id_);
  // The process goes away here: a new store and engine on the same files.
  engine_.reset();
  store_.reset();
  SessionStore store(dir_ / "store");
  ProtocolEngine engine(store, backend_);
  const auto next = engine.nextTrial();
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(next->id, id_);
  EXPECT_EQ(next->step, TrialStep::kSubject);
  const SubjectView again = engine.subjectView(id_);
  EXPECT_EQ(again.picks, (std::vector<int>{a, b}));
  EXPECT_EQ(again.actions, 5u);
  const std::vector<EventRow> views = store.events("view_change");
  ASSERT_EQ(views.size(), 1u);
  EXPECT_EQ(views[0].trial_id, id_);
  EXPECT_TRUE(views[0].payload.contains("base_from_view")) << views[0].payload;
}

TEST(Protocol, StopPausesAndTheRunResumesWhereItStood) {
  TempDir dir;
  testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1));
  SessionStore::create(dir / "store", loadStudyDefinition(dir / "study.yaml"));
  std::string first_dump;
  {
    SessionStore store(dir / "store");
    FakeTrialBackend backend;
    ProtocolEngine engine(store, backend);
    std::atomic<bool> stop{false};
    RunOptions ro;
    ro.stop = &stop;
    ro.progress = [&](std::size_t done, std::size_t, const TrialRow&) {
      if (done == 2) stop = true;
    };
    const RunSummary s = runStudy(engine, policy, ro);
    EXPECT_TRUE(s.stopped);
    EXPECT_EQ(s.trials_done, 2u);
    const auto t = engine.nextTrial();
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(t->status, TrialStatus::kPaused);
  }
  SessionStore store(dir / "store");
  FakeTrialBackend backend;
  ProtocolEngine engine(store, backend);
  const RunSummary s = runStudy(engine, policy);
  EXPECT_EQ(s.trials_done, 4u);
  EXPECT_EQ(s.trials_remaining, 0u);
  const auto kinds = testing::sql(store,
                                  "SELECT kind FROM events WHERE kind IN ('pause', 'resume') "
                                  "ORDER BY id");
  ASSERT_EQ(kinds.rows.size(), 2u);
  EXPECT_EQ(std::get<std::string>(kinds.rows[0][0]), "pause");
  EXPECT_EQ(std::get<std::string>(kinds.rows[1][0]), "resume");
}

TEST(Protocol, ControlsHaveExactlyNaAndFollowTheirRules) {
  GraspPool pool;
  for (int i = 0; i < 50; ++i) {
    Grasp g;
    g.id = 100 + i;
    g.scores.score = (i * 37) % 50 * 0.1;  // a permutation of 0.0 .. 4.9
    pool.grasps.push_back(g);
  }
  const auto top = topRankedControl(pool, 4);
  ASSERT_EQ(top.size(), 4u);
  for (std::size_t k = 0; k < top.size(); ++k) {
    const auto& g = *std::find_if(pool.grasps.begin(), pool.grasps.end(),
                                  [&](const Grasp& x) { return x.id == top[k]; });
    EXPECT_NEAR(g.scores.score, 0.1 * k, 1e-12);
  }
  const auto r1 = randomControl(pool, 6, 42), r2 = randomControl(pool, 6, 42);
  EXPECT_EQ(r1, r2);
  EXPECT_EQ(std::set<int>(r1.begin(), r1.end()).size(), 6u);
  EXPECT_NE(randomControl(pool, 6, 43), r1);
  EXPECT_THROW(randomControl(pool, 51, 1), Error);
  EXPECT_THROW(topRankedControl(pool, 51), Error);
}

TEST(Protocol, PickFileParticipantPicksTheListedIdsAndAWrongCountIsAClearError) {
  TempDir dir;
  testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1));
  SessionStore::create(dir / "store", loadStudyDefinition(dir / "study.yaml"));
  SessionStore store(dir / "store");
  FakeTrialBackend backend;
  ProtocolEngine engine(store, backend);
  const TrialRow t = store.trials()[0];
  engine.begin(t.id, "scripted", "file");
  ASSERT_EQ(engine.advance(t.id), TrialStep::kSubject);
  const int n_a = store.trial(t.id).n_a;
  // One id too few for this trial.
  std::string line = t.object + " 1";
  for (int k = 0; k + 1 < n_a; ++k) line += " " + std::to_string(10 + k);
  testing::writeFile(dir / "picks.txt", "# object trial ids\n" + line + "\n");
  PickFileParticipant subject(dir / "picks.txt", "P01");
  try {
    engine.runTrial(t.id, subject);
    FAIL() << "a pick file with n_a - 1 ids was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("must pick exactly n_a"));
  }
  EXPECT_TRUE(store.selections(t.id).size() == 3u);  // no human selection was written
  line += " " + std::to_string(10 + n_a);
  testing::writeFile(dir / "picks2.txt", "P01: " + line + "\n");
  PickFileParticipant good(dir / "picks2.txt", "P01");
  EXPECT_TRUE(engine.runTrial(t.id, good));
  const auto sels = store.selections(t.id);
  ASSERT_EQ(sels.size(), 4u);
  EXPECT_EQ(sels.back().condition, "human");
  EXPECT_EQ(sels.back().grasp_ids.front(), 10);
  EXPECT_THROW(PickFileParticipant(dir / "missing.txt", "P01"), Error);
  testing::writeFile(dir / "bad.txt", "mug one 1 2 3\n");
  EXPECT_THROW(PickFileParticipant(dir / "bad.txt", "P01"), Error);
}

TEST(Protocol, MultipleParticipantsGiveAgreementRows) {
  TempDir dir;
  SessionStore store(runSmallStudy(dir, 2, "store"));
  const auto agreement = loadAgreementRecords(store);
  ASSERT_FALSE(agreement.empty());
  AnalysisOptions o;
  o.include_scripted = true;
  const auto cells = computeAgreement(agreement, o);
  EXPECT_EQ(cells.size(), 6u);  // 3 objects x 2 trials, one pair
  for (const auto& c : cells) {
    EXPECT_EQ(c.reference, "P01");
    EXPECT_EQ(c.other, "P02");
    EXPECT_TRUE(std::isfinite(c.position_error_m));
  }
}

}  // namespace
}  // namespace palpate::study

namespace palpate::study {
namespace {

// A camera that fails its first capture.
class FlakyCameraBackend : public FakeTrialBackend {
 public:
  CaptureResult capture(const CaptureRequest& r) override {
    if (failures_++ == 0) throw Error("camera: no frame within 2 s");
    return FakeTrialBackend::capture(r);
  }

 private:
  int failures_ = 0;
};

TEST(Protocol, ABackendFailureIsRecordedAsAFaultAndTheStepIsRetried) {
  TempDir dir;
  testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1));
  SessionStore::create(dir / "store", loadStudyDefinition(dir / "study.yaml"));
  SessionStore store(dir / "store");
  FlakyCameraBackend backend;
  ProtocolEngine engine(store, backend);
  const std::int64_t id = store.trials()[0].id;
  engine.begin(id, "scripted", "policy");
  EXPECT_THROW(engine.advance(id), Error);
  EXPECT_EQ(store.trial(id).step, TrialStep::kCapture);
  const std::vector<EventRow> faults = store.events("device_fault", id);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_THAT(faults[0].payload.dump(), HasSubstr("capture: camera: no frame"));
  EXPECT_EQ(engine.advance(id), TrialStep::kSubject);
}

TEST(Protocol, UnknownBackendIsAClearError) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1));
  const auto r = palpate::testing::runCli("study run " + yaml +
                                          " --backend real --participant scripted:policy");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("trial backend 'real' is not available"));
  EXPECT_THAT(r.output, HasSubstr("available: external, fake, kinova, sim"));
  const auto human = palpate::testing::runCli("study run " + yaml + " --backend fake");
  EXPECT_EQ(human.code, 2);
  EXPECT_THAT(human.output, HasSubstr("humans pick in the GUI"));
  EXPECT_FALSE(fs::exists(dir / "study.study"));  // refused before anything was created
}

}  // namespace
}  // namespace palpate::study

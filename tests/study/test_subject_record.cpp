// The subject's record beyond the picks: undo events name the grasp they revert, redo events are
// flagged, so a resumed selection gets its undo / redo history back; leaving subject mode during
// a selection is a protocol deviation with its times, in the exports and the report.

#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/study/export.h"
#include "palpate/study/protocol.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/subject_record.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using K = SubjectEventKind;

class SubjectRecord : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::writeFile(dir_ / "study.yaml", testing::smallStudyYaml(1));
    SessionStore::create(dir_ / "store", loadStudyDefinition(dir_ / "study.yaml"));
    open();
    id_ = store_->trials()[0].id;
    engine_->begin(id_, "human", "gui");
    ASSERT_EQ(engine_->advance(id_), TrialStep::kSubject);
    const SubjectView v = engine_->subjectView(id_);
    ASSERT_GE(v.pool->grasps.size(), 3u);
    a_ = v.pool->grasps[0].id;
    b_ = v.pool->grasps[1].id;
    c_ = v.pool->grasps[2].id;
  }
  // As after a kill: a new store and engine on the same files.
  void open() {
    engine_.reset();
    store_.reset();
    store_ = std::make_unique<SessionStore>(dir_ / "store");
    engine_ = std::make_unique<ProtocolEngine>(*store_, backend_);
  }
  void act(K kind, int id = -1, bool picked = false) {
    SubjectAction a;
    a.kind = kind;
    a.grasp_id = id;
    a.picked = picked;
    engine_->apply(id_, a);
  }
  TempDir dir_;
  FakeTrialBackend backend_;
  std::unique_ptr<SessionStore> store_;
  std::unique_ptr<ProtocolEngine> engine_;
  std::int64_t id_ = 0;
  int a_ = 0, b_ = 0, c_ = 0;
};

TEST_F(SubjectRecord, UndoIsStoredWithTheGraspItReverts) {
  act(K::kSelect, a_);
  act(K::kSelect, b_);
  act(K::kDeselect, a_);
  act(K::kUndo);  // a picked again
  act(K::kUndo);  // b unpicked
  const auto events = store_->subjectEvents(id_);
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[3], std::make_pair(K::kUndo, a_));
  EXPECT_EQ(events[4], std::make_pair(K::kUndo, b_));
  // Nothing left to undo: the id is absent.
  act(K::kUndo);
  act(K::kUndo);
  EXPECT_EQ(store_->subjectEvents(id_).back(), std::make_pair(K::kUndo, -1));
}

TEST_F(SubjectRecord, ResumedSelectionHasItsUndoAndRedoHistory) {
  act(K::kSelect, a_);
  act(K::kSelect, b_);
  act(K::kSelect, c_);
  act(K::kUndo);                 // c unpicked
  act(K::kUndo);                 // b unpicked
  act(K::kRedo, b_, true);       // b picked again: a redo, c still to redo
  open();
  const SubjectHistory h = subjectHistory(*store_, id_);
  EXPECT_EQ(h.picks, (std::vector<int>{a_, b_}));
  EXPECT_EQ(h.done, (std::vector<PickChange>{{a_, true}, {b_, true}}));
  EXPECT_EQ(h.undone, (std::vector<PickChange>{{c_, true}}));
  // Stored as the select it re-applies (replayPicks and the events export stay as they were).
  EXPECT_EQ(store_->subjectEvents(id_).back(), std::make_pair(K::kSelect, b_));
  EXPECT_EQ(undoTarget(*store_, id_), b_);
}

TEST(ReplaySubjectHistory, AFreshActionClearsTheRedoHistory) {
  const SubjectHistory h = replaySubjectHistory({{K::kSelect, 3},
                                                 {K::kSelect, 5},
                                                 {K::kDeselect, 3},
                                                 {K::kUndo, 3},
                                                 {K::kUndo, 5},
                                                 {K::kSelect, 7}});
  EXPECT_EQ(h.picks, (std::vector<int>{3, 7}));
  EXPECT_EQ(h.done, (std::vector<PickChange>{{3, true}, {7, true}}));
  EXPECT_TRUE(h.undone.empty());
  // Undone twice, one redone: the deselect of 3 is next; a redo flag that does not match the
  // next change counts as a fresh action.
  const SubjectHistory r = replaySubjectHistory({{K::kSelect, 3},
                                                 {K::kSelect, 5},
                                                 {K::kDeselect, 3},
                                                 {K::kUndo, 3},
                                                 {K::kUndo, 5},
                                                 {K::kSelect, 5, true}});
  EXPECT_EQ(r.picks, (std::vector<int>{3, 5}));
  EXPECT_EQ(r.undone, (std::vector<PickChange>{{3, false}}));
  const SubjectHistory m = replaySubjectHistory(
      {{K::kSelect, 3}, {K::kUndo, 3}, {K::kSelect, 9, true}});
  EXPECT_EQ(m.picks, (std::vector<int>{9}));
  EXPECT_TRUE(m.undone.empty());
  // A select of a picked grasp changes nothing, as in replayPicks.
  EXPECT_EQ(replaySubjectHistory({{K::kSelect, 3}, {K::kSelect, 3}}).done.size(), 1u);
}

TEST_F(SubjectRecord, LeavingSubjectModeIsAFlaggedDeviationWithItsTimes) {
  act(K::kSelect, a_);
  EXPECT_EQ(describeDeviations(protocolDeviations(*store_, id_)), "");
  store_->recordSubjectModeChange(id_, /*left=*/true, 1);
  store_->recordSubjectModeChange(id_, /*left=*/false, 1);
  const auto d = protocolDeviations(*store_, id_);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].trial_id, id_);
  EXPECT_EQ(d[0].picks_at_leave, 1);
  EXPECT_FALSE(d[0].left_at.empty());
  EXPECT_GE(d[0].returned_at, d[0].left_at);  // ISO 8601 UTC sorts as text
  // The picks are untouched by it.
  EXPECT_EQ(engine_->subjectView(id_).picks, (std::vector<int>{a_}));

  exportStudy(*store_, dir_ / "export");
  const CsvTable trials = readCsv(dir_ / "export/trials.csv");
  ASSERT_EQ(trials.rows.size(), 6u);  // the first row is trial id_; the others are clean
  const std::string flag = trials.rows[0][trials.column("protocol_deviation")];
  EXPECT_THAT(flag, HasSubstr("subject mode left during the selection at " + d[0].left_at));
  EXPECT_THAT(flag, HasSubstr("handed back at " + d[0].returned_at));
  for (std::size_t r = 1; r < trials.rows.size(); ++r) {
    EXPECT_EQ(trials.rows[r][trials.column("protocol_deviation")], "") << r;
  }
  // The trial's status is untouched by the pause / resume events that record it.
  EXPECT_EQ(store_->trial(id_).status, TrialStatus::kActive);
  const auto json = palpate::testing::readJsonFile(dir_ / "export/study.json");
  ASSERT_EQ(json["trials"][0]["protocol_deviations"].size(), 1u);
  EXPECT_EQ(json["trials"][0]["protocol_deviations"][0]["left_at"], d[0].left_at);

  writeReport(*store_, dir_ / "report");
  std::ifstream md(dir_ / "report/report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_THAT(text, HasSubstr("## Protocol deviations"));
  EXPECT_THAT(text, HasSubstr("| " + d[0].left_at + " | 1 | " + d[0].returned_at + " |"));
}

TEST_F(SubjectRecord, LeavingIsRecordedOnlyDuringASelection) {
  exportStudy(*store_, dir_ / "clean");
  const CsvTable trials = readCsv(dir_ / "clean/trials.csv");
  EXPECT_EQ(trials.rows[0][trials.column("protocol_deviation")], "");
  const std::string other = std::to_string(store_->trials()[1].id);
  const std::string why =
      testing::errorOf([&] { store_->recordSubjectModeChange(store_->trials()[1].id, true, 0); });
  EXPECT_THAT(why, HasSubstr("trial " + other + " is not waiting for the subject"));
  EXPECT_TRUE(protocolDeviations(*store_).empty());
}

}  // namespace
}  // namespace palpate::study

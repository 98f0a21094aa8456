#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <SQLiteCpp/SQLiteCpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/fake_backend.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::errorOf;

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Bytes of the database and its WAL: "nothing changed" means these are identical.
std::string storeBytes(const std::string& dir) {
  std::string all;
  for (const char* s : {"study.sqlite", "study.sqlite-wal"}) {
    const std::string p = dir + "/" + s;
    if (fs::exists(p)) all += fileBytes(p);
  }
  return all;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    yaml_ = testing::writeFile(dir_ / "study.yaml", testing::smallStudyYaml(2));
    store_dir_ = dir_ / "store";
    SessionStore::create(store_dir_, loadStudyDefinition(yaml_));
  }
  TempDir dir_;
  std::string yaml_, store_dir_;
};

TEST_F(StoreTest, CreatesEveryTrialPendingWithWalAndForeignKeys) {
  SessionStore store(store_dir_);
  EXPECT_EQ(store.schemaVersion(), kSchemaVersion);
  const auto trials = store.trials();
  ASSERT_EQ(trials.size(), 12u);  // 3 objects x 2 trials x 2 participants
  for (const auto& t : trials) {
    EXPECT_EQ(t.status, TrialStatus::kPending);
    EXPECT_EQ(t.step, TrialStep::kCapture);
  }
  // Counterbalanced: the two participants see the objects in different orders.
  EXPECT_NE(trials[0].object, trials[6].object);
  EXPECT_EQ(std::get<std::string>(testing::sql(store, "PRAGMA journal_mode").rows[0][0]), "wal");
  EXPECT_EQ(std::get<std::int64_t>(testing::sql(store, "PRAGMA foreign_keys").rows[0][0]), 1);
  EXPECT_EQ(store.integrityCheck(), "ok");
  EXPECT_EQ(store.definitionText(), testing::smallStudyYaml(2));
  // Foreign keys are enforced: a probe for a grasp of no pool is refused.
  EXPECT_THROW(testing::sql(store, "INSERT INTO selection_grasps VALUES(99, 0, 99, 1)"), Error);
}

TEST_F(StoreTest, CreatingTwiceIsRefused) {
  EXPECT_THAT(errorOf([&] { SessionStore::create(store_dir_, loadStudyDefinition(yaml_)); }),
              HasSubstr("exists already"));
}

TEST_F(StoreTest, NewerSchemaIsRefusedAndNothingChanges) {
  {
    SQLite::Database db(SessionStore::databasePath(store_dir_), SQLite::OPEN_READWRITE);
    db.exec("PRAGMA user_version = 99");
  }
  const std::string before = storeBytes(store_dir_);
  const std::string e = errorOf([&] { SessionStore s(store_dir_); });
  EXPECT_THAT(e, HasSubstr("schema 99, newer than this palpate understands"));
  EXPECT_THAT(e, HasSubstr("Nothing was changed"));
  EXPECT_EQ(storeBytes(store_dir_), before);
  StoreOptions ro;
  ro.read_only = true;
  EXPECT_THROW(SessionStore(store_dir_, ro), Error);  // readers refuse it too
}

TEST_F(StoreTest, ReadOnlyFileIsRefusedAndNothingChanges) {
  const std::string db = SessionStore::databasePath(store_dir_);
  ::chmod(db.c_str(), 0444);
  const std::string before = storeBytes(store_dir_);
  const std::string e = errorOf([&] { SessionStore s(store_dir_); });
  EXPECT_THAT(e, HasSubstr("not writable"));
  EXPECT_THAT(e, HasSubstr("Nothing was changed"));
  EXPECT_EQ(storeBytes(store_dir_), before);
  // Reading still works.
  StoreOptions ro;
  ro.read_only = true;
  SessionStore reader(store_dir_, ro);
  EXPECT_EQ(reader.trials().size(), 12u);
  ::chmod(db.c_str(), 0644);
}

TEST_F(StoreTest, DatabaseLockedByAnotherConnectionIsAClearError) {
  SQLite::Database other(SessionStore::databasePath(store_dir_), SQLite::OPEN_READWRITE);
  other.exec("BEGIN EXCLUSIVE");
  const std::string e = errorOf([&] { SessionStore s(store_dir_); });
  EXPECT_THAT(e, HasSubstr("locked by another process"));
  other.exec("ROLLBACK");
  SessionStore s(store_dir_);  // and it opens once the lock is gone
  EXPECT_EQ(s.trials().size(), 12u);
}

TEST_F(StoreTest, SecondWriterOfTheSameStudyIsRefused) {
  SessionStore first(store_dir_);
  const std::string e = errorOf([&] { SessionStore second(store_dir_); });
  EXPECT_THAT(e, HasSubstr("open in another palpate process"));
}

TEST_F(StoreTest, FullDiskFailsTheStepCleanlyAndKeepsEverythingBefore) {
  std::int64_t id = 0, cloud_id = 0;
  {
    SessionStore store(store_dir_);
    id = store.trials()[0].id;
    store.startTrial(id, "scripted", "policy");
    Cloud cloud;
    PointT p;
    p.x = p.y = p.z = 0.1f;
    cloud.push_back(p);
    const std::string tmp = store_dir_ + "/clouds/tmp.pcd";
    saveCloud(tmp, cloud);
    cloud_id = store.commitCapture(id, tmp, 1, Pose::Identity(), "test").cloud_id;
  }
  StoreOptions opts;
  opts.max_page_count = 1;  // capped at the current size: any new page is refused (SQLITE_FULL)
  SessionStore store(store_dir_, opts);
  const std::string before = testing::comparableDump(store);
  GraspPool big;
  for (int i = 0; i < 5000; ++i) {
    Grasp g;
    g.id = i;
    big.grasps.push_back(g);
  }
  // The pool needs new pages: refused as a whole, the trial stays where it was.
  const std::string e = errorOf([&] { store.commitPool(id, cloud_id, big); });
  EXPECT_THAT(e, HasSubstr("full"));
  EXPECT_THAT(e, HasSubstr("This step was not written"));
  EXPECT_EQ(testing::comparableDump(store), before);
  EXPECT_EQ(store.trial(id).step, TrialStep::kPool);
  EXPECT_EQ(store.integrityCheck(), "ok");
}

TEST_F(StoreTest, ForeignFileIsNotTakenForAStudy) {
  TempDir other;
  {
    SQLite::Database db(other / "study.sqlite", SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("CREATE TABLE t(x)");
  }
  EXPECT_THAT(errorOf([&] { SessionStore s(other.path()); }),
              HasSubstr("not a Palpate study database"));
  EXPECT_THAT(errorOf([&] { SessionStore s(dir_ / "nowhere"); }), HasSubstr("no study store"));
}

TEST_F(StoreTest, RedoCaptureSupersedesTheAttemptAndSkipNeedsAReason) {
  SessionStore store(store_dir_);
  FakeTrialBackend backend;
  ProtocolEngine engine(store, backend);
  const std::int64_t id = store.trials()[0].id;
  engine.begin(id, "scripted", "policy");
  ASSERT_EQ(engine.advance(id), TrialStep::kSubject);
  const auto first = store.currentCapture(id);
  engine.redoCapture(id, "object fell over");
  EXPECT_FALSE(store.currentCapture(id).has_value());
  EXPECT_FALSE(store.currentPoolId(id).has_value());
  EXPECT_EQ(store.trial(id).capture_attempt, 1);
  ASSERT_EQ(engine.advance(id), TrialStep::kSubject);
  EXPECT_EQ(store.currentCapture(id)->attempt, 1);
  EXPECT_NE(store.currentCapture(id)->file, first->file);
  EXPECT_TRUE(fs::exists(first->file));  // kept for the record
  EXPECT_THROW(engine.skip(id, ""), Error);
  engine.skip(id, "participant asked for a break");
  EXPECT_EQ(store.trial(id).status, TrialStatus::kSkipped);
  EXPECT_EQ(store.trial(id).skip_reason, "participant asked for a break");
  EXPECT_THROW(engine.redoCapture(id, "too late"), Error);
}

TEST(ReplayPicks, SelectDeselectUndo) {
  using K = SubjectEventKind;
  EXPECT_EQ(replayPicks({{K::kSelect, 3}, {K::kSelect, 5}, {K::kSelect, 3}}),
            (std::vector<int>{3, 5}));
  EXPECT_EQ(replayPicks({{K::kSelect, 3}, {K::kSelect, 5}, {K::kDeselect, 3}}),
            (std::vector<int>{5}));
  // Undo of a deselect puts the grasp back where it was.
  EXPECT_EQ(replayPicks({{K::kSelect, 3}, {K::kSelect, 5}, {K::kDeselect, 3}, {K::kUndo, -1}}),
            (std::vector<int>{3, 5}));
  EXPECT_EQ(replayPicks({{K::kSelect, 3},
                         {K::kViewChange, -1},
                         {K::kSelect, 5},
                         {K::kUndo, -1},
                         {K::kUndo, -1},
                         {K::kUndo, -1}}),
            (std::vector<int>{}));
}

}  // namespace
}  // namespace palpate::study

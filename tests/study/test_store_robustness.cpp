// The session store under hostile conditions (docs/robustness.md): another backend resuming a
// study, a lost -wal file, a damaged page, two creators at once, a missing clouds/ folder, a
// changed probe row or capture file. Each case must be refused or reported with the file and the
// remedy, never read silently.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <SQLiteCpp/SQLiteCpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "store_internal.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;
using testing::errorOf;

class StoreRobustness : public ::testing::Test {
 protected:
  void SetUp() override {
    yaml_ = testing::writeFile(dir_ / "study.yaml", testing::smallStudyYaml());
    store_dir_ = dir_ / "store";
    SessionStore::create(store_dir_, loadStudyDefinition(yaml_));
  }
  // Runs the study's first trial with the fake backend and stops; returns the finished count.
  std::size_t runOneTrial(SessionStore& store) {
    FakeTrialBackend backend(fakeBackendParams(store.definition().backend_params));
    ProtocolEngine engine(store, backend);
    std::atomic<bool> stop{false};
    RunOptions ro;
    ro.stop = &stop;
    ro.unattended_attempts = 3;
    ro.progress = [&stop](std::size_t, std::size_t, const TrialRow&) { stop = true; };
    runStudy(
        engine, [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); }, ro);
    return finished(store);
  }
  static std::size_t finished(const SessionStore& store) {
    std::size_t n = 0;
    for (const auto& t : store.trials()) {
      n += t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped;
    }
    return n;
  }
  TempDir dir_;
  std::string yaml_, store_dir_;
};

TEST_F(StoreRobustness, ResumingWithAnotherBackendIsRefusedWithTheRemedy) {
  SessionStore store(store_dir_);
  store.beginSession("sim", nlohmann::json::object(), "palpate study run");
  FakeTrialBackend fake(fakeBackendParams(store.definition().backend_params));
  const std::string e = errorOf([&] { ProtocolEngine engine(store, fake); });
  EXPECT_THAT(e, HasSubstr("was run with the 'sim' backend"));
  EXPECT_THAT(e, HasSubstr("Resume with --backend sim"));
  EXPECT_EQ(std::get<std::int64_t>(palpate::study::detail::StoreSql::query(store, "SELECT COUNT(*) FROM sessions").rows[0][0]), 1);
  // The same backend goes on.
  store.beginSession("sim", nlohmann::json::object(), "palpate study resume");
}

TEST_F(StoreRobustness, AFinishedTrialIsInTheDatabaseFileNotOnlyInTheWal) {
  SessionStore store(store_dir_);
  const std::size_t done = runOneTrial(store);
  ASSERT_GE(done, 1u);
  // kill -9 now, and the -wal file is lost: only study.sqlite (and the clouds) survive.
  const std::string copy = dir_ / "copy";
  fs::create_directories(copy);
  fs::copy_file(SessionStore::databasePath(store_dir_), SessionStore::databasePath(copy));
  fs::copy(fs::path(store_dir_) / "clouds", fs::path(copy) / "clouds");
  StoreOptions ro;
  ro.read_only = true;
  SessionStore survivor(copy, ro);
  EXPECT_EQ(finished(survivor), done);
  EXPECT_EQ(survivor.integrityCheck(), "ok");
}

TEST_F(StoreRobustness, ADamagedPageIsRefusedNamingTheFileAndTheRemedy) {
  const std::string db = SessionStore::databasePath(store_dir_);
  const auto size = fs::file_size(db);
  ASSERT_GT(size, 4 * 4096u);
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 2 * 4096));  // a table page, header and cells
    const std::string junk(4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const std::string e = errorOf([&] {
    StoreOptions ro;
    ro.read_only = true;
    SessionStore store(store_dir_, ro);
    store.trials();
  });
  EXPECT_THAT(e, HasSubstr(db));
  EXPECT_THAT(e, HasSubstr("from a backup"));
  // The command line says it with exit code 2, not as an unexpected failure (3).
  const auto r = palpate::testing::runCli("study status " + yaml_ + " --store " + store_dir_);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(db));
  EXPECT_THAT(r.output, Not(HasSubstr("unexpected")));
}

TEST_F(StoreRobustness, ASecondCreatorWaitsForNoOneAndSaysWhoHoldsTheStore) {
  // Another process in the middle of creating the same store holds its lock.
  const std::string other = dir_ / "other";
  fs::create_directories(other);
  const int fd = ::open((fs::path(other) / "study.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string e = errorOf([&] { SessionStore::create(other, loadStudyDefinition(yaml_)); });
  ::close(fd);
  EXPECT_THAT(e, HasSubstr("being created in another palpate process"));
  EXPECT_FALSE(SessionStore::exists(other));
  // Once it is free, creation works.
  SessionStore::create(other, loadStudyDefinition(yaml_));
  EXPECT_TRUE(SessionStore::exists(other));
}

TEST_F(StoreRobustness, TwoStudyRunsStartedTogetherNeverSayDiskIOError) {
  const std::string fresh = dir_ / "fresh";
  const std::string cmd = std::string(PALPATE_BINARY) + " study new " + yaml_ + " --store " +
                          fresh + " >" + (dir_ / "out") + ".$i 2>&1; echo $? >" + (dir_ / "rc") +
                          ".$i";
  for (int round = 0; round < 3; ++round) {
    fs::remove_all(fresh);
    const std::string both = "for i in 1 2 3; do (" + cmd + ") & done; wait";
    ASSERT_EQ(std::system(("bash -c '" + both + "'").c_str()), 0);
    int ok = 0;
    for (int i = 1; i <= 3; ++i) {
      std::ifstream rc(dir_ / "rc." + std::to_string(i)), out(dir_ / "out." + std::to_string(i));
      int code = -1;
      rc >> code;
      const std::string text((std::istreambuf_iterator<char>(out)),
                             std::istreambuf_iterator<char>());
      EXPECT_THAT(text, Not(HasSubstr("I/O error")));
      if (code == 0) {
        ++ok;
      } else {
        EXPECT_EQ(code, 2) << text;
        EXPECT_THAT(text, ::testing::AnyOf(HasSubstr("another palpate process"),
                                           HasSubstr("exists already")));
      }
    }
    EXPECT_EQ(ok, 1);
  }
}

TEST_F(StoreRobustness, AMissingCloudsFolderSaysWhatWasLostAndHowToRestoreIt) {
  {
    SessionStore store(store_dir_);
    ASSERT_GE(runOneTrial(store), 1u);
  }
  fs::remove_all(fs::path(store_dir_) / "clouds");
  const std::string e = errorOf([&] { SessionStore store(store_dir_); });
  EXPECT_THAT(e, HasSubstr("clouds/ folder is missing"));
  EXPECT_THAT(e, HasSubstr("restore the folder from a backup"));
  EXPECT_THAT(e, Not(HasSubstr("permissions")));
  // A store without any capture yet just gets its (empty) folder back.
  const std::string fresh = dir_ / "fresh";
  SessionStore::create(fresh, loadStudyDefinition(yaml_));
  fs::remove_all(fs::path(fresh) / "clouds");
  { SessionStore store(fresh); }
  EXPECT_TRUE(fs::is_directory(fs::path(fresh) / "clouds"));
}

TEST_F(StoreRobustness, AChangedProbeRowIsDetectedOnRead) {
  std::int64_t trial = 0;
  {
    SessionStore store(store_dir_);
    ASSERT_GE(runOneTrial(store), 1u);
    trial = store.trials().front().id;
    ASSERT_FALSE(store.probes(trial).empty());
  }
  {
    SQLite::Database db(SessionStore::databasePath(store_dir_), SQLite::OPEN_READWRITE);
    SQLite::Statement s(db, "SELECT id, pad0_pressure_kpa FROM probes ORDER BY id LIMIT 1");
    ASSERT_TRUE(s.executeStep());
    const std::int64_t id = s.getColumn(0).getInt64();
    std::string blob(static_cast<const char*>(s.getColumn(1).getBlob()),
                     static_cast<std::size_t>(s.getColumn(1).getBytes()));
    s.reset();
    blob[17] ^= 0x40;  // one flipped bit in one taxel's pressure
    SQLite::Statement u(db, "UPDATE probes SET pad0_pressure_kpa = ? WHERE id = ?");
    u.bind(1, blob.data(), static_cast<int>(blob.size()));
    u.bind(2, id);
    ASSERT_EQ(u.exec(), 1);
  }
  StoreOptions ro;
  ro.read_only = true;
  SessionStore store(store_dir_, ro);
  const std::string e = errorOf([&] { store.probes(trial); });
  EXPECT_THAT(e, HasSubstr("does not match its checksum"));
  EXPECT_THAT(e, HasSubstr("study.sqlite"));
  EXPECT_EQ(store.verifyRecords().size(), 1u);
}

TEST_F(StoreRobustness, ADamagedCaptureFileIsReportedByStatus) {
  std::string file;
  {
    SessionStore store(store_dir_);
    ASSERT_GE(runOneTrial(store), 1u);
    file = store.currentCapture(store.trials().front().id)->file;
  }
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-3, std::ios::end);
    f.put('\x7f');
  }
  const auto r = palpate::testing::runCli("study status " + yaml_ + " --store " + store_dir_);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(file));
  EXPECT_THAT(r.output, HasSubstr("does not match its checksum"));
  EXPECT_THAT(r.output, HasSubstr("redo-capture"));
}

// Schema 3 adds each pool grasp's pad coverage and the oracle's own probes. A schema 2 store
// (pool rows without the column, no oracle table) reads as before when opened read-only and is
// migrated when opened for writing.
TEST_F(StoreRobustness, ASchemaTwoStoreReadsAndIsMigratedToSchemaThree) {
  std::int64_t trial = 0;
  std::size_t pool_size = 0, probes = 0;
  {
    SessionStore store(store_dir_);
    ASSERT_GE(runOneTrial(store), 1u);
    trial = store.trials().front().id;
    pool_size = store.pool(*store.currentPoolId(trial)).grasps.size();
    probes = store.probes(trial).size();
    ASSERT_GT(pool_size, 0u);
  }
  {
    SQLite::Database db(SessionStore::databasePath(store_dir_), SQLite::OPEN_READWRITE);
    db.exec("DROP TABLE oracle_probes");
    db.exec("ALTER TABLE pool_grasps DROP COLUMN pad_coverage");
    db.exec("PRAGMA user_version = 2");
  }
  {
    StoreOptions ro;
    ro.read_only = true;
    const SessionStore old(store_dir_, ro);
    EXPECT_EQ(old.schemaVersion(), 2);
    const GraspPool pool = old.pool(*old.currentPoolId(trial));
    ASSERT_EQ(pool.grasps.size(), pool_size);
    EXPECT_EQ(pool.grasps.front().scores.pad_coverage, 0.0);  // not recorded by schema 2
    EXPECT_TRUE(old.oracleProbes(trial).empty());
    EXPECT_EQ(old.probes(trial).size(), probes);
  }
  SessionStore store(store_dir_);
  EXPECT_EQ(store.schemaVersion(), kSchemaVersion);
  EXPECT_EQ(store.pool(*store.currentPoolId(trial)).grasps.size(), pool_size);
  EXPECT_EQ(store.probes(trial).size(), probes);
  EXPECT_TRUE(store.oracleProbes(trial).empty());
  EXPECT_EQ(store.integrityCheck(), "ok");
}

TEST_F(StoreRobustness, AChangedOracleProbeRowIsDetectedOnRead) {
  SessionStore store(store_dir_);
  ASSERT_GE(runOneTrial(store), 1u);
  const std::int64_t trial = store.trials().front().id;
  const GraspPool pool = store.pool(*store.currentPoolId(trial));
  OracleProbe p;
  p.grasp_id = pool.grasps.front().id;
  p.entropy_bits = 1.25;
  p.pad_entropy_bits = {1.0, 1.5};
  p.contact_taxels = {40, 50};
  p.contact_area_m2 = 90 * 9.17e-6;
  OracleProbe f;
  f.grasp_id = pool.grasps.back().id;
  f.ok = false;
  f.fault = "arm: aborted";
  store.commitOracleProbes(trial, {p, f});
  const std::vector<OracleProbe> back = store.oracleProbes(trial);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].entropy_bits, 1.25);
  EXPECT_TRUE(std::isnan(back[1].entropy_bits));  // NULL in the row, NaN in the checksum
  {
    SQLite::Database db(SessionStore::databasePath(store_dir_), SQLite::OPEN_READWRITE);
    ASSERT_EQ(db.exec("UPDATE oracle_probes SET entropy_bits = 2.5 WHERE entropy_bits = 1.25"), 1);
  }
  const std::string e = errorOf([&] { store.oracleProbes(trial); });
  EXPECT_THAT(e, HasSubstr("does not match its checksum"));
  EXPECT_THAT(e, HasSubstr("oracle"));
}

}  // namespace
}  // namespace palpate::study

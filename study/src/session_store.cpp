// Session store: opening, creation, schema, errors and generic reads. The trial steps are in
// session_store_steps.cpp.

#include "palpate/study/session_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <SQLiteCpp/SQLiteCpp.h>
#include <sqlite3.h>

#include "annotation_store_internal.h"
#include "build_info.h"
#include "palpate/core/error.h"
#include "palpate/core/version.h"
#include "schema.h"
#include "store_internal.h"
#include "study_util.h"

namespace palpate::study {

namespace fs = std::filesystem;

const char* toString(TrialStep step) {
  switch (step) {
    case TrialStep::kCapture:
      return "capture";
    case TrialStep::kPool:
      return "pool";
    case TrialStep::kSelect:
      return "select";
    case TrialStep::kSubject:
      return "subject";
    case TrialStep::kExecute:
      return "execute";
    case TrialStep::kMetrics:
      return "metrics";
    case TrialStep::kDone:
      return "done";
  }
  return "unknown";
}

TrialStep trialStepFromString(const std::string& s) {
  for (TrialStep t :
       {TrialStep::kCapture, TrialStep::kPool, TrialStep::kSelect, TrialStep::kSubject,
        TrialStep::kExecute, TrialStep::kMetrics, TrialStep::kDone}) {
    if (s == toString(t)) return t;
  }
  throw Error("unknown trial step '" + s + "' in the study database");
}

const char* toString(TrialStatus status) {
  switch (status) {
    case TrialStatus::kPending:
      return "pending";
    case TrialStatus::kActive:
      return "active";
    case TrialStatus::kPaused:
      return "paused";
    case TrialStatus::kDone:
      return "done";
    case TrialStatus::kSkipped:
      return "skipped";
  }
  return "unknown";
}

TrialStatus trialStatusFromString(const std::string& s) {
  for (TrialStatus t : {TrialStatus::kPending, TrialStatus::kActive, TrialStatus::kPaused,
                        TrialStatus::kDone, TrialStatus::kSkipped}) {
    if (s == toString(t)) return t;
  }
  throw Error("unknown trial status '" + s + "' in the study database");
}

const char* toString(SubjectEventKind kind) {
  switch (kind) {
    case SubjectEventKind::kSelect:
      return "select";
    case SubjectEventKind::kDeselect:
      return "deselect";
    case SubjectEventKind::kUndo:
      return "undo";
    case SubjectEventKind::kRedo:
      return "redo";
    case SubjectEventKind::kViewChange:
      return "view_change";
    case SubjectEventKind::kConfirm:
      return "confirm";
  }
  return "unknown";
}

namespace detail {

[[noreturn]] void rethrowCheckpointFailure(const SQLite::Exception& e, const std::string& path) {
  const int code = e.getErrorCode() & 0xff;  // the primary code of an extended one
  if (code != SQLITE_FULL && code != SQLITE_IOERR) {
    rethrowSqlite(e, path, "checkpointing the finished trial");
  }
  throw Error("study database '" + path + "': the finished trial is recorded (in the journal '" +
              path + "-wal'), but copying it into the database file failed (" +
              (code == SQLITE_FULL ? std::string("the disk is full") : std::string(e.what())) +
              "); free space and run the next command: it completes the copy. Keep the -wal "
              "file beside the database until then (a copy of the store needs both)");
}

[[noreturn]] void rethrowSqlite(const SQLite::Exception& e, const std::string& path,
                                const std::string& doing) {
  const int code = e.getErrorCode();
  std::string what = "study database '" + path + "': " + doing + " failed: ";
  switch (code) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      what +=
          "the database is locked by another process; close the other palpate (or sqlite3) "
          "using this study and try again. Nothing was changed";
      break;
    case SQLITE_FULL:
      what +=
          "the disk (or the database's size cap) is full; free space and run the command "
          "again. This step was not written; everything before it is intact";
      break;
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_CANTOPEN:
      what += std::string(e.what()) +
              "; the file or its folder is read-only or missing: fix the permissions (the folder "
              "must be writable for the WAL journal). Nothing was changed";
      break;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      what += std::string(e.what()) +
              "; the file is damaged or not a database. Restore it from "
              "a backup; do not write to it";
      break;
    case SQLITE_IOERR:
      what += std::string(e.what()) + " (I/O error: is the disk full or removed?)";
      break;
    default:
      what += e.what();
      break;
  }
  throw Error(what);
}

Pose poseFromJson(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 16) throw Error("study database: a stored pose is malformed");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = j[r * 4 + c].get<double>();
  }
  Pose p = Pose::Identity();
  p.matrix() = m;
  return p;
}

nlohmann::json poseToJson(const Pose& pose) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) a.push_back(pose.matrix()(r, c));
  }
  return a;
}

}  // namespace detail

using detail::rethrowSqlite;

std::string SessionStore::databasePath(const std::string& dir) {
  return (fs::path(dir) / "study.sqlite").string();
}

bool SessionStore::exists(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(databasePath(dir), ec);
}

namespace {

void configure(SQLite::Database& db, int busy_timeout_ms) {
  db.setBusyTimeout(busy_timeout_ms);
  db.exec("PRAGMA foreign_keys = ON");
  // FULL: a committed transaction survives a power cut too, not only a killed process.
  db.exec("PRAGMA synchronous = FULL");
}

int readUserVersion(SQLite::Database& db) { return db.execAndGet("PRAGMA user_version").getInt(); }

void insertStudy(SQLite::Database& db, const StudyDefinition& def) {
  nlohmann::json conditions = nlohmann::json::array();
  for (Condition c : def.conditions) conditions.push_back(toString(c));
  SQLite::Statement s(db,
                      "INSERT INTO studies(id, title, definition_path, definition_yaml, "
                      "definition_hash, seed, backend, pilot, trials_per_object, conditions_json, "
                      "method_params_json, backend_params_json, hand_geometry, counterbalance, "
                      "created_by_version, created_by_git, created_wall) "
                      "VALUES(1, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  int i = 1;
  s.bind(i++, def.title);
  s.bind(i++, def.source_path);
  s.bind(i++, def.source_text);
  s.bind(i++, definitionHash(def.source_text));
  s.bind(i++, static_cast<std::int64_t>(def.seed));
  s.bind(i++, toString(def.backend));
  s.bind(i++, def.pilot ? 1 : 0);
  s.bind(i++, def.trials_per_object);
  s.bind(i++, conditions.dump());
  s.bind(i++, def.method.dump());
  s.bind(i++, def.backend_params.dump());
  s.bind(i++, def.hand_geometry);
  s.bind(i++, toString(def.counterbalance));
  s.bind(i++, kVersion);
  s.bind(i++, detail::kGitRevision);
  s.bind(i++, detail::wallClockNow());
  s.exec();

  for (std::size_t k = 0; k < def.objects.size(); ++k) {
    const auto& o = def.objects[k];
    SQLite::Statement q(db,
                        "INSERT INTO objects(id, study_id, position, name, abbreviation, mesh, "
                        "capture) VALUES(?, 1, ?, ?, ?, ?, ?)");
    q.bind(1, static_cast<int>(k + 1));
    q.bind(2, static_cast<int>(k));
    q.bind(3, o.name);
    q.bind(4, o.abbreviation);
    q.bind(5, o.mesh);
    q.bind(6, o.capture);
    q.exec();
  }
  std::int64_t trial_id = 1;
  for (std::size_t p = 0; p < def.participants.size(); ++p) {
    const auto& part = def.participants[p];
    const std::vector<int> order = objectOrder(def, static_cast<int>(p));
    nlohmann::json order_names = nlohmann::json::array();
    for (int o : order) order_names.push_back(def.objects[o].name);
    SQLite::Statement q(db,
                        "INSERT INTO participants(id, study_id, position, code, kind, script, "
                        "pilot, object_order_json) VALUES(?, 1, ?, ?, ?, ?, ?, ?)");
    q.bind(1, static_cast<int>(p + 1));
    q.bind(2, static_cast<int>(p));
    q.bind(3, part.id);
    q.bind(4, part.kind);
    q.bind(5, part.script);
    q.bind(6, (part.pilot || def.pilot) ? 1 : 0);
    q.bind(7, order_names.dump());
    q.exec();
    // Presentation: every object once (in the participant's order), then again for trial 2...
    int sequence = 0;
    for (int t = 0; def.hasTask(Task::kGrasps) && t < def.trials_per_object; ++t) {
      for (int o : order) {
        SQLite::Statement tq(db,
                             "INSERT INTO trials(id, participant_id, object_id, trial_index, "
                             "sequence, seed, base_from_object_json, step, status) "
                             "VALUES(?, ?, ?, ?, ?, ?, ?, 'capture', 'pending')");
        tq.bind(1, static_cast<std::int64_t>(trial_id++));
        tq.bind(2, static_cast<int>(p + 1));
        tq.bind(3, o + 1);
        tq.bind(4, t);
        tq.bind(5, sequence++);
        const std::uint64_t seed = deriveSeed(
            def.seed, {2, p, static_cast<std::uint64_t>(o), static_cast<std::uint64_t>(t)});
        // SQLite integers are signed 64-bit: store the seed's bits as such.
        tq.bind(6, static_cast<std::int64_t>(seed));
        tq.bind(7, detail::poseToJson(objectPose(def, o, t)).dump());
        tq.exec();
      }
    }
  }
  if (def.hasTask(Task::kAnnotation)) detail::createAnnotationTrials(db, def);
}

// The study's write lock (STORE/study.lock, flock), holding the owner's pid for the message.
class StudyLock {
 public:
  StudyLock(const std::string& dir, const char* doing) {
    const std::string path = (fs::path(dir) / "study.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error("cannot open the study lock '" + path + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {0};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      ::close(fd_);
      fd_ = -1;
      throw Error("study '" + dir + "' is " + doing + " in another palpate process" +
                  (n > 0 ? std::string(" (pid ") + std::string(buf, n) + ")" : std::string()) +
                  "; wait for it or close it, then use 'palpate study resume'. Nothing was "
                  "changed");
    }
    const std::string pid = std::to_string(::getpid());
    if (::ftruncate(fd_, 0) == 0) {
      [[maybe_unused]] const ssize_t w = ::pwrite(fd_, pid.data(), pid.size(), 0);
    }
  }
  ~StudyLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  StudyLock(const StudyLock&) = delete;
  StudyLock& operator=(const StudyLock&) = delete;
  int release() {  // hands the locked descriptor over
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_ = -1;
};

}  // namespace

void SessionStore::create(const std::string& dir, const StudyDefinition& def) {
  const std::string path = databasePath(dir);
  if (exists(dir)) {
    throw Error("a study store exists already in '" + dir +
                "'; use 'palpate study resume' to continue it, or choose another --store");
  }
  std::error_code ec;
  const bool made_dir = !fs::exists(dir, ec);
  fs::create_directories(fs::path(dir) / "clouds", ec);
  if (ec) {
    throw Error("cannot create the study folder '" + dir + "': " + ec.message() +
                "; choose a writable --store");
  }
  // One creator at a time: two processes creating the same store would build the same temporary
  // file under each other's feet (SQLite then reports a "disk I/O error").
  StudyLock lock(dir, "being created");
  if (exists(dir)) {
    throw Error("a study store exists already in '" + dir +
                "' (another palpate process created it just now); use 'palpate study resume' to "
                "continue it, or choose another --store");
  }
  // Built under a temporary name and renamed when complete: a crash during creation leaves no
  // half-made study.sqlite that would later be taken for a study.
  const std::string building = path + ".new";
  auto removeBuilding = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(building + suffix, ec);
  };
  auto cleanup = [&] {
    removeBuilding();
    if (made_dir) fs::remove_all(dir, ec);
  };
  removeBuilding();  // left by a creation that crashed
  try {
    {
      SQLite::Database db(building, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
      configure(db, 250);  // rollback journal while building; WAL from the first open on
      SQLite::Transaction tx(db, SQLite::TransactionBehavior::EXCLUSIVE);
      for (const char* m : detail::migrations()) db.exec(m);
      db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
      db.exec("PRAGMA application_id = " + std::to_string(detail::kApplicationId));
      insertStudy(db, def);
      tx.commit();
    }  // closing the last connection checkpoints the WAL into the file
    const int fd = ::open(building.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      ::fsync(fd);
      ::close(fd);
    }
    if (::rename(building.c_str(), path.c_str()) != 0) {
      throw Error("cannot create '" + path + "': " + std::strerror(errno));
    }
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  } catch (const SQLite::Exception& e) {
    cleanup();
    rethrowSqlite(e, path, "creating the study");
  } catch (...) {
    cleanup();
    throw;
  }
}

SessionStore::SessionStore(const std::string& dir, const StoreOptions& options)
    : dir_(dir), options_(options) {
  const std::string path = databasePath(dir);
  if (!exists(dir)) {
    throw Error("no study store in '" + dir + "' (no " + path +
                "); create it with 'palpate study new STUDY.yaml'");
  }
  // 1. Look before touching: read-only connection, no journal mode change.
  std::int64_t recorded_clouds = 0;
  try {
    SQLite::Database probe(path, SQLite::OPEN_READONLY);
    probe.setBusyTimeout(options.busy_timeout_ms);
    const int app = probe.execAndGet("PRAGMA application_id").getInt();
    const int version = readUserVersion(probe);
    if (app != detail::kApplicationId) {
      throw Error("'" + path + "' is not a Palpate study database (application_id " +
                  std::to_string(app) + "); nothing was changed");
    }
    if (version > kSchemaVersion) {
      throw Error("study database '" + path + "' has schema " + std::to_string(version) +
                  ", newer than this palpate understands (" + std::to_string(kSchemaVersion) +
                  "); use the newer palpate that wrote it. Nothing was changed");
    }
    schema_ = version;
    // A damaged page fails here, naming the file, instead of in the middle of a step.
    SQLite::Statement check(probe, "PRAGMA quick_check");
    std::string problems;
    int shown = 0;
    while (check.executeStep() && shown < 3) {
      const std::string line = check.getColumn(0).getString();
      if (line == "ok") break;
      problems += (shown++ ? "; " : "") + line;
    }
    if (!problems.empty()) {
      throw Error("study database '" + path + "' is damaged (SQLite quick_check: " + problems +
                  "); restore the store folder from a backup (study.sqlite with its -wal file, "
                  "copied while no palpate runs). Nothing was changed");
    }
    recorded_clouds = probe.execAndGet("SELECT COUNT(*) FROM clouds").getInt64();
  } catch (const SQLite::Exception& e) {
    rethrowSqlite(e, path, "opening");
  }
  const fs::path clouds = fs::path(dir) / "clouds";
  std::error_code cec;
  if (!fs::is_directory(clouds, cec)) {
    if (recorded_clouds > 0) {
      throw Error("study store '" + dir + "': its clouds/ folder is missing, and " +
                  std::to_string(recorded_clouds) +
                  " recorded capture(s) were kept there; restore the folder from a backup of "
                  "the store (or redo those captures with 'palpate study redo-capture'). Nothing "
                  "was changed");
    }
    if (!options.read_only) fs::create_directories(clouds, cec);  // nothing was in it
  }
  if (options.read_only) {
    try {
      db_ = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READONLY);
      db_->setBusyTimeout(options.busy_timeout_ms);
    } catch (const SQLite::Exception& e) {
      rethrowSqlite(e, path, "opening read-only");
    }
    return;
  }
  checkWritable();
  // 2. One writer per study: two protocol engines on one study would interleave trials.
  lock_fd_ = StudyLock(dir, "open").release();
  try {
    db_ = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READWRITE);
    configure(*db_, options.busy_timeout_ms);
    // WAL: readers (status, export) never block the writer, and a commit is one append.
    db_->exec("PRAGMA journal_mode = WAL");
    // 3. Take the write lock once now, so a locked database fails here, before any step.
    {
      SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
      const int version = readUserVersion(*db_);
      const auto& all = detail::migrations();
      for (int v = version; v < kSchemaVersion; ++v) db_->exec(all[v]);
      if (version < kSchemaVersion) {
        db_->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
      }
      tx.commit();
      schema_ = kSchemaVersion;
    }
    if (options.max_page_count > 0) {
      db_->exec("PRAGMA max_page_count = " + std::to_string(options.max_page_count));
    }
  } catch (const SQLite::Exception& e) {
    db_.reset();
    ::close(lock_fd_);
    lock_fd_ = -1;
    rethrowSqlite(e, path, "opening for writing");
  }
}

SessionStore::~SessionStore() {
  db_.reset();
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void SessionStore::checkWritable() const {
  const std::string path = databasePath(dir_);
  for (const std::string& p : {path, dir_, (fs::path(dir_) / "clouds").string()}) {
    struct stat st {};
    // The mode bits too: root passes access(W_OK) on a file its owner marked read-only.
    const bool marked_read_only = ::stat(p.c_str(), &st) == 0 && (st.st_mode & 0222) == 0;
    if (marked_read_only) errno = EACCES;
    if (marked_read_only || ::access(p.c_str(), W_OK) != 0) {
      throw Error("study store '" + p + "' is not writable (" + std::strerror(errno) +
                  "); fix its permissions, or use 'palpate study status/export/report', which "
                  "only read. Nothing was changed");
    }
  }
}

int SessionStore::schemaVersion() const { return readUserVersion(*db_); }

std::string SessionStore::definitionText() const {
  return db_->execAndGet("SELECT definition_yaml FROM studies WHERE id = 1").getString();
}
std::string SessionStore::definitionPath() const {
  return db_->execAndGet("SELECT definition_path FROM studies WHERE id = 1").getString();
}
std::string SessionStore::definitionHash() const {
  return db_->execAndGet("SELECT definition_hash FROM studies WHERE id = 1").getString();
}
std::string SessionStore::studyId() const {
  SQLite::Statement s(*db_, "SELECT definition_hash, created_wall FROM studies WHERE id = 1");
  if (!s.executeStep()) throw InternalError("the study store '" + dir_ + "' has no study row");
  const std::string key = s.getColumn(0).getString() + "|" + s.getColumn(1).getString();
  return "S" + detail::hex64(detail::fnv1a64(key.data(), key.size()));
}
StudyDefinition SessionStore::definition() const {
  return parseStudyDefinition(definitionText(), definitionPath());
}

std::int64_t SessionStore::beginSession(const std::string& backend,
                                        const nlohmann::json& backend_provenance,
                                        const std::string& command) {
  detail::inTransaction(*db_, databasePath(dir_), "starting a session", [&] {
    SQLite::Statement earlier(*db_,
                              "SELECT backend, COUNT(*) FROM sessions WHERE backend != ? GROUP BY "
                              "backend ORDER BY MIN(id) LIMIT 1");
    earlier.bind(1, backend);
    if (earlier.executeStep()) {
      const std::string other = earlier.getColumn(0).getString();
      throw Error("study store '" + dir_ + "' was run with the '" + other + "' backend (" +
                  std::to_string(earlier.getColumn(1).getInt64()) +
                  " session(s)); continuing it with '" + backend +
                  "' would mix their rows in one report. Resume with --backend " + other +
                  ", or start a new study with another --store. Nothing was changed");
    }
    SQLite::Statement s(*db_,
                        "INSERT INTO sessions(study_id, software_version, git_revision, backend, "
                        "backend_provenance_json, seed, pilot, method_params_json, command, pid, "
                        "started_wall, started_mono_ns) SELECT 1, ?, ?, ?, ?, seed, pilot, "
                        "method_params_json, ?, ?, ?, ? FROM studies WHERE id = 1");
    s.bind(1, kVersion);
    s.bind(2, detail::kGitRevision);
    s.bind(3, backend);
    s.bind(4, backend_provenance.dump());
    s.bind(5, command);
    s.bind(6, static_cast<std::int64_t>(::getpid()));
    s.bind(7, detail::wallClockNow());
    s.bind(8, static_cast<std::int64_t>(detail::monotonicNowNs()));
    s.exec();
    session_id_ = db_->getLastInsertRowid();
  });
  return session_id_;
}

std::string SessionStore::title() const {
  return db_->execAndGet("SELECT title FROM studies WHERE id = 1").getString();
}

int SessionStore::trialsPerObject() const {
  return db_->execAndGet("SELECT trials_per_object FROM studies WHERE id = 1").getInt();
}

std::size_t SessionStore::sessionCount() const {
  return static_cast<std::size_t>(db_->execAndGet("SELECT COUNT(*) FROM sessions").getInt64());
}

SqlTable detail::StoreSql::query(const SessionStore& store, const std::string& sql) {
  return store.query(sql);
}

SqlTable SessionStore::query(const std::string& sql) const {
  SqlTable t;
  try {
    SQLite::Statement s(*db_, sql);
    for (int c = 0; c < s.getColumnCount(); ++c) t.columns.push_back(s.getColumnName(c));
    while (s.executeStep()) {
      std::vector<SqlValue> row;
      for (int c = 0; c < s.getColumnCount(); ++c) {
        const SQLite::Column col = s.getColumn(c);
        if (col.isNull()) {
          row.emplace_back(nullptr);
        } else if (col.isInteger()) {
          row.emplace_back(static_cast<std::int64_t>(col.getInt64()));
        } else if (col.isFloat()) {
          row.emplace_back(col.getDouble());
        } else {
          row.emplace_back(col.getString());
        }
      }
      t.rows.push_back(std::move(row));
    }
  } catch (const SQLite::Exception& e) {
    rethrowSqlite(e, databasePath(dir_), "query '" + sql + "'");
  }
  return t;
}

std::string SessionStore::dump(const std::vector<std::string>& skip_tables,
                               const std::vector<std::string>& skip_columns) const {
  std::ostringstream os;
  os.precision(17);
  const SqlTable tables = query(
      "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
      "ORDER BY name");
  for (const auto& row : tables.rows) {
    const std::string name = std::get<std::string>(row[0]);
    if (std::find(skip_tables.begin(), skip_tables.end(), name) != skip_tables.end()) continue;
    SqlTable t = query("SELECT * FROM " + name + " ORDER BY 1, 2");
    os << "## " << name << " (" << t.rows.size() << " rows)\n";
    for (const auto& r : t.rows) {
      for (std::size_t c = 0; c < r.size(); ++c) {
        if (std::find(skip_columns.begin(), skip_columns.end(), t.columns[c]) !=
            skip_columns.end()) {
          continue;
        }
        os << t.columns[c] << "=";
        std::visit(
            [&os](const auto& v) {
              using V = std::decay_t<decltype(v)>;
              if constexpr (std::is_same_v<V, std::nullptr_t>) {
                os << "NULL";
              } else {
                os << v;
              }
            },
            r[c]);
        os << "|";
      }
      os << "\n";
    }
  }
  return os.str();
}

void SessionStore::checkpoint() {
  // TRUNCATE: the committed pages go into study.sqlite and the WAL is emptied, so losing the -wal
  // file (a kill -9 followed by a careless copy, a crash of the file system) loses no finished
  // trial. A reader in the middle of a read can keep it from completing; the data then stays in
  // the WAL, where it is still safe as long as the WAL is.
  try {
    db_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const SQLite::Exception& e) {
    detail::rethrowCheckpointFailure(e, databasePath(dir_));
  }
}

std::string SessionStore::integrityCheck() const {
  return db_->execAndGet("PRAGMA integrity_check").getString();
}

std::string SessionStore::verifiedCaptureFile(std::int64_t trial_id,
                                              const StoredCapture& capture) const {
  std::error_code ec;
  if (!fs::is_regular_file(capture.file, ec)) {
    throw Error("the capture of trial " + std::to_string(trial_id) + " ('" + capture.file +
                "') is missing; restore the store's clouds/ folder from a backup, or redo the "
                "capture ('palpate study redo-capture')");
  }
  const std::string sum = detail::fileChecksum(capture.file);
  if (sum != capture.checksum) {
    throw Error("the capture file '" + capture.file + "' does not match its checksum (" + sum +
                " vs " + capture.checksum +
                " recorded); it was changed or damaged. Restore it from a backup of the store, or "
                "redo the capture of trial " +
                std::to_string(trial_id) + " ('palpate study redo-capture')");
  }
  return capture.file;
}

std::vector<std::string> SessionStore::verifyRecords() const {
  std::vector<std::string> problems;
  for (const TrialRow& t : trials()) {
    try {
      if (const auto c = currentCapture(t.id)) verifiedCaptureFile(t.id, *c);
      probes(t.id);
    } catch (const Error& e) {
      problems.push_back(e.what());
    }
  }
  return problems;
}

std::vector<int> replayPicks(const std::vector<std::pair<SubjectEventKind, int>>& events) {
  std::vector<int> picks;
  // Undo stack of applied (kind, id, position) changes.
  struct Change {
    bool added;
    int id;
    std::size_t position;
  };
  std::vector<Change> history;
  for (const auto& [kind, id] : events) {
    if (kind == SubjectEventKind::kSelect) {
      if (std::find(picks.begin(), picks.end(), id) != picks.end()) continue;
      history.push_back({true, id, picks.size()});
      picks.push_back(id);
    } else if (kind == SubjectEventKind::kDeselect) {
      auto it = std::find(picks.begin(), picks.end(), id);
      if (it == picks.end()) continue;
      history.push_back({false, id, static_cast<std::size_t>(it - picks.begin())});
      picks.erase(it);
    } else if (kind == SubjectEventKind::kUndo) {
      if (history.empty()) continue;
      const Change c = history.back();
      history.pop_back();
      if (c.added) {
        picks.erase(std::find(picks.begin(), picks.end(), c.id));
      } else {
        picks.insert(picks.begin() + static_cast<std::ptrdiff_t>(c.position), c.id);
      }
    }
  }
  return picks;
}

}  // namespace palpate::study

// Session store: the annotation task's tables (annotation_task.h). Blobs are little-endian arrays
// of one value per point: float64 maps, uint8 flags and labels, int32 stroke point indices.

#include <cstring>
#include <filesystem>

#include <SQLiteCpp/SQLiteCpp.h>

#include "annotation_store_internal.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "store_internal.h"
#include "study_util.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

const char* kAnnotationSchema = R"SQL(
CREATE TABLE annotation_scenes(
  id INTEGER PRIMARY KEY,
  object_id INTEGER NOT NULL REFERENCES objects(id),
  trial_index INTEGER NOT NULL CHECK(trial_index >= 0),
  file TEXT NOT NULL,
  checksum_fnv1a64 TEXT NOT NULL,
  points INTEGER NOT NULL,
  source TEXT NOT NULL,
  saliency BLOB NOT NULL,
  salient BLOB NOT NULL,
  geometric BLOB NOT NULL,
  UNIQUE(object_id, trial_index));

CREATE TABLE annotation_trials(
  id INTEGER PRIMARY KEY,
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  object_id INTEGER NOT NULL REFERENCES objects(id),
  trial_index INTEGER NOT NULL CHECK(trial_index >= 0),
  sequence INTEGER NOT NULL,
  status TEXT NOT NULL CHECK(status IN ('pending', 'active', 'done')),
  subject_kind TEXT NOT NULL DEFAULT '' CHECK(subject_kind IN ('', 'human', 'scripted')),
  subject_source TEXT NOT NULL DEFAULT '',
  UNIQUE(participant_id, object_id, trial_index), UNIQUE(participant_id, sequence));

CREATE TABLE annotation_strokes(
  id INTEGER PRIMARY KEY,
  annotation_trial_id INTEGER NOT NULL REFERENCES annotation_trials(id),
  session_id INTEGER REFERENCES sessions(id),
  kind TEXT NOT NULL CHECK(kind IN ('paint', 'erase', 'undo', 'redo')),
  value INTEGER NOT NULL CHECK(value IN (0, 1)),
  points BLOB NOT NULL,
  point_count INTEGER NOT NULL,
  brush_px REAL NOT NULL,
  camera_json TEXT NOT NULL,
  wall_time TEXT NOT NULL,
  mono_ns INTEGER NOT NULL);
CREATE INDEX annotation_strokes_by_trial ON annotation_strokes(annotation_trial_id, id);

CREATE TABLE annotation_labels(
  annotation_trial_id INTEGER PRIMARY KEY REFERENCES annotation_trials(id),
  session_id INTEGER REFERENCES sessions(id),
  labels BLOB NOT NULL,
  painted INTEGER NOT NULL,
  checksum_fnv1a64 TEXT NOT NULL,
  wall_time TEXT NOT NULL);
)SQL";

template <typename T>
std::string toBlob(const std::vector<T>& v) {
  std::string bytes(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(bytes.data(), v.data(), bytes.size());
  return bytes;
}

template <typename T>
std::vector<T> fromBlob(const SQLite::Column& c) {
  std::vector<T> v(static_cast<std::size_t>(c.getBytes()) / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), c.getBlob(), v.size() * sizeof(T));
  return v;
}

void bindBlob(SQLite::Statement& s, int index, const std::string& bytes) {
  s.bind(index, bytes.data(), static_cast<int>(bytes.size()));
}

std::string labelsChecksum(const PointLabels& labels) {
  return detail::hex64(detail::fnv1a64(labels.data(), labels.size()));
}

AnnotationStatus statusFromString(const std::string& s) {
  if (s == "active") return AnnotationStatus::kActive;
  if (s == "done") return AnnotationStatus::kDone;
  return AnnotationStatus::kPending;
}

StrokeKind strokeKindFromString(const std::string& s) {
  if (s == "erase") return StrokeKind::kErase;
  if (s == "undo") return StrokeKind::kUndo;
  if (s == "redo") return StrokeKind::kRedo;
  return StrokeKind::kPaint;
}

const char* kTrialColumns =
    "SELECT a.id, a.participant_id, p.code, p.position, p.pilot, o.position, o.name, "
    "a.trial_index, a.sequence, a.status, a.subject_kind, a.subject_source "
    "FROM annotation_trials a JOIN participants p ON p.id = a.participant_id "
    "JOIN objects o ON o.id = a.object_id ";

AnnotationTrialRow trialRow(SQLite::Statement& s, bool study_pilot) {
  AnnotationTrialRow t;
  t.id = s.getColumn(0).getInt64();
  t.participant_id = s.getColumn(1).getInt64();
  t.participant = s.getColumn(2).getString();
  t.participant_index = s.getColumn(3).getInt();
  t.pilot = s.getColumn(4).getInt() != 0 || study_pilot;
  t.object_index = s.getColumn(5).getInt();
  t.object = s.getColumn(6).getString();
  t.trial_index = s.getColumn(7).getInt();
  t.sequence = s.getColumn(8).getInt();
  t.status = statusFromString(s.getColumn(9).getString());
  t.subject_kind = s.getColumn(10).getString();
  t.subject_source = s.getColumn(11).getString();
  return t;
}

void bindSession(SQLite::Statement& s, int index, const SessionStore& store) {
  if (store.sessionId() > 0) {
    s.bind(index, static_cast<std::int64_t>(store.sessionId()));
  } else {
    s.bind(index);
  }
}

}  // namespace

const char* toString(AnnotationStatus status) {
  switch (status) {
    case AnnotationStatus::kPending:
      return "pending";
    case AnnotationStatus::kActive:
      return "active";
    case AnnotationStatus::kDone:
      return "done";
  }
  return "?";
}

const char* toString(StrokeKind kind) {
  switch (kind) {
    case StrokeKind::kPaint:
      return "paint";
    case StrokeKind::kErase:
      return "erase";
    case StrokeKind::kUndo:
      return "undo";
    case StrokeKind::kRedo:
      return "redo";
  }
  return "?";
}

PointLabels replayStrokes(std::size_t points, const std::vector<AnnotationStroke>& strokes) {
  PointLabels labels(points, 0);
  for (const AnnotationStroke& s : strokes) {
    for (int i : s.points) {
      PALPATE_CHECK(i >= 0 && static_cast<std::size_t>(i) < points,
                    "stroke point " << i << " outside " << points);
      labels[static_cast<std::size_t>(i)] = s.value;
    }
  }
  return labels;
}

bool hasAnnotationTables(const SessionStore& store) {
  SQLite::Statement s(detail::AnnotationSql::db(store),
                      "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = "
                      "'annotation_trials'");
  return s.executeStep() && s.getColumn(0).getInt() > 0;
}

std::vector<AnnotationTrialRow> annotationTrials(const SessionStore& store) {
  std::vector<AnnotationTrialRow> out;
  if (!hasAnnotationTables(store)) return out;
  const bool pilot = store.definition().pilot;
  SQLite::Statement s(detail::AnnotationSql::db(store),
                      std::string(kTrialColumns) + "ORDER BY p.position, a.sequence");
  while (s.executeStep()) out.push_back(trialRow(s, pilot));
  return out;
}

std::optional<AnnotationScene> annotationScene(const SessionStore& store, int object_index,
                                               int trial_index) {
  SQLite::Statement s(detail::AnnotationSql::db(store),
                      "SELECT id, file, checksum_fnv1a64, source, saliency, salient, geometric "
                      "FROM annotation_scenes WHERE object_id = ? AND trial_index = ?");
  s.bind(1, object_index + 1);
  s.bind(2, trial_index);
  if (!s.executeStep()) return std::nullopt;
  AnnotationScene scene;
  scene.id = s.getColumn(0).getInt64();
  scene.object_index = object_index;
  scene.trial_index = trial_index;
  scene.file = (fs::path(store.dir()) / s.getColumn(1).getString()).lexically_normal().string();
  scene.checksum = s.getColumn(2).getString();
  scene.source = s.getColumn(3).getString();
  scene.saliency = fromBlob<double>(s.getColumn(4));
  scene.salient = fromBlob<std::uint8_t>(s.getColumn(5));
  scene.geometric = fromBlob<double>(s.getColumn(6));
  const std::string sum = detail::fileChecksum(scene.file);
  if (sum != scene.checksum) {
    throw Error("annotation capture '" + scene.file + "' does not match its recorded checksum (" +
                sum + " vs " + scene.checksum +
                "): the file was changed or damaged. Restore the store from a backup");
  }
  LoadedCloud loaded = loadCloud(scene.file);
  scene.cloud = std::move(loaded.cloud);
  scene.grid = std::move(loaded.grid);
  PALPATE_CHECK(scene.cloud->size() == scene.saliency.size(),
                "annotation scene " << scene.id << ": cloud and map sizes differ");
  return scene;
}

std::vector<AnnotationStroke> annotationStrokes(const SessionStore& store, std::int64_t trial_id) {
  SQLite::Statement s(detail::AnnotationSql::db(store),
                      "SELECT kind, value, points, brush_px, camera_json FROM annotation_strokes "
                      "WHERE annotation_trial_id = ? ORDER BY id");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  std::vector<AnnotationStroke> out;
  while (s.executeStep()) {
    AnnotationStroke k;
    k.kind = strokeKindFromString(s.getColumn(0).getString());
    k.value = static_cast<std::uint8_t>(s.getColumn(1).getInt());
    const std::vector<std::int32_t> points = fromBlob<std::int32_t>(s.getColumn(2));
    k.points.assign(points.begin(), points.end());
    k.brush_px = s.getColumn(3).getDouble();
    k.camera = detail::poseFromJson(nlohmann::json::parse(s.getColumn(4).getString()));
    out.push_back(std::move(k));
  }
  return out;
}

std::optional<PointLabels> annotationLabels(const SessionStore& store, std::int64_t trial_id) {
  SQLite::Statement s(detail::AnnotationSql::db(store),
                      "SELECT labels, checksum_fnv1a64 FROM annotation_labels "
                      "WHERE annotation_trial_id = ?");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  if (!s.executeStep()) return std::nullopt;
  PointLabels labels = fromBlob<std::uint8_t>(s.getColumn(0));
  if (labelsChecksum(labels) != s.getColumn(1).getString()) {
    throw Error("study database '" + SessionStore::databasePath(store.dir()) +
                "': the labels of annotation trial " + std::to_string(trial_id) +
                " do not match their checksum: the row was changed or damaged. Restore the "
                "store from a backup");
  }
  return labels;
}

namespace detail {

SQLite::Database& AnnotationSql::db(const SessionStore& store) { return *store.db_; }

void createAnnotationTrials(SQLite::Database& db, const StudyDefinition& def) {
  db.exec(kAnnotationSchema);
  SQLite::Statement q(db,
                      "INSERT INTO annotation_trials(participant_id, object_id, trial_index, "
                      "sequence, status) VALUES(?, ?, ?, ?, 'pending')");
  for (std::size_t p = 0; p < def.participants.size(); ++p) {
    const std::vector<int> order = objectOrder(def, static_cast<int>(p));
    int sequence = 0;
    for (int t = 0; t < def.trials_per_object; ++t) {
      for (int o : order) {
        q.bind(1, static_cast<int>(p + 1));
        q.bind(2, o + 1);
        q.bind(3, t);
        q.bind(4, sequence++);
        q.exec();
        q.reset();
      }
    }
  }
}

AnnotationTrialRow annotationTrial(const SessionStore& store, std::int64_t trial_id) {
  SQLite::Statement s(AnnotationSql::db(store), std::string(kTrialColumns) + "WHERE a.id = ?");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  if (!s.executeStep()) {
    throw Error("no annotation trial " + std::to_string(trial_id) + " in the study '" +
                store.dir() + "'");
  }
  return trialRow(s, store.definition().pilot);
}

void insertAnnotationScene(SessionStore& store, const AnnotationScene& scene, const Cloud& cloud,
                           const CloudGrid& grid) {
  const std::string name = "annotation_object" + std::to_string(scene.object_index + 1) + "_trial" +
                           std::to_string(scene.trial_index + 1) + ".pcd";
  const fs::path file = fs::path(store.dir()) / "clouds" / name;
  const std::string tmp = file.string() + ".tmp.pcd";
  saveCloud(tmp, cloud, grid.size() == cloud.size() ? grid : CloudGrid{});
  // The file first (durably), then the row: a crash between leaves a file the redone step
  // overwrites with the same bytes.
  writeFileDurably(file.string(), readFile(tmp));
  std::error_code ec;
  fs::remove(tmp, ec);
  SQLite::Database& db = AnnotationSql::db(store);
  inTransaction(db, SessionStore::databasePath(store.dir()), "recording an annotation scene", [&] {
    SQLite::Statement s(db,
                        "INSERT INTO annotation_scenes(object_id, trial_index, file, "
                        "checksum_fnv1a64, points, source, saliency, salient, geometric) "
                        "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, scene.object_index + 1);
    s.bind(2, scene.trial_index);
    s.bind(3, "clouds/" + name);
    s.bind(4, fileChecksum(file.string()));
    s.bind(5, static_cast<std::int64_t>(cloud.size()));
    s.bind(6, scene.source);
    bindBlob(s, 7, toBlob(scene.saliency));
    bindBlob(s, 8, toBlob(scene.salient));
    bindBlob(s, 9, toBlob(scene.geometric));
    s.exec();
  });
}

void markAnnotationStarted(SessionStore& store, std::int64_t trial_id, const std::string& kind,
                           const std::string& source) {
  SQLite::Database& db = AnnotationSql::db(store);
  inTransaction(db, SessionStore::databasePath(store.dir()), "starting an annotation trial", [&] {
    SQLite::Statement s(db,
                        "UPDATE annotation_trials SET status = 'active', subject_kind = ?, "
                        "subject_source = ? WHERE id = ? AND status = 'pending'");
    s.bind(1, kind);
    s.bind(2, source);
    s.bind(3, static_cast<std::int64_t>(trial_id));
    s.exec();
  });
}

void insertAnnotationStroke(SessionStore& store, std::int64_t trial_id,
                            const AnnotationStroke& stroke) {
  SQLite::Database& db = AnnotationSql::db(store);
  const std::vector<std::int32_t> points(stroke.points.begin(), stroke.points.end());
  inTransaction(db, SessionStore::databasePath(store.dir()), "recording a stroke", [&] {
    SQLite::Statement s(db,
                        "INSERT INTO annotation_strokes(annotation_trial_id, session_id, kind, "
                        "value, points, point_count, brush_px, camera_json, wall_time, mono_ns) "
                        "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    bindSession(s, 2, store);
    s.bind(3, toString(stroke.kind));
    s.bind(4, static_cast<int>(stroke.value));
    bindBlob(s, 5, toBlob(points));
    s.bind(6, static_cast<std::int64_t>(points.size()));
    s.bind(7, stroke.brush_px);
    s.bind(8, poseToJson(stroke.camera).dump());
    s.bind(9, wallClockNow());
    s.bind(10, static_cast<std::int64_t>(monotonicNowNs()));
    s.exec();
  });
}

void insertAnnotationLabels(SessionStore& store, std::int64_t trial_id, const PointLabels& labels) {
  SQLite::Database& db = AnnotationSql::db(store);
  std::int64_t painted = 0;
  for (std::uint8_t l : labels) painted += l ? 1 : 0;
  inTransaction(db, SessionStore::databasePath(store.dir()), "recording the labels", [&] {
    SQLite::Statement s(db,
                        "INSERT INTO annotation_labels(annotation_trial_id, session_id, labels, "
                        "painted, checksum_fnv1a64, wall_time) VALUES(?, ?, ?, ?, ?, ?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    bindSession(s, 2, store);
    bindBlob(s, 3, toBlob(labels));
    s.bind(4, painted);
    s.bind(5, labelsChecksum(labels));
    s.bind(6, wallClockNow());
    s.exec();
    db.exec("UPDATE annotation_trials SET status = 'done' WHERE id = " + std::to_string(trial_id));
  });
}

}  // namespace detail
}  // namespace palpate::study

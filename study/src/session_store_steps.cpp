// Session store: the trial steps (each one transaction with its event) and the reads of a trial's
// current attempt.

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>

#include <SQLiteCpp/SQLiteCpp.h>

#include "palpate/core/error.h"
#include "palpate/study/session_store.h"
#include "store_internal.h"
#include "study_util.h"

namespace palpate::study {

namespace fs = std::filesystem;
using detail::rethrowSqlite;

namespace detail {

void inTransaction(SQLite::Database& db, const std::string& path, const std::string& doing,
                   const std::function<void()>& body) {
  try {
    SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
    body();
    tx.commit();
  } catch (const SQLite::Exception& e) {
    rethrowSqlite(e, path, doing);
  }
}

void bindReal(SQLite::Statement& s, int index, double v) {
  if (std::isfinite(v)) {
    s.bind(index, v);
  } else {
    s.bind(index);
  }
}

double realOrNaN(const SQLite::Column& c) {
  return c.isNull() ? std::numeric_limits<double>::quiet_NaN() : c.getDouble();
}

std::string matrixBlob(const Eigen::MatrixXd& m) {
  const PadGeometry g;
  PALPATE_CHECK(m.rows() == g.rows && m.cols() == g.cols,
                "pressure image must be " << g.rows << "x" << g.cols);
  std::string out(sizeof(double) * m.size(), '\0');
  std::size_t k = 0;
  for (int r = 0; r < m.rows(); ++r) {  // row-major, little-endian IEEE doubles (x86-64)
    for (int c = 0; c < m.cols(); ++c) {
      const double v = m(r, c);
      std::memcpy(&out[k], &v, sizeof v);
      k += sizeof v;
    }
  }
  return out;
}

Eigen::MatrixXd blobMatrix(const SQLite::Column& c) {
  Eigen::MatrixXd m(PadGeometry{}.rows, PadGeometry{}.cols);
  const std::size_t expected = sizeof(double) * m.size();
  if (static_cast<std::size_t>(c.getBytes()) != expected) {
    throw Error("study database: a stored pressure image has the wrong size");
  }
  const auto* p = static_cast<const char*>(c.getBlob());
  std::size_t k = 0;
  for (int r = 0; r < m.rows(); ++r) {
    for (int col = 0; col < m.cols(); ++col) {
      std::memcpy(&m(r, col), p + k, sizeof(double));
      k += sizeof(double);
    }
  }
  return m;
}

std::string pointsBlob(const std::vector<Eigen::Vector3d>& points) {
  std::string out(sizeof(double) * 3 * points.size(), '\0');
  if (!points.empty()) std::memcpy(&out[0], points.data()->data(), out.size());
  return out;
}

std::vector<Eigen::Vector3d> blobPoints(const SQLite::Column& c) {
  const std::size_t bytes = static_cast<std::size_t>(c.getBytes());
  if (bytes % (3 * sizeof(double)) != 0) {
    throw Error("study database: stored contact points are malformed");
  }
  std::vector<Eigen::Vector3d> pts(bytes / (3 * sizeof(double)));
  if (bytes) std::memcpy(pts.data()->data(), c.getBlob(), bytes);
  return pts;
}

// FNV-1a 64 over everything a probe row records, in column order; a changed byte anywhere in
// the row (a damaged page, a hand edit) no longer matches.
std::string probeChecksum(int grasp_id, bool ok, const std::string& fault,
                          const std::string& fault_step, double width_m,
                          const std::array<const std::string*, 4>& blobs) {
  std::uint64_t h = detail::fnv1a64(&grasp_id, sizeof grasp_id);
  const unsigned char ok_byte = ok ? 1 : 0;
  h = detail::fnv1a64(&ok_byte, 1, h);
  h = detail::fnv1a64Sized(fault, h);
  h = detail::fnv1a64Sized(fault_step, h);
  h = detail::fnv1a64Real(width_m, h);
  for (const std::string* blob : blobs) h = detail::fnv1a64Sized(*blob, h);
  return detail::hex64(h);
}

std::string columnBytes(const SQLite::Column& c) {
  return std::string(static_cast<const char*>(c.getBlob()), static_cast<std::size_t>(c.getBytes()));
}

}  // namespace detail

using detail::bindReal;
using detail::blobMatrix;
using detail::blobPoints;
using detail::columnBytes;
using detail::inTransaction;
using detail::matrixBlob;
using detail::pointsBlob;
using detail::probeChecksum;
using detail::realOrNaN;

std::int64_t SessionStore::insertEvent(std::int64_t trial_id, const std::string& kind, int grasp_id,
                                       const nlohmann::json& payload) {
  SQLite::Statement s(*db_,
                      "INSERT INTO events(session_id, trial_id, kind, grasp_id, payload_json, "
                      "wall_time, mono_ns) VALUES(?, ?, ?, ?, ?, ?, ?)");
  if (session_id_ > 0) {
    s.bind(1, static_cast<std::int64_t>(session_id_));
  } else {
    s.bind(1);
  }
  if (trial_id > 0) {
    s.bind(2, static_cast<std::int64_t>(trial_id));
  } else {
    s.bind(2);
  }
  s.bind(3, kind);
  if (grasp_id >= 0) {
    s.bind(4, grasp_id);
  } else {
    s.bind(4);
  }
  s.bind(5, payload.dump());
  s.bind(6, detail::wallClockNow());
  s.bind(7, static_cast<std::int64_t>(detail::monotonicNowNs()));
  s.exec();
  return db_->getLastInsertRowid();
}

std::vector<ParticipantRow> SessionStore::participants() const {
  std::vector<ParticipantRow> out;
  SQLite::Statement s(*db_,
                      "SELECT id, position, code, kind, script, pilot FROM participants "
                      "ORDER BY position");
  while (s.executeStep()) {
    ParticipantRow p;
    p.id = s.getColumn(0).getInt64();
    p.index = s.getColumn(1).getInt();
    p.code = s.getColumn(2).getString();
    p.kind = s.getColumn(3).getString();
    p.script = s.getColumn(4).getString();
    p.pilot = s.getColumn(5).getInt() != 0;
    out.push_back(p);
  }
  return out;
}

namespace {
const char* kTrialSelect =
    "SELECT t.id, t.participant_id, p.code, p.position, o.position, o.name, t.trial_index, "
    "t.sequence, t.seed, t.step, t.status, t.skip_reason, t.capture_attempt, t.n_a, "
    "t.subject_kind, t.subject_source FROM trials t JOIN participants p ON p.id = "
    "t.participant_id JOIN objects o ON o.id = t.object_id ";

TrialRow readTrial(SQLite::Statement& s) {
  TrialRow t;
  t.id = s.getColumn(0).getInt64();
  t.participant_id = s.getColumn(1).getInt64();
  t.participant = s.getColumn(2).getString();
  t.participant_index = s.getColumn(3).getInt();
  t.object_index = s.getColumn(4).getInt();
  t.object = s.getColumn(5).getString();
  t.trial_index = s.getColumn(6).getInt();
  t.sequence = s.getColumn(7).getInt();
  t.seed = static_cast<std::uint64_t>(s.getColumn(8).getInt64());
  t.step = trialStepFromString(s.getColumn(9).getString());
  t.status = trialStatusFromString(s.getColumn(10).getString());
  t.skip_reason = s.getColumn(11).getString();
  t.capture_attempt = s.getColumn(12).getInt();
  t.n_a = s.getColumn(13).getInt();
  t.subject_kind = s.getColumn(14).getString();
  t.subject_source = s.getColumn(15).getString();
  return t;
}
}  // namespace

std::vector<TrialRow> SessionStore::trials() const {
  std::vector<TrialRow> out;
  SQLite::Statement s(*db_, std::string(kTrialSelect) + "ORDER BY p.position, t.sequence");
  while (s.executeStep()) out.push_back(readTrial(s));
  return out;
}

TrialRow SessionStore::trial(std::int64_t trial_id) const {
  SQLite::Statement s(*db_, std::string(kTrialSelect) + "WHERE t.id = ?");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  if (!s.executeStep()) throw Error("no trial " + std::to_string(trial_id) + " in this study");
  return readTrial(s);
}

void SessionStore::startTrial(std::int64_t trial_id, const std::string& subject_kind,
                              const std::string& subject_source) {
  inTransaction(*db_, databasePath(dir_), "starting a trial", [&] {
    SQLite::Statement s(*db_,
                        "UPDATE trials SET status = 'active', subject_kind = ?, "
                        "subject_source = ? WHERE id = ? AND status = 'pending'");
    s.bind(1, subject_kind);
    s.bind(2, subject_source);
    s.bind(3, static_cast<std::int64_t>(trial_id));
    if (s.exec() != 1) throw Error("trial " + std::to_string(trial_id) + " is not pending");
    insertEvent(trial_id, "trial_start", -1,
                {{"subject_kind", subject_kind}, {"subject_source", subject_source}});
  });
}

StoredCapture SessionStore::commitCapture(std::int64_t trial_id,
                                          const std::string& temporary_cloud_file,
                                          std::size_t points, const Pose& base_from_camera,
                                          const std::string& source) {
  const TrialRow t = trial(trial_id);
  PALPATE_CHECK(t.step == TrialStep::kCapture, "commitCapture at step " << toString(t.step));
  StoredCapture c;
  c.attempt = t.capture_attempt;
  const std::string name =
      "trial" + std::to_string(trial_id) + "_capture" + std::to_string(c.attempt) + ".pcd";
  c.file = (fs::path(dir_) / "clouds" / name).lexically_normal().string();
  c.checksum = detail::fileChecksum(temporary_cloud_file);
  c.points = points;
  c.base_from_camera = base_from_camera;
  c.source = source;
  // The file first (durably), then the row that refers to it: a crash in between leaves an
  // unreferenced file that the redone step overwrites with the same bytes.
  detail::writeFileDurably(c.file, detail::readFile(temporary_cloud_file));
  std::error_code ec;
  fs::remove(temporary_cloud_file, ec);
  inTransaction(*db_, databasePath(dir_), "recording the capture", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO clouds(trial_id, attempt, file, checksum_fnv1a64, points, "
                        "base_from_camera_json, source) VALUES(?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    s.bind(2, c.attempt);
    s.bind(3, "clouds/" + name);  // relative: the store folder can be moved
    s.bind(4, c.checksum);
    s.bind(5, static_cast<std::int64_t>(points));
    s.bind(6, detail::poseToJson(base_from_camera).dump());
    s.bind(7, source);
    s.exec();
    c.cloud_id = db_->getLastInsertRowid();
    db_->exec("UPDATE trials SET step = 'pool' WHERE id = " + std::to_string(trial_id));
    insertEvent(trial_id, "capture", -1,
                {{"cloud_id", c.cloud_id},
                 {"attempt", c.attempt},
                 {"points", points},
                 {"checksum_fnv1a64", c.checksum},
                 {"source", source}});
  });
  return c;
}

std::int64_t SessionStore::commitPool(std::int64_t trial_id, std::int64_t cloud_id,
                                      const GraspPool& pool) {
  std::int64_t pool_id = 0;
  std::set<int> ids;
  for (const auto& g : pool.grasps) {
    if (!ids.insert(g.id).second) {
      throw Error("grasp pool: id " + std::to_string(g.id) +
                  " appears twice; the backend must give unique ids");
    }
  }
  inTransaction(*db_, databasePath(dir_), "recording the grasp pool", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO pools(trial_id, cloud_id, sampled, feasible, kept, time_ms) "
                        "VALUES(?, ?, ?, ?, ?, ?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    s.bind(2, static_cast<std::int64_t>(cloud_id));
    s.bind(3, static_cast<std::int64_t>(pool.stats.sampled));
    s.bind(4, static_cast<std::int64_t>(pool.stats.feasible));
    s.bind(5, static_cast<std::int64_t>(pool.stats.kept));
    s.bind(6, pool.stats.time_ms);
    s.exec();
    pool_id = db_->getLastInsertRowid();
    SQLite::Statement g(*db_,
                        "INSERT INTO pool_grasps VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                        "?, ?)");
    for (const Grasp& grasp : pool.grasps) {
      const Eigen::Vector3d p = grasp.position();
      const Eigen::Quaterniond q = grasp.quaternion().normalized();
      int i = 1;
      g.bind(i++, static_cast<std::int64_t>(pool_id));
      g.bind(i++, grasp.id);
      g.bind(i++, p.x());
      g.bind(i++, p.y());
      g.bind(i++, p.z());
      g.bind(i++, q.w());
      g.bind(i++, q.x());
      g.bind(i++, q.y());
      g.bind(i++, q.z());
      g.bind(i++, grasp.width);
      g.bind(i++, grasp.scores.score);
      g.bind(i++, grasp.scores.antipodal);
      g.bind(i++, grasp.scores.approach_angle);
      g.bind(i++, grasp.scores.config_distance);
      g.bind(i++, grasp.reachable ? 1 : 0);
      g.bind(i++, grasp.scores.pad_coverage);
      g.exec();
      g.reset();
    }
    db_->exec("UPDATE trials SET step = 'select' WHERE id = " + std::to_string(trial_id));
    insertEvent(trial_id, "pool", -1,
                {{"pool_id", pool_id},
                 {"grasps", pool.grasps.size()},
                 {"sampled", pool.stats.sampled},
                 {"feasible", pool.stats.feasible}});
  });
  return pool_id;
}

void SessionStore::commitSelections(std::int64_t trial_id, std::int64_t pool_id,
                                    const std::vector<StoredSelection>& selections) {
  int n_a = -1;
  for (const auto& s : selections) {
    if (s.condition == "algorithm") n_a = static_cast<int>(s.grasp_ids.size());
  }
  PALPATE_CHECK(n_a >= 1, "commitSelections needs a non-empty algorithm set");
  inTransaction(*db_, databasePath(dir_), "recording the selections", [&] {
    nlohmann::json sizes = nlohmann::json::object();
    for (const auto& sel : selections) {
      SQLite::Statement s(*db_,
                          "INSERT INTO selections(trial_id, pool_id, condition, details_json) "
                          "VALUES(?, ?, ?, ?)");
      s.bind(1, static_cast<std::int64_t>(trial_id));
      s.bind(2, static_cast<std::int64_t>(pool_id));
      s.bind(3, sel.condition);
      s.bind(4, sel.details.dump());
      s.exec();
      const std::int64_t sid = db_->getLastInsertRowid();
      SQLite::Statement g(*db_, "INSERT INTO selection_grasps VALUES(?, ?, ?, ?)");
      for (std::size_t r = 0; r < sel.grasp_ids.size(); ++r) {
        g.bind(1, static_cast<std::int64_t>(sid));
        g.bind(2, static_cast<int>(r));
        g.bind(3, static_cast<std::int64_t>(pool_id));
        g.bind(4, sel.grasp_ids[r]);
        g.exec();
        g.reset();
      }
      sizes[sel.condition] = sel.grasp_ids.size();
    }
    SQLite::Statement u(*db_, "UPDATE trials SET step = 'subject', n_a = ? WHERE id = ?");
    u.bind(1, n_a);
    u.bind(2, static_cast<std::int64_t>(trial_id));
    u.exec();
    insertEvent(trial_id, "selection", -1, {{"pool_id", pool_id}, {"sizes", sizes}});
    // What the subject is told (paper IV): only n_a, never the algorithm's picks.
    insertEvent(trial_id, "selection_start", -1, {{"n_a", n_a}});
  });
}

void SessionStore::addSubjectEvent(std::int64_t trial_id, SubjectEventKind kind, int grasp_id,
                                   const nlohmann::json& payload) {
  if (kind == SubjectEventKind::kRedo || kind == SubjectEventKind::kConfirm) {
    throw InternalError(std::string("addSubjectEvent: '") + toString(kind) +
                        "' is not stored as such; record the re-applied select / deselect, or "
                        "call confirmHuman");
  }
  inTransaction(*db_, databasePath(dir_), std::string("recording '") + toString(kind) + "'",
                [&] { insertEvent(trial_id, toString(kind), grasp_id, payload); });
}

void SessionStore::confirmHuman(std::int64_t trial_id, const std::vector<int>& picks) {
  const TrialRow t = trial(trial_id);
  if (t.step != TrialStep::kSubject) {
    throw Error("trial " + std::to_string(trial_id) + " is not waiting for the subject (step " +
                toString(t.step) + "); nothing was written");
  }
  const std::set<int> distinct(picks.begin(), picks.end());
  if (static_cast<int>(picks.size()) != t.n_a || distinct.size() != picks.size()) {
    throw Error("the subject confirmed " + std::to_string(picks.size()) +
                " grasp(s) but must pick exactly n_a = " + std::to_string(t.n_a) +
                " distinct grasps from the pool; select or deselect and confirm again. Nothing "
                "was written");
  }
  const auto pool_id = currentPoolId(trial_id);
  PALPATE_CHECK(pool_id.has_value(), "subject step without a pool");
  const GraspPool p = pool(*pool_id);
  std::set<int> pool_ids;
  for (const auto& g : p.grasps) pool_ids.insert(g.id);
  for (int id : picks) {
    if (!pool_ids.count(id)) {
      throw Error("the subject picked grasp " + std::to_string(id) +
                  ", which is not in this trial's pool; nothing was written");
    }
  }
  inTransaction(*db_, databasePath(dir_), "recording the subject's confirmation", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO selections(trial_id, pool_id, condition, details_json) "
                        "VALUES(?, ?, 'human', ?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    s.bind(2, static_cast<std::int64_t>(*pool_id));
    s.bind(3, nlohmann::json({{"subject_kind", t.subject_kind}}).dump());
    s.exec();
    const std::int64_t sid = db_->getLastInsertRowid();
    SQLite::Statement g(*db_, "INSERT INTO selection_grasps VALUES(?, ?, ?, ?)");
    for (std::size_t r = 0; r < picks.size(); ++r) {
      g.bind(1, static_cast<std::int64_t>(sid));
      g.bind(2, static_cast<int>(r));
      g.bind(3, static_cast<std::int64_t>(*pool_id));
      g.bind(4, picks[r]);
      g.exec();
      g.reset();
    }
    db_->exec("UPDATE trials SET step = 'execute' WHERE id = " + std::to_string(trial_id));
    insertEvent(trial_id, "confirm", -1, {{"grasp_ids", picks}});
  });
}

void SessionStore::commitProbe(std::int64_t trial_id, const ProbeResult& probe) {
  const auto pool_id = currentPoolId(trial_id);
  PALPATE_CHECK(pool_id.has_value(), "probe without a pool");
  inTransaction(*db_, databasePath(dir_), "recording a probe", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO probes(trial_id, pool_id, grasp_id, ok, fault, fault_step, "
                        "width_m, pad0_pressure_kpa, pad1_pressure_kpa, pad0_contacts, "
                        "pad1_contacts, checksum_fnv1a64) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                        "?)");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    s.bind(2, static_cast<std::int64_t>(*pool_id));
    s.bind(3, probe.grasp_id);
    s.bind(4, probe.ok ? 1 : 0);
    s.bind(5, probe.fault);
    s.bind(6, probe.fault_step);
    bindReal(s, 7, probe.width_m);
    const std::string p0 = matrixBlob(probe.pads[0].pressure_kpa);
    const std::string p1 = matrixBlob(probe.pads[1].pressure_kpa);
    const std::string c0 = pointsBlob(probe.pads[0].contact_points);
    const std::string c1 = pointsBlob(probe.pads[1].contact_points);
    s.bind(8, p0.data(), static_cast<int>(p0.size()));
    s.bind(9, p1.data(), static_cast<int>(p1.size()));
    s.bind(10, c0.data(), static_cast<int>(c0.size()));
    s.bind(11, c1.data(), static_cast<int>(c1.size()));
    s.bind(12, probeChecksum(probe.grasp_id, probe.ok, probe.fault, probe.fault_step, probe.width_m,
                             {&p0, &p1, &c0, &c1}));
    s.exec();
    const std::int64_t probe_id = db_->getLastInsertRowid();
    insertEvent(trial_id, "probe", probe.grasp_id, {{"probe_id", probe_id}, {"ok", probe.ok}});
    if (!probe.ok) {
      insertEvent(trial_id, "device_fault", probe.grasp_id,
                  {{"probe_id", probe_id}, {"fault", probe.fault}, {"step", probe.fault_step}});
    }
  });
}

void SessionStore::setStep(std::int64_t trial_id, TrialStep step) {
  inTransaction(*db_, databasePath(dir_), "advancing the trial", [&] {
    SQLite::Statement s(*db_, "UPDATE trials SET step = ? WHERE id = ?");
    s.bind(1, toString(step));
    s.bind(2, static_cast<std::int64_t>(trial_id));
    s.exec();
    if (step == TrialStep::kMetrics) insertEvent(trial_id, "execution_done", -1, {});
  });
}

namespace {
void bindMatch(SQLite::Statement& s, int first, const MatchMetrics& m) {
  int i = first;
  s.bind(i++, m.grasp_id);
  s.bind(i++, m.reference_grasp_id);
  bindReal(s, i++, m.position_error_m);
  bindReal(s, i++, m.orientation_error_phi);
  bindReal(s, i++, m.orientation_error_geodesic_rad);
  bindReal(s, i++, m.orientation_error_jaw_symmetric_rad);
  bindReal(s, i++, m.cosine_similarity);
  bindReal(s, i++, m.entropy_bits);
  bindReal(s, i++, m.reference_entropy_bits);
  s.bind(i++, m.missing_reason);
}
}  // namespace

void SessionStore::commitMetrics(std::int64_t trial_id, const std::vector<MetricRow>& metrics,
                                 const std::vector<AgreementRow>& agreement) {
  inTransaction(*db_, databasePath(dir_), "recording the metrics", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO metrics(trial_id, condition, grasp_id, human_grasp_id, "
                        "position_error_m, orientation_error_phi, orientation_error_geodesic_rad, "
                        "orientation_error_jaw_symmetric_rad, cosine_similarity, entropy_bits, "
                        "human_entropy_bits, missing_reason) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, "
                        "?, ?, ?)");
    for (const auto& row : metrics) {
      s.bind(1, static_cast<std::int64_t>(trial_id));
      s.bind(2, row.condition);
      bindMatch(s, 3, row.m);
      s.exec();
      s.reset();
    }
    SQLite::Statement a(*db_,
                        "INSERT INTO agreement(trial_id, reference_trial_id, grasp_id, "
                        "reference_grasp_id, position_error_m, orientation_error_phi, "
                        "orientation_error_geodesic_rad, orientation_error_jaw_symmetric_rad, "
                        "cosine_similarity, entropy_bits, reference_entropy_bits, "
                        "missing_reason) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& row : agreement) {
      a.bind(1, static_cast<std::int64_t>(trial_id));
      a.bind(2, static_cast<std::int64_t>(row.reference_trial_id));
      bindMatch(a, 3, row.m);
      a.exec();
      a.reset();
    }
    db_->exec("UPDATE trials SET step = 'done', status = 'done' WHERE id = " +
              std::to_string(trial_id));
    insertEvent(trial_id, "metrics", -1,
                {{"rows", metrics.size()}, {"agreement_rows", agreement.size()}});
    insertEvent(trial_id, "trial_done", -1, {});
  });
  checkpoint();
}

void SessionStore::pauseTrial(std::int64_t trial_id, const std::string& reason) {
  inTransaction(*db_, databasePath(dir_), "pausing", [&] {
    SQLite::Statement s(*db_,
                        "UPDATE trials SET status = 'paused' WHERE id = ? AND status = 'active'");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    if (s.exec() != 1) throw Error("only an active trial can be paused");
    insertEvent(trial_id, "pause", -1, {{"reason", reason}});
  });
}

void SessionStore::resumeTrial(std::int64_t trial_id) {
  inTransaction(*db_, databasePath(dir_), "resuming", [&] {
    SQLite::Statement s(*db_,
                        "UPDATE trials SET status = 'active' WHERE id = ? AND status = 'paused'");
    s.bind(1, static_cast<std::int64_t>(trial_id));
    if (s.exec() != 1) throw Error("only a paused trial can be resumed");
    insertEvent(trial_id, "resume", -1, {});
  });
}

void SessionStore::redoCapture(std::int64_t trial_id, const std::string& reason) {
  const TrialRow t = trial(trial_id);
  if (t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped ||
      t.step >= TrialStep::kExecute) {
    throw Error("trial " + std::to_string(trial_id) + " is past its selection (step " +
                toString(t.step) + "); its capture cannot be redone. Skip it instead");
  }
  inTransaction(*db_, databasePath(dir_), "redoing the capture", [&] {
    const std::string id = std::to_string(trial_id);
    db_->exec("UPDATE clouds SET superseded = 1 WHERE trial_id = " + id);
    db_->exec("UPDATE pools SET superseded = 1 WHERE trial_id = " + id);
    db_->exec(
        "UPDATE trials SET step = 'capture', n_a = 0, capture_attempt = capture_attempt "
        "+ 1, status = CASE status WHEN 'pending' THEN 'active' ELSE status END "
        "WHERE id = " +
        id);
    insertEvent(trial_id, "redo_capture", -1,
                {{"reason", reason}, {"attempt", t.capture_attempt + 1}});
  });
}

void SessionStore::skipTrial(std::int64_t trial_id, const std::string& reason) {
  if (reason.empty()) throw Error("skipping a trial needs a reason (it goes into the record)");
  const TrialRow t = trial(trial_id);
  if (t.status == TrialStatus::kDone) {
    throw Error("trial " + std::to_string(trial_id) + " is done; it cannot be skipped");
  }
  inTransaction(*db_, databasePath(dir_), "skipping the trial", [&] {
    SQLite::Statement s(*db_, "UPDATE trials SET status = 'skipped', skip_reason = ? WHERE id = ?");
    s.bind(1, reason);
    s.bind(2, static_cast<std::int64_t>(trial_id));
    s.exec();
    insertEvent(trial_id, "skip", -1, {{"reason", reason}, {"step", toString(t.step)}});
  });
  checkpoint();
}

void SessionStore::recordFault(std::int64_t trial_id, const std::string& fault) {
  inTransaction(*db_, databasePath(dir_), "recording a device fault", [&] {
    insertEvent(trial_id, "device_fault", -1, {{"fault", fault}});
  });
}

void SessionStore::recordSubjectModeChange(std::int64_t trial_id, bool left, int picks) {
  const TrialRow t = trial(trial_id);
  if (t.step != TrialStep::kSubject || t.status != TrialStatus::kActive) {
    throw Error("trial " + std::to_string(trial_id) + " is not waiting for the subject (step " +
                toString(t.step) + ", " + toString(t.status) +
                "); leaving subject mode is recorded only during a selection");
  }
  // A pause / resume of the selection (the trial's status stays active): kinds the schema has,
  // told apart from the trial's own pauses by the payload's "deviation".
  const char* deviation = left ? "subject_mode_left" : "subject_mode_returned";
  inTransaction(*db_, databasePath(dir_), std::string("recording '") + deviation + "'", [&] {
    insertEvent(trial_id, left ? "pause" : "resume", -1,
                {{"deviation", deviation}, {"picks", picks}});
  });
}

std::optional<StoredCapture> SessionStore::currentCapture(std::int64_t trial_id) const {
  SQLite::Statement s(*db_,
                      "SELECT id, attempt, file, checksum_fnv1a64, points, base_from_camera_json, "
                      "source FROM clouds WHERE trial_id = ? AND superseded = 0");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  if (!s.executeStep()) return std::nullopt;
  StoredCapture c;
  c.cloud_id = s.getColumn(0).getInt64();
  c.attempt = s.getColumn(1).getInt();
  c.file = (fs::path(dir_) / s.getColumn(2).getString()).lexically_normal().string();
  c.checksum = s.getColumn(3).getString();
  c.points = static_cast<std::size_t>(s.getColumn(4).getInt64());
  c.base_from_camera = detail::poseFromJson(nlohmann::json::parse(s.getColumn(5).getString()));
  c.source = s.getColumn(6).getString();
  return c;
}

std::optional<std::int64_t> SessionStore::currentPoolId(std::int64_t trial_id) const {
  SQLite::Statement s(*db_, "SELECT id FROM pools WHERE trial_id = ? AND superseded = 0");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  if (!s.executeStep()) return std::nullopt;
  return s.getColumn(0).getInt64();
}

GraspPool SessionStore::pool(std::int64_t pool_id) const {
  GraspPool pool;
  SQLite::Statement st(*db_, "SELECT sampled, feasible, kept, time_ms FROM pools WHERE id = ?");
  st.bind(1, static_cast<std::int64_t>(pool_id));
  if (!st.executeStep()) throw Error("no grasp pool " + std::to_string(pool_id));
  pool.stats.sampled = static_cast<std::size_t>(st.getColumn(0).getInt64());
  pool.stats.feasible = static_cast<std::size_t>(st.getColumn(1).getInt64());
  pool.stats.kept = static_cast<std::size_t>(st.getColumn(2).getInt64());
  pool.stats.time_ms = st.getColumn(3).getDouble();
  SQLite::Statement s(*db_, "SELECT * FROM pool_grasps WHERE pool_id = ? ORDER BY grasp_id");
  s.bind(1, static_cast<std::int64_t>(pool_id));
  while (s.executeStep()) {
    Grasp g;
    g.id = s.getColumn(1).getInt();
    const Eigen::Quaterniond q(s.getColumn(5).getDouble(), s.getColumn(6).getDouble(),
                               s.getColumn(7).getDouble(), s.getColumn(8).getDouble());
    g.frame = Pose::Identity();
    g.frame.linear() = q.toRotationMatrix();
    g.frame.translation() = Eigen::Vector3d(s.getColumn(2).getDouble(), s.getColumn(3).getDouble(),
                                            s.getColumn(4).getDouble());
    g.width = s.getColumn(9).getDouble();
    g.scores.score = s.getColumn(10).getDouble();
    g.scores.antipodal = s.getColumn(11).getDouble();
    g.scores.approach_angle = s.getColumn(12).getDouble();
    g.scores.config_distance = s.getColumn(13).getDouble();
    g.reachable = s.getColumn(14).getInt() != 0;
    // Schema 2 rows (a store opened read-only is not migrated) have no pad coverage: 0.
    g.scores.pad_coverage = s.getColumnCount() > 15 ? s.getColumn(15).getDouble() : 0.0;
    g.source = GraspSource::kPool;
    pool.grasps.push_back(g);
  }
  return pool;
}

std::vector<StoredSelection> SessionStore::selections(std::int64_t trial_id) const {
  std::vector<StoredSelection> out;
  const auto pool_id = currentPoolId(trial_id);
  if (!pool_id) return out;
  SQLite::Statement s(*db_,
                      "SELECT id, condition, details_json FROM selections WHERE pool_id = ? "
                      "ORDER BY id");
  s.bind(1, static_cast<std::int64_t>(*pool_id));
  while (s.executeStep()) {
    StoredSelection sel;
    const std::int64_t sid = s.getColumn(0).getInt64();
    sel.condition = s.getColumn(1).getString();
    sel.details = nlohmann::json::parse(s.getColumn(2).getString());
    SQLite::Statement g(*db_,
                        "SELECT grasp_id FROM selection_grasps WHERE selection_id = ? ORDER BY "
                        "rank");
    g.bind(1, static_cast<std::int64_t>(sid));
    while (g.executeStep()) sel.grasp_ids.push_back(g.getColumn(0).getInt());
    out.push_back(std::move(sel));
  }
  return out;
}

std::vector<std::pair<SubjectEventKind, int>> SessionStore::subjectEvents(
    std::int64_t trial_id) const {
  // Events after the latest selection_start (a redone capture starts a new selection).
  SQLite::Statement s(*db_,
                      "SELECT kind, COALESCE(grasp_id, -1) FROM events WHERE trial_id = ?1 AND "
                      "id > (SELECT COALESCE(MAX(id), 0) FROM events WHERE trial_id = ?1 AND "
                      "kind = 'selection_start') AND kind IN ('select', 'deselect', 'undo', "
                      "'view_change') ORDER BY id");
  s.bind(1, static_cast<std::int64_t>(trial_id));
  std::vector<std::pair<SubjectEventKind, int>> out;
  while (s.executeStep()) {
    const std::string kind = s.getColumn(0).getString();
    SubjectEventKind k = SubjectEventKind::kViewChange;
    if (kind == "select") k = SubjectEventKind::kSelect;
    if (kind == "deselect") k = SubjectEventKind::kDeselect;
    if (kind == "undo") k = SubjectEventKind::kUndo;
    out.emplace_back(k, s.getColumn(1).getInt());
  }
  return out;
}

std::vector<EventRow> SessionStore::events(const std::string& kind, std::int64_t trial_id) const {
  SQLite::Statement s(*db_,
                      "SELECT id, COALESCE(trial_id, 0), kind, COALESCE(grasp_id, -1), "
                      "payload_json FROM events WHERE kind = ?1 AND (?2 = 0 OR trial_id = ?2) "
                      "ORDER BY id");
  s.bind(1, kind);
  s.bind(2, static_cast<std::int64_t>(trial_id));
  std::vector<EventRow> out;
  while (s.executeStep()) {
    EventRow e;
    e.id = s.getColumn(0).getInt64();
    e.trial_id = s.getColumn(1).getInt64();
    e.kind = s.getColumn(2).getString();
    e.grasp_id = s.getColumn(3).getInt();
    const SQLite::Column payload = s.getColumn(4);
    if (!payload.isNull()) e.payload = nlohmann::json::parse(payload.getString());
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<ProbeResult> SessionStore::probes(std::int64_t trial_id) const {
  std::vector<ProbeResult> out;
  const auto pool_id = currentPoolId(trial_id);
  if (!pool_id) return out;
  // Schema 1 rows (a store opened read-only is not migrated) have no checksum.
  SQLite::Statement s(*db_, std::string("SELECT grasp_id, ok, fault, fault_step, width_m, "
                                        "pad0_pressure_kpa, pad1_pressure_kpa, pad0_contacts, "
                                        "pad1_contacts, ") +
                                (schema_ >= 2 ? "checksum_fnv1a64" : "''") +
                                " FROM probes WHERE pool_id = ? ORDER BY id");
  s.bind(1, static_cast<std::int64_t>(*pool_id));
  while (s.executeStep()) {
    const std::string stored = s.getColumn(9).getString();
    if (!stored.empty()) {
      const std::string b0 = columnBytes(s.getColumn(5)), b1 = columnBytes(s.getColumn(6)),
                        b2 = columnBytes(s.getColumn(7)), b3 = columnBytes(s.getColumn(8));
      const std::string sum = probeChecksum(s.getColumn(0).getInt(), s.getColumn(1).getInt() != 0,
                                            s.getColumn(2).getString(), s.getColumn(3).getString(),
                                            realOrNaN(s.getColumn(4)), {&b0, &b1, &b2, &b3});
      if (sum != stored) {
        throw Error("study database '" + databasePath(dir_) + "': the stored probe of grasp " +
                    std::to_string(s.getColumn(0).getInt()) + " in trial " +
                    std::to_string(trial_id) + " does not match its checksum (" + sum + " vs " +
                    stored +
                    " recorded): the row was changed or damaged. Restore the store from a "
                    "backup; do not write to it");
      }
    }
    ProbeResult p;
    p.grasp_id = s.getColumn(0).getInt();
    p.ok = s.getColumn(1).getInt() != 0;
    p.fault = s.getColumn(2).getString();
    p.fault_step = s.getColumn(3).getString();
    p.width_m = realOrNaN(s.getColumn(4));
    p.pads[0].pressure_kpa = blobMatrix(s.getColumn(5));
    p.pads[1].pressure_kpa = blobMatrix(s.getColumn(6));
    p.pads[0].contact_points = blobPoints(s.getColumn(7));
    p.pads[1].contact_points = blobPoints(s.getColumn(8));
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace palpate::study

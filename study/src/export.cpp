#include "palpate/study/export.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "number_text.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/version.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/subject_record.h"
#include "store_internal.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

using detail::num;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string cell(const SqlValue& v) {
  if (std::holds_alternative<std::nullptr_t>(v)) return "";
  if (std::holds_alternative<std::int64_t>(v)) return std::to_string(std::get<std::int64_t>(v));
  if (std::holds_alternative<double>(v)) return num(std::get<double>(v));
  return csvField(std::get<std::string>(v));
}

class CsvWriter {
 public:
  // The rows are kept until close(), which writes the file atomically (safe_files.h).
  CsvWriter(const std::string& path, const std::vector<std::string>& header) : path_(path) {
    row(header);
  }
  void row(const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) out_ << (i ? "," : "") << fields[i];
    out_ << "\n";
  }
  void close() { writeTextAtomically(path_, out_.str()); }

 private:
  std::string path_;
  std::ostringstream out_;
};

void writeText(const std::string& path, const std::string& text) {
  writeTextAtomically(path, text);
}

void ensureDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error("cannot create the output folder '" + dir + "': " + ec.message());
  }
}

std::vector<std::string> recordFields(const MetricRecord& r) {
  return {csvField(r.participant),
          r.subject_kind,
          r.pilot ? "1" : "0",
          csvField(r.object),
          csvField(r.abbreviation),
          std::to_string(r.object_position),
          std::to_string(r.trial),
          csvField(r.condition),
          std::to_string(r.grasp_id),
          std::to_string(r.human_grasp_id),
          num(r.position_error_m),
          num(r.orientation_error_phi),
          num(r.orientation_error_geodesic_rad),
          num(r.orientation_error_jaw_symmetric_rad),
          num(r.cosine_similarity),
          num(r.entropy_bits),
          num(r.human_entropy_bits),
          csvField(r.missing_reason)};
}

const std::vector<std::string> kRecordHeader{"participant",
                                             "subject_kind",
                                             "pilot",
                                             "object",
                                             "abbreviation",
                                             "object_position",
                                             "trial",
                                             "condition",
                                             "grasp_id",
                                             "human_grasp_id",
                                             "position_error_m",
                                             "orientation_error_phi",
                                             "orientation_error_geodesic_rad",
                                             "orientation_error_jaw_symmetric_rad",
                                             "cosine_similarity",
                                             "entropy_bits",
                                             "human_entropy_bits",
                                             "missing_reason"};

const char* kReadme = R"(# Palpate study export

Tidy CSV (one row per observation; empty field = missing, NA in R / NaN in pandas; numbers
with 17 significant digits). Units are in the column names: _m metres, _rad radians, _kpa
kilopascal, _bits bits. Poses are in the robot base frame; quaternions (qw, qx, qy, qz).
Trials are 1-based. `subject_kind` is who picked: "human" (GUI) or "scripted" (headless runs;
left out of human analyses unless asked).

- trials.csv: one row per trial (participant x object x trial): status (pending, active,
  paused, done, skipped), step (next protocol step), skip_reason, n_a (the algorithm's set size,
  the number the subject had to pick), capture_attempt, seed, the current cloud file (relative
  to the store) with its FNV-1a 64 checksum and point count, protocol_deviation (empty, or when
  the operator took the view from the subject during the selection and handed it back; the
  pause and resume events in events.csv whose payload has "deviation": "subject_mode_left" /
  "subject_mode_returned").
- grasps.csv: one row per grasp per set: set = pool (every pool grasp, rank -1) or the
  algorithm / random / top_ranked / human selections (rank = order in the set); pad_coverage =
  the fraction of the pad area facing object points at the planned pose.
- probes.csv: one row per executed grasp: sets it belongs to, ok / fault / fault_step, the
  gripper width at the squeeze, per pad the peak and mean pressure and the number of contact
  points.
- oracle_probes.csv: trials picked by the informativeness oracle (scripted:oracle) only: its
  own probe of every pool grasp (kept apart from probes.csv): ok / fault, GLCM entropy (paper
  eq. 5-6) of each pad and their mean, contact taxels per pad and the contact area.
- taxels.csv: every taxel of every probe: pad (0, 1), row (0-9, along the 30 mm side), col
  (0-17, along the 55 mm side), pressure_kpa.
- metrics.csv: one row per compared grasp of each condition: its nearest human grasp,
  position error, orientation error phi (paper eq. 3), geodesic and jaw-symmetric angles, cosine
  similarity of the two probes' tactile descriptors (eq. 4), GLCM entropies (eq. 5-6) of the
  compared and the human probe, missing_reason when a value is missing.
- agreement.csv: the same, between participants: participant = reference, condition =
  participant:OTHER (OTHER's picks matched to the reference's on the same object and trial).
- events.csv: every recorded event (selection, deselection, undo, view change with the camera
  pose, confirm, pause, resume, device fault, step completions) with wall-clock (UTC) and
  monotonic (ns) timestamps.
- study.json: the same data as JSON, with the study's provenance (definition, seed, backend,
  method parameters, software version and git revision of every session).
)";

// A trial's protocol deviations (subject_record.h) for trials.csv and study.json.
std::string deviationText(const SessionStore& store, std::int64_t trial_id) {
  return describeDeviations(protocolDeviations(store, trial_id));
}
nlohmann::json deviationsJson(const SessionStore& store, std::int64_t trial_id) {
  nlohmann::json out = nlohmann::json::array();
  for (const ProtocolDeviation& d : protocolDeviations(store, trial_id)) {
    out.push_back({{"kind", "subject_mode_left_during_selection"},
                   {"left_at", d.left_at},
                   {"returned_at", d.returned_at.empty() ? nlohmann::json(nullptr)
                                                         : nlohmann::json(d.returned_at)},
                   {"picks_at_leave", d.picks_at_leave}});
  }
  return out;
}

}  // namespace

namespace {

// The per-trial tables of the export (docs/study.md "Exports"), one row per trial, grasp, probe,
// oracle probe and taxel, written by exportTrial.
struct TrialTables {
  CsvWriter trials, grasps, probes, oracle, taxels;
  explicit TrialTables(const std::function<std::string(const char*)>& path)
      : trials(path("trials.csv"),
               {"participant", "subject_kind", "pilot", "object", "abbreviation", "trial",
                "sequence", "status", "step", "skip_reason", "n_a", "capture_attempt", "seed",
                "cloud_file", "cloud_checksum_fnv1a64", "cloud_points", "protocol_deviation"}),
        grasps(path("grasps.csv"), {"participant",
                                    "object",
                                    "trial",
                                    "set",
                                    "rank",
                                    "grasp_id",
                                    "x_m",
                                    "y_m",
                                    "z_m",
                                    "qw",
                                    "qx",
                                    "qy",
                                    "qz",
                                    "width_m",
                                    "score",
                                    "antipodal",
                                    "approach_angle_rad",
                                    "config_distance_rad",
                                    "reachable",
                                    "pad_coverage"}),
        probes(path("probes.csv"),
               {"participant", "object", "trial", "grasp_id", "sets", "ok", "fault", "fault_step",
                "width_m", "pad0_peak_kpa", "pad0_mean_kpa", "pad0_contacts", "pad1_peak_kpa",
                "pad1_mean_kpa", "pad1_contacts"}),
        oracle(path("oracle_probes.csv"),
               {"participant", "object", "trial", "grasp_id", "ok", "fault", "entropy_bits",
                "pad0_entropy_bits", "pad1_entropy_bits", "pad0_contact_taxels",
                "pad1_contact_taxels", "contact_area_m2"}),
        taxels(path("taxels.csv"), {"participant", "object", "trial", "grasp_id", "pad", "row",
                                    "col", "pressure_kpa"}) {}
  void close() {
    trials.close();
    grasps.close();
    probes.close();
    taxels.close();
    oracle.close();
  }
};

// What one trial's rows share: who, which object, which trial (1-based).
struct TrialKey {
  std::string participant, object, trial;
};

// The trial's row of trials.csv and its entry of study.json without pool, sets and probes.
nlohmann::json trialRecord(const SessionStore& store, const TrialRow& t, const std::string& abbr,
                           bool pilot, CsvWriter& tw) {
  const auto capture = store.currentCapture(t.id);
  std::string rel_file;
  if (capture) rel_file = fs::relative(capture->file, store.dir()).string();
  tw.row({csvField(t.participant), t.subject_kind, pilot ? "1" : "0", csvField(t.object),
          csvField(abbr), std::to_string(t.trial_index + 1), std::to_string(t.sequence),
          toString(t.status), toString(t.step), csvField(t.skip_reason), std::to_string(t.n_a),
          std::to_string(t.capture_attempt), std::to_string(t.seed), csvField(rel_file),
          capture ? capture->checksum : "", capture ? std::to_string(capture->points) : "",
          csvField(deviationText(store, t.id))});
  nlohmann::json tj = {{"participant", t.participant},       {"subject_kind", t.subject_kind},
                       {"subject_source", t.subject_source}, {"object", t.object},
                       {"trial", t.trial_index + 1},         {"sequence", t.sequence},
                       {"status", toString(t.status)},       {"step", toString(t.step)},
                       {"skip_reason", t.skip_reason},       {"n_a", t.n_a},
                       {"seed", std::to_string(t.seed)}};
  tj["protocol_deviations"] = deviationsJson(store, t.id);
  return tj;
}

void graspRow(const TrialKey& k, const std::string& set, int rank, const Grasp& g, CsvWriter& gw) {
  const Eigen::Vector3d p = g.position();
  const Eigen::Quaterniond q = g.quaternion();
  gw.row({csvField(k.participant),
          csvField(k.object),
          k.trial,
          set,
          std::to_string(rank),
          std::to_string(g.id),
          num(p.x()),
          num(p.y()),
          num(p.z()),
          num(q.w()),
          num(q.x()),
          num(q.y()),
          num(q.z()),
          num(g.width),
          num(g.scores.score),
          num(g.scores.antipodal),
          num(g.scores.approach_angle),
          num(g.scores.config_distance),
          g.reachable ? "1" : "0",
          num(g.scores.pad_coverage)});
}

// The pool's and every set's rows of grasps.csv; the sets and pool entries of study.json; the
// sets each grasp belongs to.
std::map<int, std::vector<std::string>> exportPoolAndSets(const SessionStore& store,
                                                          const TrialRow& t, std::int64_t pool_id,
                                                          const TrialKey& k, CsvWriter& gw,
                                                          nlohmann::json& tj,
                                                          ExportSummary& summary) {
  const GraspPool pool = store.pool(pool_id);
  std::map<int, const Grasp*> by_id;
  for (const auto& g : pool.grasps) by_id[g.id] = &g;
  for (const auto& g : pool.grasps) graspRow(k, "pool", -1, g, gw);
  summary.grasps += pool.grasps.size();
  std::map<int, std::vector<std::string>> sets_of;
  nlohmann::json sets_json = nlohmann::json::object();
  for (const auto& sel : store.selections(t.id)) {
    for (std::size_t r = 0; r < sel.grasp_ids.size(); ++r) {
      graspRow(k, sel.condition, static_cast<int>(r), *by_id.at(sel.grasp_ids[r]), gw);
      ++summary.grasps;
      sets_of[sel.grasp_ids[r]].push_back(sel.condition);
    }
    sets_json[sel.condition] = {{"grasp_ids", sel.grasp_ids}, {"details", sel.details}};
  }
  tj["sets"] = sets_json;
  tj["pool"] = {{"grasps", pool.grasps.size()},
                {"sampled", pool.stats.sampled},
                {"feasible", pool.stats.feasible}};
  return sets_of;
}

// One probe's row of probes.csv, its taxels' rows and its entry of study.json.
nlohmann::json probeRecord(const ProbeResult& pr, const std::string& sets, const TrialKey& k,
                           TrialTables& tables) {
  std::vector<std::string> f{csvField(k.participant),
                             csvField(k.object),
                             k.trial,
                             std::to_string(pr.grasp_id),
                             sets,
                             pr.ok ? "1" : "0",
                             csvField(pr.fault),
                             csvField(pr.fault_step),
                             num(pr.width_m)};
  nlohmann::json pj = {{"grasp_id", pr.grasp_id},
                       {"ok", pr.ok},
                       {"fault", pr.fault},
                       {"width_m", std::isfinite(pr.width_m) ? nlohmann::json(pr.width_m)
                                                             : nlohmann::json(nullptr)}};
  for (int pad = 0; pad < 2; ++pad) {
    const auto& m = pr.pads[pad].pressure_kpa;
    f.push_back(num(pr.ok ? m.maxCoeff() : kNaN));
    f.push_back(num(pr.ok ? m.mean() : kNaN));
    f.push_back(std::to_string(pr.pads[pad].contact_points.size()));
    pj["pad" + std::to_string(pad) + "_peak_kpa"] = pr.ok ? m.maxCoeff() : 0.0;
    if (!pr.ok) continue;
    for (int r = 0; r < m.rows(); ++r) {
      for (int c = 0; c < m.cols(); ++c) {
        tables.taxels.row({csvField(k.participant), csvField(k.object), k.trial,
                           std::to_string(pr.grasp_id), std::to_string(pad), std::to_string(r),
                           std::to_string(c), num(m(r, c))});
      }
    }
  }
  tables.probes.row(f);
  return pj;
}

// Every row of one trial in the tables; its entry of study.json.
nlohmann::json exportTrial(const SessionStore& store, const TrialRow& t, const std::string& abbr,
                           bool pilot, TrialTables& tables, ExportSummary& summary) {
  ++summary.trials;
  const TrialKey k{t.participant, t.object, std::to_string(t.trial_index + 1)};
  nlohmann::json tj = trialRecord(store, t, abbr, pilot, tables.trials);
  const auto pool_id = store.currentPoolId(t.id);
  if (!pool_id) return tj;
  const auto sets_of = exportPoolAndSets(store, t, *pool_id, k, tables.grasps, tj, summary);
  nlohmann::json probes_json = nlohmann::json::array();
  for (const auto& pr : store.probes(t.id)) {
    ++summary.probes;
    std::string sets;
    if (const auto it = sets_of.find(pr.grasp_id); it != sets_of.end()) {
      for (const auto& s : it->second) sets += (sets.empty() ? "" : ";") + s;
    }
    probes_json.push_back(probeRecord(pr, sets, k, tables));
  }
  tj["probes"] = probes_json;
  for (const OracleProbe& op : store.oracleProbes(t.id)) {
    tables.oracle.row({csvField(k.participant), csvField(k.object), k.trial,
                       std::to_string(op.grasp_id), op.ok ? "1" : "0", csvField(op.fault),
                       num(op.entropy_bits), num(op.pad_entropy_bits[0]),
                       num(op.pad_entropy_bits[1]), std::to_string(op.contact_taxels[0]),
                       std::to_string(op.contact_taxels[1]), num(op.contact_area_m2)});
  }
  return tj;
}

// events.csv: every event of the store, in order. Returns the count.
std::size_t exportEvents(const SessionStore& store, const std::string& file) {
  CsvWriter ew(file, {"event_id", "participant", "object", "trial", "kind", "grasp_id",
                      "payload_json", "wall_time", "mono_ns"});
  const SqlTable ev = detail::StoreSql::query(
      store,
      "SELECT e.id, p.code, o.name, t.trial_index + 1, e.kind, e.grasp_id, e.payload_json, "
      "e.wall_time, e.mono_ns FROM events e LEFT JOIN trials t ON t.id = e.trial_id LEFT JOIN "
      "participants p ON p.id = t.participant_id LEFT JOIN objects o ON o.id = t.object_id "
      "ORDER BY e.id");
  std::size_t n = 0;
  for (const auto& row : ev.rows) {
    std::vector<std::string> f;
    for (const auto& v : row) f.push_back(cell(v));
    ew.row(f);
    ++n;
  }
  ew.close();
  return n;
}

// A query's rows as JSON objects keyed by column (NULL as null).
nlohmann::json tableJson(const SessionStore& store, const std::string& sql) {
  const SqlTable t = detail::StoreSql::query(store, sql);
  nlohmann::json a = nlohmann::json::array();
  for (const auto& row : t.rows) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::visit(
          [&](const auto& v) {
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, std::nullptr_t>) {
              o[t.columns[c]] = nullptr;
            } else {
              o[t.columns[c]] = v;
            }
          },
          row[c]);
    }
    a.push_back(o);
  }
  return a;
}

nlohmann::json metricsJson(const std::vector<MetricRecord>& metrics) {
  auto opt = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : metrics) {
    out.push_back(
        {{"participant", r.participant},
         {"subject_kind", r.subject_kind},
         {"object", r.object},
         {"trial", r.trial},
         {"condition", r.condition},
         {"grasp_id", r.grasp_id},
         {"human_grasp_id", r.human_grasp_id},
         {"position_error_m", opt(r.position_error_m)},
         {"orientation_error_phi", opt(r.orientation_error_phi)},
         {"orientation_error_geodesic_rad", opt(r.orientation_error_geodesic_rad)},
         {"orientation_error_jaw_symmetric_rad", opt(r.orientation_error_jaw_symmetric_rad)},
         {"cosine_similarity", opt(r.cosine_similarity)},
         {"entropy_bits", opt(r.entropy_bits)},
         {"human_entropy_bits", opt(r.human_entropy_bits)},
         {"missing_reason", r.missing_reason}});
  }
  return out;
}

}  // namespace

ExportSummary exportStudy(const SessionStore& store, const std::string& out_dir) {
  ensureDir(out_dir);
  ExportSummary summary;
  const std::function<std::string(const char*)> path = [&](const char* name) {
    const std::string p = fs::absolute(fs::path(out_dir) / name).string();
    summary.files.push_back(p);
    return p;
  };
  const auto objects = loadObjectColumns(store);
  std::map<std::string, bool> pilot;
  for (const auto& p : store.participants()) pilot[p.code] = p.pilot;

  nlohmann::json trials_json = nlohmann::json::array();
  {
    TrialTables tables(path);
    for (const TrialRow& t : store.trials()) {
      trials_json.push_back(exportTrial(store, t, objects.at(t.object_index).abbreviation,
                                        pilot[t.participant], tables, summary));
    }
    tables.close();
  }

  const auto metrics = loadMetricRecords(store);
  const auto agreement = loadAgreementRecords(store);
  for (const auto& [name, records] :
       {std::make_pair("metrics.csv", &metrics), std::make_pair("agreement.csv", &agreement)}) {
    CsvWriter w(path(name), kRecordHeader);
    for (const auto& r : *records) w.row(recordFields(r));
    w.close();
  }
  summary.metrics = metrics.size();
  summary.events = exportEvents(store, path("events.csv"));

  nlohmann::json study = {
      {"exported_by", std::string("palpate ") + kVersion},
      {"schema_version", store.schemaVersion()},
      {"study", tableJson(store, "SELECT * FROM studies")},
      {"sessions", tableJson(store, "SELECT * FROM sessions ORDER BY id")},
      {"objects", tableJson(store,
                            "SELECT position, name, abbreviation, mesh, capture FROM "
                            "objects ORDER BY position")},
      {"participants", tableJson(store,
                                 "SELECT position, code, kind, script, pilot, "
                                 "object_order_json FROM participants ORDER BY position")},
      {"trials", trials_json},
      {"metrics", metricsJson(metrics)}};
  writeText(path("study.json"), study.dump(1) + "\n");
  writeText(path("README.md"), kReadme);
  const AnnotationExportSummary annotations = exportAnnotations(store, out_dir);  // if any
  summary.files.insert(summary.files.end(), annotations.files.begin(), annotations.files.end());
  return summary;
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  throw Error("CSV has no column '" + name + "'");
}

CsvTable readCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  CsvTable t;
  std::vector<std::string> row;
  std::string f;
  bool quoted = false, any = false;
  auto endRow = [&] {
    row.push_back(f);
    f.clear();
    if (t.header.empty()) {
      t.header = row;
    } else {
      if (row.size() != t.header.size()) {
        throw Error("'" + path + "': row " + std::to_string(t.rows.size() + 2) + " has " +
                    std::to_string(row.size()) + " fields, the header " +
                    std::to_string(t.header.size()));
      }
      t.rows.push_back(row);
    }
    row.clear();
    any = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        f += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        f += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(f);
      f.clear();
      any = true;
    } else if (c == '\n') {
      endRow();
    } else if (c != '\r') {
      f += c;
      any = true;
    }
  }
  if (any || !f.empty()) endRow();
  return t;
}

std::vector<MetricRecord> importMetricsCsv(const std::string& path) {
  const CsvTable t = readCsv(path);
  auto col = [&](const char* name) { return t.column(name); };
  const int participant = col("participant"), kind = col("subject_kind"), pilot = col("pilot"),
            object = col("object"), abbr = col("abbreviation"), pos = col("object_position"),
            trial = col("trial"), cond = col("condition"), gid = col("grasp_id"),
            hid = col("human_grasp_id"), pe = col("position_error_m"),
            phi = col("orientation_error_phi"), geo = col("orientation_error_geodesic_rad"),
            jaw = col("orientation_error_jaw_symmetric_rad"), cs = col("cosine_similarity"),
            ent = col("entropy_bits"), hent = col("human_entropy_bits"),
            miss = col("missing_reason");
  auto real = [](const std::string& s) { return s.empty() ? kNaN : std::stod(s); };
  std::vector<MetricRecord> out;
  for (const auto& r : t.rows) {
    MetricRecord m;
    m.participant = r[participant];
    m.subject_kind = r[kind];
    m.pilot = r[pilot] == "1";
    m.object = r[object];
    m.abbreviation = r[abbr];
    m.object_position = std::stoi(r[pos]);
    m.trial = std::stoi(r[trial]);
    m.condition = r[cond];
    m.grasp_id = std::stoi(r[gid]);
    m.human_grasp_id = std::stoi(r[hid]);
    m.position_error_m = real(r[pe]);
    m.orientation_error_phi = real(r[phi]);
    m.orientation_error_geodesic_rad = real(r[geo]);
    m.orientation_error_jaw_symmetric_rad = real(r[jaw]);
    m.cosine_similarity = real(r[cs]);
    m.entropy_bits = real(r[ent]);
    m.human_entropy_bits = real(r[hent]);
    m.missing_reason = r[miss];
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace palpate::study

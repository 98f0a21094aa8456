// palpate study report: Table I in the paper's layout, Fig. 7 data, inter-participant agreement.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "number_text.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/version.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/export.h"
#include "palpate/study/informativeness.h"
#include "palpate/study/subject_record.h"
#include "store_internal.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

using detail::fixed;
using detail::num;

// Trials whose selection was interrupted (the operator took the view from the subject), with the
// times; every trial, included in the tables or not (subject_record.h).
void writeDeviations(std::ostream& md, const SessionStore& store) {
  md << "\n## Protocol deviations\n\n";
  const std::vector<ProtocolDeviation> all = protocolDeviations(store);
  if (all.empty()) {
    md << "None: no subject's selection was interrupted.\n";
    return;
  }
  md << "The operator left subject mode while the subject was still picking (the subject's "
        "unfinished picks were hidden from the operator's view).\n\n| participant | object | "
        "trial | left at (UTC) | picks then | handed back at (UTC) "
        "|\n|---|---|---:|---|---:|---|\n";
  for (const ProtocolDeviation& d : all) {
    const TrialRow t = store.trial(d.trial_id);
    md << "| " << t.participant << " | " << t.object << " | " << t.trial_index + 1 << " | "
       << d.left_at << " | " << d.picks_at_leave << " | "
       << (d.returned_at.empty() ? std::string("not handed back") : d.returned_at) << " |\n";
  }
}

void writeFile(const std::string& path, const std::string& text) {
  writeTextAtomically(path, text);
}

// When the filters left every metric row out: how many each filter took and the flag that
// includes them ("" otherwise).
std::string allLeftOutNote(const std::vector<MetricRecord>& records,
                           const AnalysisOptions& options) {
  std::size_t used = 0, scripted = 0, pilot = 0;
  for (const auto& r : records) {
    if (includedInAnalysis(r, options)) {
      ++used;
      continue;
    }
    scripted += r.subject_kind != "human" && !options.include_scripted;
    pilot += r.pilot && !options.include_pilot;
  }
  if (used > 0 || records.empty()) return "";
  std::string flags;
  if (scripted) flags += "--include-scripted";
  if (pilot) flags += std::string(flags.empty() ? "" : " ") + "--include-pilot";
  return "**Every metric row was left out by the report's filters** (" + std::to_string(scripted) +
         " of scripted participants, " + std::to_string(pilot) +
         " of pilot data; a row can be both), so the tables below are empty: run 'palpate study "
         "report' with " +
         flags + " to include them.\n\n";
}

// table1.csv, fig7.csv and agreement.csv: tidy, one row per cell (columns in their headers).
std::string tableOneCsv(const TableOne& table, const std::vector<ObjectColumn>& objects) {
  std::ostringstream t1;
  t1 << "condition,object,abbreviation,trial,participants,grasps,position_error_m,"
        "orientation_error_phi,orientation_error_geodesic_rad,"
        "orientation_error_jaw_symmetric_rad\n";
  for (const auto& c : table.cells) {
    std::string abbr;
    for (const auto& o : objects) {
      if (o.name == c.object) abbr = o.abbreviation;
    }
    t1 << c.condition << "," << csvField(c.object) << "," << csvField(abbr) << "," << c.trial << ","
       << c.participants << "," << c.grasps << "," << num(c.position_error_m) << ","
       << num(c.orientation_error_phi) << "," << num(c.orientation_error_geodesic_rad) << ","
       << num(c.orientation_error_jaw_symmetric_rad) << "\n";
  }
  return t1.str();
}

std::string fig7Csv(const std::vector<Fig7Row>& fig7) {
  std::ostringstream f7;
  f7 << "condition,object,trial,quantity,n,missing,mean,standard_error\n";
  for (const auto& r : fig7) {
    f7 << r.condition << "," << csvField(r.object) << "," << r.trial << "," << r.quantity << ","
       << r.n << "," << r.missing << "," << num(r.mean) << "," << num(r.standard_error) << "\n";
  }
  return f7.str();
}

std::string agreementCsv(const std::vector<AgreementCell>& agreement) {
  std::ostringstream ag;
  ag << "reference,other,object,trial,grasps,position_error_m,orientation_error_phi,"
        "orientation_error_geodesic_rad\n";
  for (const auto& a : agreement) {
    ag << csvField(a.reference) << "," << csvField(a.other) << "," << csvField(a.object) << ","
       << a.trial << "," << a.grasps << "," << num(a.position_error_m) << ","
       << num(a.orientation_error_phi) << "," << num(a.orientation_error_geodesic_rad) << "\n";
  }
  return ag.str();
}

// Table I as in the paper: objects as columns, (metric, condition, trial) as rows.
void tableOneMarkdown(std::ostream& md, const TableOne& table,
                      const std::vector<ObjectColumn>& objects, int trials, bool people,
                      const std::string& who) {
  md << "## Table I\n\nAverage distance between each compared grasp and its nearest "
     << (people ? "human-selected" : "reference") << " grasp, per object and trial: position "
     << "error (m) and orientation error phi (rad, paper eq. 3); mean over the participants' "
        "per-trial averages.\n\n";
  md << "| | " << (people ? std::string("Human baseline") : who) << " vs. |";
  for (const auto& o : objects) md << " " << o.abbreviation << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < objects.size(); ++i) md << "---:|";
  md << "\n";
  const std::pair<const char*, const char*> metrics[] = {
      {"position_error_m", "Position error (m)"},
      {"orientation_error_phi", "Orientation error (phi)"},
      {"orientation_error_geodesic_rad", "Orientation error (geodesic, rad)"}};
  for (const auto& [key, label] : metrics) {
    bool first = true;
    for (const auto& cond : table.conditions) {
      const auto row = table.row(cond, key);
      for (int t = 1; t <= trials; ++t) {
        md << "| " << (first ? label : "") << " | " << conditionLabel(cond) << " (trial " << t
           << ") |";
        first = false;
        for (std::size_t o = 0; o < objects.size(); ++o) {
          md << " " << fixed(row[o * trials + (t - 1)], key[0] == 'p' ? 4 : 3) << " |";
        }
        md << "\n";
      }
    }
  }
  if (table.cells.empty()) {
    md << "\nNo trial is included yet (finished trials of human, non-pilot participants; use "
          "--include-scripted / --include-pilot for others).\n";
  }
}

// Fig. 7's data: the cosine per trial, the entropy per object and trial.
void fig7Markdown(std::ostream& md, const std::vector<Fig7Row>& fig7, bool people,
                  const std::string& who) {
  md << "\n## Fig. 7 data\n\nCosine similarity of the tactile descriptors of matched grasp "
        "pairs (mean ± SE over pairs), all objects per trial:\n\n| condition | trial | n | "
        "missing | cosine similarity |\n|---|---:|---:|---:|---|\n";
  for (const auto& r : fig7) {
    if (!r.object.empty() || r.quantity != "cosine_similarity") continue;
    md << "| " << conditionLabel(r.condition) << " | " << r.trial << " | " << r.n << " | "
       << r.missing << " | " << fixed(r.mean, 3) << " ± " << fixed(r.standard_error, 3) << " |\n";
  }
  md << "\nTactile image entropy (bits, mean ± SE over matched pairs), per object: the "
        "condition's probes vs the matched "
     << (people ? "human" : "reference") << " probes (" << who
     << ").\n\n| condition | object | trial | condition entropy | "
     << (people ? std::string("human") : who) << " entropy |\n|---|---|---:|---|---|\n";
  for (const auto& r : fig7) {
    if (r.object.empty() || r.quantity != "entropy_bits") continue;
    const Fig7Row* h = nullptr;
    for (const auto& q : fig7) {
      if (q.condition == r.condition && q.object == r.object && q.trial == r.trial &&
          q.quantity == "human_entropy_bits") {
        h = &q;
      }
    }
    md << "| " << conditionLabel(r.condition) << " | " << r.object << " | " << r.trial << " | "
       << fixed(r.mean, 3) << " ± " << fixed(r.standard_error, 3) << " | "
       << (h ? fixed(h->mean, 3) + " ± " + fixed(h->standard_error, 3) : std::string("–"))
       << " |\n";
  }
}

void informativenessMarkdown(std::ostream& md, const InformativenessReport& info) {
  md << "\n## Informativeness relative to chance\n\n";
  if (info.empty()) {
    md << "No included trial was picked by the informativeness oracle (`--participant "
          "scripted:oracle` on the simulator), so there is no chance and no best-possible "
          "level to place the conditions between.\n";
  } else {
    md << "On the " << info.trials.size() << " trials picked by the oracle (which probed every "
       << "pool grasp): each condition's mean probe entropy x per trial, as (x - chance) / "
          "(oracle - chance), chance = the pool's mean entropy, oracle = the oracle's n_a "
          "grasps' mean; 0 = chance, 1 = the best possible set. Mean over trials with a "
          "bootstrap 95% interval.\n\n| condition | trials | mean entropy (bits) | normalized "
          "informativeness | 95% interval |\n|---|---:|---:|---:|---|\n";
    for (const auto& c : info.conditions) {
      md << "| " << conditionLabel(c.condition) << " | " << c.trials << " | "
         << fixed(c.mean_entropy, 3) << " | " << fixed(c.mean, 3) << " | ["
         << fixed(c.interval.lower, 3) << ", " << fixed(c.interval.upper, 3) << "] |\n";
    }
    const auto& pc = info.control;
    md << "\nPositive control, the oracle's set vs the random control, paired over " << pc.trials
       << " trials: mean entropy " << fixed(pc.oracle_entropy, 3) << " vs "
       << fixed(pc.random_entropy, 3)
       << " bits, Wilcoxon signed-rank V = " << fixed(pc.test.v_plus, 1)
       << ", p = " << num(pc.test.p_value, 3)
       << (pc.test.exact ? " (exact)" : " (normal approximation)") << ".\n";
  }
}

std::string informativenessCsv(const InformativenessReport& info) {
  std::ostringstream inf;
  inf << "participant,object,trial,pool_probes,pool_faults,chance_bits,pool_p10_bits,"
         "pool_median_bits,pool_p90_bits,oracle_bits,condition,condition_bits,normalized\n";
  for (const auto& t : info.trials) {
    for (const auto& [cond, x] : t.condition_entropy) {
      inf << csvField(t.participant) << "," << csvField(t.object) << "," << t.trial << ","
          << t.pool_probes << "," << t.pool_faults << "," << num(t.chance) << "," << num(t.pool_p10)
          << "," << num(t.pool_median) << "," << num(t.pool_p90) << "," << num(t.oracle) << ","
          << cond << "," << num(x) << "," << num(t.normalized.at(cond)) << "\n";
    }
  }
  return inf.str();
}

void agreementMarkdown(std::ostream& md, const std::vector<AgreementCell>& agreement) {
  md << "\n## Inter-participant agreement\n\n";
  if (agreement.empty()) {
    md << "Fewer than two included participants did the same trial.\n";
  } else {
    md << "The later participant's picks matched to the earlier one's (same object, trial and "
          "pose).\n\n| reference | other | object | trial | grasps | position error (m) | "
          "phi |\n|---|---|---|---:|---:|---:|---:|\n";
    for (const auto& a : agreement) {
      md << "| " << a.reference << " | " << a.other << " | " << a.object << " | " << a.trial
         << " | " << a.grasps << " | " << fixed(a.position_error_m, 4) << " | "
         << fixed(a.orientation_error_phi, 3) << " |\n";
    }
  }
}

void naMarkdown(std::ostream& md, const SessionStore& store) {
  // n_a per trial: the algorithm set's size after the study's cap (method.selection.max_grasps)
  // and before it, from the current (not superseded) pool's algorithm selection.
  const SqlTable na = detail::StoreSql::query(
      store,
      "SELECT p.code, o.name, t.trial_index, t.n_a, s.details_json FROM trials t "
      "JOIN participants p ON p.id = t.participant_id JOIN objects o ON o.id = t.object_id "
      "JOIN pools pl ON pl.trial_id = t.id AND pl.superseded = 0 "
      "JOIN selections s ON s.pool_id = pl.id AND s.condition = 'algorithm' "
      "WHERE t.status = 'done' ORDER BY p.position, t.sequence");
  md << "\n## n_a per trial\n\n";
  if (na.rows.empty()) {
    md << "No trial with an algorithm selection has finished yet.\n";
  } else {
    md << "The algorithm set's size before and after the study's cap on n_a "
          "(method.selection.max_grasps; none = the paper's n_a), for the finished trials "
          "(an unfinished trial may still redo its capture).\n\n| participant | object | "
          "trial | n_a before cap | n_a | cap |\n|---|---|---:|---:|---:|---|\n";
    for (const auto& row : na.rows) {
      const std::int64_t n_a = std::get<std::int64_t>(row[3]);
      const auto details = nlohmann::json::parse(std::get<std::string>(row[4]), nullptr, false);
      std::string before = std::to_string(n_a), cap = "none";
      if (details.is_object() && details.contains("n_a_before_cap")) {
        before = details["n_a_before_cap"].dump();
      }
      if (details.is_object() && details.value("max_grasps", 0) > 0) {
        cap = details["max_grasps"].dump();
      }
      md << "| " << std::get<std::string>(row[0]) << " | " << std::get<std::string>(row[1]) << " | "
         << std::get<std::int64_t>(row[2]) + 1 << " | " << before << " | " << n_a << " | " << cap
         << " |\n";
    }
  }
}

}  // namespace

ReportSummary writeReport(const SessionStore& store, const std::string& out_dir,
                          const AnalysisOptions& options) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) {
    throw Error("cannot create the report folder '" + out_dir + "': " + ec.message());
  }
  ReportSummary summary;
  const auto objects = loadObjectColumns(store);
  const int trials = store.trialsPerObject();
  const std::string title = store.title();
  const auto records = loadMetricRecords(store);
  const auto agreement_records = loadAgreementRecords(store);
  summary.table = computeTableOne(records, objects, trials, options);
  const auto fig7 = computeFig7(records, objects, trials, options);
  const auto agreement = computeAgreement(agreement_records, options);
  const std::string who = participantLabel(store, options);
  const bool people = who == "Human";
  const InformativenessReport info = loadInformativeness(store, options);
  for (const auto& r : records) {
    (includedInAnalysis(r, options) ? summary.records : summary.excluded)++;
  }
  auto path = [&](const char* name) {
    const std::string p = fs::absolute(fs::path(out_dir) / name).string();
    summary.files.push_back(p);
    return p;
  };
  writeFile(path("table1.csv"), tableOneCsv(summary.table, objects));
  writeFile(path("fig7.csv"), fig7Csv(fig7));
  writeFile(path("agreement.csv"), agreementCsv(agreement));

  std::ostringstream md;
  md << "# " << title << "\n\n";
  md << "Report by palpate " << kVersion << ". Metric rows used: " << summary.records
     << "; left out: " << summary.excluded << " ("
     << (options.include_scripted ? "scripted included" : "scripted excluded") << ", "
     << (options.include_pilot ? "pilot included" : "pilot excluded") << ").\n\n";
  md << allLeftOutNote(records, options);
  if (!people) {
    md << "Reference picks: " << who << " in the subject's place, not a person.\n\n";
  }
  tableOneMarkdown(md, summary.table, objects, trials, people, who);
  fig7Markdown(md, fig7, people, who);
  informativenessMarkdown(md, info);
  if (!info.empty()) writeFile(path("informativeness.csv"), informativenessCsv(info));
  agreementMarkdown(md, agreement);
  naMarkdown(md, store);
  writeDeviations(md, store);
  md << annotationReportSection(store, options);  // "" for a study without annotation trials
  md << "\nFiles: table1.csv, fig7.csv, agreement.csv"
     << (info.empty() ? "" : ", informativeness.csv") << " (tidy; columns in their headers).\n";
  writeFile(path("report.md"), md.str());
  return summary;
}

}  // namespace palpate::study

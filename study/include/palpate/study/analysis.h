#pragma once

// Study analysis (paper IV): Table I, Fig. 7 data and inter-participant agreement, aggregated
// from the per-grasp metric rows the protocol stored (the per-grasp math is core's, through the
// backend). Works on rows read from a store or re-imported from an export's metrics.csv, so an
// analysis can be redone from the tidy files alone.

#include <string>
#include <vector>

#include "palpate/study/session_store.h"

namespace palpate::study {

// One compared grasp of one trial (a metrics or agreement table row, joined with its trial).
struct MetricRecord {
  std::string participant;   // the subject whose picks are the reference
  std::string subject_kind;  // "human" | "scripted"
  bool pilot = false;
  std::string object;
  std::string abbreviation;
  int object_position = 0;  // order in the study file (Table I column order)
  int trial = 1;            // 1-based
  std::string condition;    // "algorithm" | "random" | "top_ranked" | "participant:CODE"
  int grasp_id = -1;
  int human_grasp_id = -1;  // nearest reference grasp
  double position_error_m = 0;
  double orientation_error_phi = 0;
  double orientation_error_geodesic_rad = 0;
  double orientation_error_jaw_symmetric_rad = 0;
  double cosine_similarity = 0;
  double entropy_bits = 0;
  double human_entropy_bits = 0;
  std::string missing_reason;
};

// Metric rows of the conditions (metrics table).
std::vector<MetricRecord> loadMetricRecords(const SessionStore& store);
// Agreement rows: participant = the reference participant, condition = "participant:OTHER",
// subject_kind = "human" only when both are human.
std::vector<MetricRecord> loadAgreementRecords(const SessionStore& store);

struct AnalysisOptions {
  bool include_scripted = false;  // scripted participants are left out unless asked
  bool include_pilot = false;     // rehearsal data is left out unless asked
};
// Whether a record takes part in the analysis under `options`.
bool includedInAnalysis(const MetricRecord& record, const AnalysisOptions& options);

struct ObjectColumn {
  std::string name;
  std::string abbreviation;
};
// Objects in study-file order.
std::vector<ObjectColumn> loadObjectColumns(const SessionStore& store);

// A Table I cell: the per-trial average over the compared grasps (paper IV), then the mean over
// the participants who did that trial.
struct TableOneCell {
  std::string condition;
  std::string object;
  int trial = 1;
  std::size_t participants = 0;  // trials averaged
  std::size_t grasps = 0;
  double position_error_m = 0;
  double orientation_error_phi = 0;
  double orientation_error_geodesic_rad = 0;
  double orientation_error_jaw_symmetric_rad = 0;
};

struct TableOne {
  std::vector<ObjectColumn> objects;
  int trials = 0;
  std::vector<std::string> conditions;
  std::vector<TableOneCell> cells;  // condition, trial, object order; absent ones are omitted

  // A metric row of the table: one value per (object, trial), objects outer, trials inner
  // (NaN where no participant did the trial). metric = "position_error_m" |
  // "orientation_error_phi" | "orientation_error_geodesic_rad" |
  // "orientation_error_jaw_symmetric_rad".
  std::vector<double> row(const std::string& condition, const std::string& metric) const;
  const TableOneCell* find(const std::string& condition, const std::string& object,
                           int trial) const;
};

TableOne computeTableOne(const std::vector<MetricRecord>& records,
                         const std::vector<ObjectColumn>& objects, int trials,
                         const AnalysisOptions& options = {});

// Fig. 7: mean +- SE over matched grasp pairs. quantity = "cosine_similarity" |
// "entropy_bits" (the condition's probes) | "human_entropy_bits" (the matched human probes).
// object = "" for all objects of the trial (Fig. 7 left), else one object (middle, right).
struct Fig7Row {
  std::string condition;
  std::string object;
  int trial = 1;
  std::string quantity;
  std::size_t n = 0;
  std::size_t missing = 0;
  double mean = 0;
  double standard_error = 0;
};
std::vector<Fig7Row> computeFig7(const std::vector<MetricRecord>& records,
                                 const std::vector<ObjectColumn>& objects, int trials,
                                 const AnalysisOptions& options = {});

// What a results view shows of one compared condition against the human reference, straight
// from a store (read-only use): the objects in study-file order, trials 1..n, Table I and the
// Fig. 7 rows of every condition, and how many of the condition's metric rows went in.
struct ConditionResults {
  std::string condition;  // "algorithm" | "random" | "top_ranked"
  std::vector<ObjectColumn> objects;
  int trials = 0;
  TableOne table;
  std::vector<Fig7Row> fig7;
  std::size_t records = 0;
};
ConditionResults loadConditionResults(const SessionStore& store, const std::string& condition,
                                      const AnalysisOptions& options = {});

// Inter-participant agreement: Table I metrics of each pair of participants (reference ->
// other) per object and trial, from agreement records.
struct AgreementCell {
  std::string reference;  // participant code
  std::string other;
  std::string object;
  int trial = 1;
  std::size_t grasps = 0;
  double position_error_m = 0;
  double orientation_error_phi = 0;
  double orientation_error_geodesic_rad = 0;
};
std::vector<AgreementCell> computeAgreement(const std::vector<MetricRecord>& agreement_records,
                                            const AnalysisOptions& options = {});

// Who the reference picks came from, for tables and plots (participant_label.cpp): "Human" when
// every included finished trial was picked by a person, else "Participant (scripted: SOURCE)"
// (sources joined by ", "; a pick file by its file name), or "Participant (human and scripted:
// ...)" for a mix.
std::string participantLabel(const SessionStore& store, const AnalysisOptions& options = {});
// The same label for one trial's picks: "Human" when a person picked them, else "Participant
// (scripted: SOURCE)"; "Participant" before the subject step.
std::string participantLabel(const TrialRow& trial);
// A condition as the report's tables name it: "Ours", "Random from pool", "Top-ranked from pool"
// (any other name as it is).
std::string conditionLabel(const std::string& condition);

}  // namespace palpate::study

#pragma once

// Exports of a study store, for pandas and R (docs/method.md "Study protocol", "Command-line
// outputs"). Tidy CSV: one row per observation, a header line, RFC 4180 quoting, numbers with 17
// significant digits (they re-import to the same doubles), missing values as empty fields (NA).
//
// exportStudy(store, DIR) writes:
//   trials.csv     participant, subject_kind, pilot, object, abbreviation, trial, sequence,
//                  status, step, skip_reason, n_a, capture_attempt, seed, cloud_file,
//                  cloud_checksum_fnv1a64, cloud_points
//   grasps.csv     participant, object, trial, set (pool | algorithm | random | top_ranked |
//                  human), rank (order in the set; pool: -1), grasp_id, x_m, y_m, z_m, qw, qx,
//                  qy, qz, width_m, score, antipodal, approach_angle_rad, config_distance_rad,
//                  reachable
//   probes.csv     participant, object, trial, grasp_id, sets (';'-joined), ok, fault,
//                  fault_step, width_m, pad0_peak_kpa, pad0_mean_kpa, pad0_contacts,
//                  pad1_peak_kpa, pad1_mean_kpa, pad1_contacts
//   taxels.csv     participant, object, trial, grasp_id, pad, row, col, pressure_kpa
//   metrics.csv    participant, subject_kind, pilot, object, abbreviation, object_position,
//                  trial, condition, grasp_id, human_grasp_id, position_error_m,
//                  orientation_error_phi, orientation_error_geodesic_rad,
//                  orientation_error_jaw_symmetric_rad, cosine_similarity, entropy_bits,
//                  human_entropy_bits, missing_reason
//   agreement.csv  the same columns as metrics.csv; participant = the reference participant,
//                  condition = "participant:OTHER"
//   events.csv     event_id, participant, object, trial, kind, grasp_id, payload_json,
//                  wall_time, mono_ns
//   study.json     provenance (study row, sessions), participants, trials with their sets,
//                  probes (summary) and metrics
//   README.md      these column descriptions

#include <string>
#include <vector>

#include "palpate/study/analysis.h"
#include "palpate/study/session_store.h"

namespace palpate::study {

struct ExportSummary {
  std::vector<std::string> files;  // written, absolute
  std::size_t trials = 0, grasps = 0, probes = 0, metrics = 0, events = 0;
};
ExportSummary exportStudy(const SessionStore& store, const std::string& out_dir);

// palpate study report: table1.csv (condition, object, abbreviation, trial, participants,
// grasps, position_error_m, orientation_error_phi, orientation_error_geodesic_rad,
// orientation_error_jaw_symmetric_rad), fig7.csv (condition, object ("" = all), trial,
// quantity, n, missing, mean, standard_error), agreement.csv (reference, other, object, trial,
// grasps, position_error_m, orientation_error_phi, orientation_error_geodesic_rad), report.md.
struct ReportSummary {
  std::vector<std::string> files;
  TableOne table;
  std::size_t records = 0;   // metric rows used
  std::size_t excluded = 0;  // rows left out (scripted / pilot)
};
ReportSummary writeReport(const SessionStore& store, const std::string& out_dir,
                          const AnalysisOptions& options = {});

// A CSV file as header + rows of fields. Throws palpate::Error on a missing file or a ragged row.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // throws when absent
};
CsvTable readCsv(const std::string& path);

// metrics.csv / agreement.csv back into records (empty fields -> NaN).
std::vector<MetricRecord> importMetricsCsv(const std::string& path);

}  // namespace palpate::study

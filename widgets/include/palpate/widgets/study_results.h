#pragma once

#include <string>
#include <vector>

#include "palpate/study/analysis.h"
#include "palpate/study/session_store.h"
#include "palpate/widgets/comparison_plots.h"

namespace palpate::widgets {

// The study's analysis (computeTableOne, computeFig7) in the shape the comparison
// widgets draw: one compared condition against the human reference, objects in study-file order,
// trials 1..n. Cells nobody did are NaN ("-" / no bar).
Table1Data table1FromStudy(const study::TableOne& table, const std::string& condition);
// Every condition of the table, each labelled as the CLI report labels it
// (study::conditionLabel: "Ours", "Random from pool", "Top-ranked from pool"), in the table's
// condition order.
Table1Data table1AllConditions(const study::TableOne& table);
Fig7Data fig7FromStudy(const std::vector<study::Fig7Row>& rows,
                       const std::vector<study::ObjectColumn>& objects, int trials,
                       const std::string& condition);

// Both, from study::loadConditionResults on a store (read-only use): Table I of every
// condition, Fig. 7 of `condition`.
struct StudyResults {
  Table1Data table1;
  Fig7Data fig7;
  std::size_t records = 0;  // metric rows that went in
};
StudyResults loadStudyResults(const study::SessionStore& store, const std::string& condition,
                              const study::AnalysisOptions& options = {});

// What `palpate study report` adds when the GUI is built: Fig. 7 as fig7_cosine.* and
// fig7_entropy_trial<N>.* (png, pdf, svg) in `dir`, and a "Plots" section appended to
// dir/report.md when it exists. Headless: creates an offscreen QApplication when none runs (no X
// display needed). Returns the files written. Throws palpate::Error as writeFig7Plots does.
std::vector<std::string> writeStudyPlots(const study::SessionStore& store, const std::string& dir,
                                         const study::AnalysisOptions& options = {},
                                         const std::string& condition = "algorithm");

}  // namespace palpate::widgets

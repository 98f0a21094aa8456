#pragma once

// `palpate study sweep-report DIR --out R` (docs/analysis.md "Sweeps"): every combination's
// results (sweep.h) side by side, one table per metric (R/<metric>.csv), the data of one plot per
// metric and varied key (drawn by the GUI library's writeSweepPlots when it is built), the study's
// own values marked, a sentence per condition on whether the sign and the interval of its
// normalized informativeness change across the sweep, and every missing or unfinished
// combination listed (R/sweep_report.md). Deterministic: the same results give the same bytes,
// whichever shards computed them.

#include <string>
#include <vector>

#include "palpate/study/sweep.h"

namespace palpate::study {

// One metric against one varied key, the other keys at the study's value (or, when the study's
// value is not among a key's values, at that key's first value: `fixed` says which).
struct SweepPlotSeries {
  std::string condition;
  std::vector<double> y, lower, upper;  // per x; NaN where missing; lower/upper NaN: no bar
};
struct SweepPlot {
  std::string metric;                 // file stem: "normalized_informativeness", ...
  std::string metric_label;           // axis title
  std::string key;                    // the varied key
  std::vector<std::string> x_labels;  // the key's values as written
  std::vector<double> x;              // numeric values (index when a value is not a number)
  int default_index = -1;             // the study's value among x, -1 when not swept
  std::string fixed;                  // "other keys at ..." (for the caption)
  std::vector<SweepPlotSeries> series;
};

struct SweepReport {
  std::vector<std::string> files;  // written into the output folder
  std::vector<SweepPlot> plots;
  std::size_t combinations = 0, finished = 0;
  std::vector<std::string> missing;  // "NAME: why", in plan order
};

// Reads DIR/sweep.json and DIR/results/*.json (stores read-only for the progress of unfinished
// ones) and writes sweep_report.md and the CSV tables into `out`. Throws palpate::Error for a
// folder that is not a sweep.
SweepReport writeSweepReport(const std::string& dir, const std::string& out);

}  // namespace palpate::study

#pragma once

#include <string>
#include <vector>

#include "palpate/study/sweep_report.h"

namespace palpate::widgets {

// What `palpate study sweep-report` draws when the GUI is built: one plot per metric and varied
// key (study::SweepPlot), each condition a line with its bars (interval or SE), the study's value
// marked by a dashed line, 0 (chance) marked on the normalized informativeness; saved as
// <metric>__<key>.png and .svg in `dir`, and a "Plots" section appended to dir/sweep_report.md.
// Headless: creates an offscreen QApplication when none runs. Returns the files written.
std::vector<std::string> writeSweepPlots(const std::vector<study::SweepPlot>& plots,
                                         const std::string& dir);

}  // namespace palpate::widgets

#pragma once

#include <string>
#include <vector>

class QCustomPlot;
class QString;
class QTableWidget;

namespace palpate::widgets {

// The paper's comparison figures as plain data (filled from the study's analysis, which
// uses core's metrics). NaN = missing (shown as "-" / no bar).

// Table I: objects as columns, (condition, trial) as rows; position error (m) and orientation
// error phi (eq. 3, rad) of each condition's grasps to the nearest human grasp, averaged per
// object x trial.
struct Table1Data {
  std::vector<std::string> objects;  // column headers (abbreviations, e.g. "ap", "box")
  // The conditions' labels as the CLI report names them ("Ours", "Random from pool", ...;
  // study::conditionLabel); empty = one condition, not named.
  std::vector<std::string> conditions;
  // [row][object], rows condition-major: condition c, trial t is row c * trials() + t; every
  // row has objects.size() entries.
  std::vector<std::vector<double>> position_error_m;
  std::vector<std::vector<double>> orientation_error_phi;

  int trials() const {
    const std::size_t c = conditions.empty() ? 1 : conditions.size();
    return static_cast<int>(position_error_m.size() / c);
  }
};

struct MeanSe {
  double mean = 0.0;
  double standard_error = 0.0;  // NaN or 0 draws no error bar
};

// Fig. 7: left, cosine similarity (eq. 4) mean +- SE per trial; middle / right, GLCM entropy
// (eq. 5-6, bits) per object, human vs algorithm, one plot per trial.
struct Fig7Data {
  std::vector<MeanSe> cosine;  // one per trial
  std::vector<std::string> objects;
  std::vector<std::vector<MeanSe>> human_entropy;      // [trial][object]
  std::vector<std::vector<MeanSe>> algorithm_entropy;  // [trial][object]
  // Who picked the reference grasps: "Human", or e.g. "Participant (scripted: oracle)"
  // (study::participantLabel); names the reference bars and the cosine plot's title.
  std::string reference_label = "Human";
};

// Throw palpate::Error for ragged rows or mismatched sizes (naming the array and the sizes).
void validateTable1(const Table1Data& data);
void validateFig7(const Fig7Data& data);

// Fills a QTableWidget in the paper's layout: columns = objects; rows = "Position error (m),
// CONDITION, trial t" for every condition and trial (", trial t" alone without conditions), then
// the same for "Orientation error (phi, rad)".
void fillTable1(QTableWidget* table, const Table1Data& data);

// Fig. 7 left: one bar per trial with QCPErrorBars; y in [0, 1] when all means are >= 0.
void plotCosine(QCustomPlot* plot, const Fig7Data& data);
// Fig. 7 middle / right: grouped bars per object (human, algorithm) with error bars, for one
// trial (0-based). Throws palpate::Error for a trial out of range.
void plotEntropy(QCustomPlot* plot, const Fig7Data& data, int trial);

// Saves a plot by the file's extension: .png, .pdf or .svg (SVG via QSvgGenerator). Works under
// QT_QPA_PLATFORM=offscreen without any X display. Throws palpate::Error for another extension
// or when the file cannot be written (or is empty afterwards).
void exportPlot(QCustomPlot* plot, const QString& path, int width = 640, int height = 480);

// Headless report plots (what `palpate study report` writes): fig7_cosine and fig7_entropy_trial<N>
// in each of the given formats ("png", "pdf", "svg") into `dir`; returns the files written.
// Needs a QApplication (offscreen is fine).
std::vector<std::string> writeFig7Plots(const Fig7Data& data, const std::string& dir,
                                        const std::vector<std::string>& formats = {"png", "pdf",
                                                                                   "svg"});

}  // namespace palpate::widgets

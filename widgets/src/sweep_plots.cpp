#include "palpate/widgets/sweep_plots.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include <qcustomplot.h>
#include <QApplication>

#include "palpate/core/error.h"
#include "palpate/widgets/comparison_plots.h"

namespace palpate::widgets {
namespace {

QColor colourOf(const std::string& condition) {
  if (condition == "algorithm") return QColor(40, 90, 230);  // the algorithm's blue (Fig. 7)
  if (condition == "random") return QColor(120, 120, 120);
  if (condition == "top_ranked") return QColor(230, 130, 20);
  return QColor(40, 170, 60);
}

// One condition: points joined by a line, with its bars where it has them; x shifted a little
// per condition so that bars at one value do not hide each other.
void addSeries(QCustomPlot* plot, const study::SweepPlotSeries& s, const std::vector<double>& x,
               double shift, double& lo, double& hi) {
  QVector<double> keys, values, minus, plus;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(s.y[i])) continue;
    keys << x[i] + shift;
    values << s.y[i];
    const bool bar = std::isfinite(s.lower[i]) && std::isfinite(s.upper[i]);
    minus << (bar ? s.y[i] - s.lower[i] : 0.0);
    plus << (bar ? s.upper[i] - s.y[i] : 0.0);
    lo = std::min(lo, bar ? s.lower[i] : s.y[i]);
    hi = std::max(hi, bar ? s.upper[i] : s.y[i]);
  }
  auto* graph = plot->addGraph();
  graph->setName(QString::fromStdString(s.condition));
  graph->setPen(QPen(colourOf(s.condition), 1.5));
  graph->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, 6));
  graph->setData(keys, values, true);
  auto* bars = new QCPErrorBars(plot->xAxis, plot->yAxis);
  bars->removeFromLegend();
  bars->setDataPlottable(graph);
  bars->setData(minus, plus);
  bars->setPen(QPen(colourOf(s.condition), 1.0));
}

void drawPlot(QCustomPlot* plot, const study::SweepPlot& p) {
  double lo = 0.0, hi = 0.0;
  const double span = p.x.size() > 1 ? p.x.back() - p.x.front() : 1.0;
  const double step = std::abs(span) * 0.012;
  for (std::size_t c = 0; c < p.series.size(); ++c) {
    const double shift = (static_cast<double>(c) - (p.series.size() - 1) / 2.0) * step;
    addSeries(plot, p.series[c], p.x, shift, lo, hi);
  }
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const bool is_default = static_cast<int>(i) == p.default_index;
    ticker->addTick(p.x[i],
                    QString::fromStdString(p.x_labels[i] + (is_default ? "\n(study)" : "")));
  }
  plot->xAxis->setTicker(ticker);
  const double pad = std::max(std::abs(span) * 0.08, 0.5);
  plot->xAxis->setRange(std::min(p.x.front(), p.x.back()) - pad,
                        std::max(p.x.front(), p.x.back()) + pad);
  const double margin = std::max((hi - lo) * 0.1, 0.05);
  plot->yAxis->setRange(lo - margin, hi + margin);
  plot->xAxis->setLabel(QString::fromStdString(p.key));
  // A long label on two lines (its parenthesis below), so that it fits the plot's height.
  QString y_label = QString::fromStdString(p.metric_label);
  if (y_label.size() > 30 && y_label.contains(" (")) {
    y_label.replace(y_label.indexOf(" ("), 2, "\n(");
  }
  plot->yAxis->setLabel(y_label);
  if (p.default_index >= 0) {
    auto* line = new QCPItemStraightLine(plot);
    line->point1->setCoords(p.x[p.default_index], 0.0);
    line->point2->setCoords(p.x[p.default_index], 1.0);
    line->setPen(QPen(Qt::black, 1.0, Qt::DashLine));
  }
  if (p.metric == "normalized_informativeness") {  // chance
    auto* zero = new QCPItemStraightLine(plot);
    zero->point1->setCoords(0.0, 0.0);
    zero->point2->setCoords(1.0, 0.0);
    zero->setPen(QPen(Qt::gray, 1.0, Qt::DotLine));
  }
  plot->plotLayout()->insertRow(0);
  plot->plotLayout()->addElement(
      0, 0,
      // The other keys' settings, one per line: on one line they ran off the plot.
      new QCPTextElement(
          plot, QString::fromStdString(p.fixed.empty() ? p.key : p.fixed).replace("), ", ")\n"),
          QFont("sans", 8)));
  plot->legend->setVisible(true);
  plot->replot();
}

}  // namespace

std::vector<std::string> writeSweepPlots(const std::vector<study::SweepPlot>& plots,
                                         const std::string& dir) {
  namespace fs = std::filesystem;
  std::unique_ptr<QApplication> own;  // QCustomPlot is a QWidget (see writeStudyPlots)
  if (!QApplication::instance()) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    static int argc = 1;
    static char arg0[] = "palpate";
    static char* argv[] = {arg0, nullptr};
    own = std::make_unique<QApplication>(argc, argv);
  }
  std::vector<std::string> files;
  std::string section =
      "\n## Plots\n\nEach metric against each varied key (the other keys as "
      "each plot's caption says); the dashed line is the study's value.\n\n";
  for (const study::SweepPlot& p : plots) {
    bool any = false;  // a metric no finished combination has (e.g. no oracle trials): no plot
    for (const auto& series : p.series) {
      for (double y : series.y) any = any || std::isfinite(y);
    }
    if (p.x.empty() || !any) continue;
    const std::string key = p.key.substr(p.key.find('.') + 1);
    const std::string stem = p.metric + "__" + key;
    QCustomPlot plot;
    drawPlot(&plot, p);
    for (const char* ext : {"png", "svg"}) {
      const std::string path = (fs::path(dir) / (stem + "." + ext)).string();
      exportPlot(&plot, QString::fromStdString(path), 640, 480);
      files.push_back(path);
    }
    section += "![" + stem + "](" + stem + ".png)\n";
  }
  const fs::path md = fs::path(dir) / "sweep_report.md";
  if (fs::is_regular_file(md)) {
    std::ofstream out(md, std::ios::app);
    out << section << "\nAlso as SVG beside this file.\n";
    if (!out) throw Error("cannot append the plots to '" + md.string() + "'");
  }
  return files;
}

}  // namespace palpate::widgets

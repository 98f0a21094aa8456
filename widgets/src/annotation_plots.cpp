// The saliency-against-annotators figure (annotation_plots.h).

#include "palpate/widgets/annotation_plots.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <qcustomplot.h>

#include "palpate/core/error.h"
#include "palpate/widgets/comparison_plots.h"

namespace palpate::widgets {

namespace {

struct Panel {
  const char* metric;
  const char* label;
  bool consensus;  // the rows against the consensus (CC) or against each annotator
  double chance;   // a uniform random map's expected value
};
constexpr Panel kPanels[] = {{"auc_judd", "AUC-Judd", false, 0.5},
                             {"nss", "NSS", false, 0.0},
                             {"cc", "CC (with the consensus)", true, 0.0}};
constexpr const char* kMaps[] = {"random", "geometric", "algorithm"};
const QColor kMapColours[] = {QColor(130, 130, 130), QColor(200, 120, 30), QColor(40, 90, 230)};

// The summary of (map, metric), against the consensus or each annotator as asked, else the other.
const ScoreSummary* find(const std::vector<ScoreSummary>& all, const std::string& map,
                         const Panel& p) {
  const ScoreSummary* other = nullptr;
  for (const ScoreSummary& s : all) {
    if (s.map != map || s.metric != p.metric || s.n == 0) continue;
    if (s.consensus == p.consensus) return &s;
    other = &s;
  }
  return other;
}

void linesAcross(QCPAxisRect* rect, double y, const QPen& pen) {
  auto* line = new QCPItemStraightLine(rect->parentPlot());
  line->setClipAxisRect(rect);
  for (QCPItemPosition* p : {line->point1, line->point2}) {
    p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  }
  line->point1->setCoords(0, y);
  line->point2->setCoords(1, y);
  line->setPen(pen);
}

void drawPanel(QCustomPlot* plot, QCPAxisRect* rect, const Panel& p,
               const std::vector<ScoreSummary>& all) {
  QCPAxis* x = rect->axis(QCPAxis::atBottom);
  QCPAxis* y = rect->axis(QCPAxis::atLeft);
  double lo = p.chance, hi = p.chance;
  auto widen = [&](double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  if (const ScoreSummary* c = find(all, "ceiling", p)) {
    auto* band = new QCPItemRect(plot);
    band->setClipAxisRect(rect);
    band->topLeft->setAxes(x, y);
    band->bottomRight->setAxes(x, y);
    band->topLeft->setCoords(0.4, c->interval.upper);
    band->bottomRight->setCoords(3.6, c->interval.lower);
    band->setPen(Qt::NoPen);
    band->setBrush(QColor(40, 170, 60, 50));
    linesAcross(rect, c->mean, QPen(QColor(40, 140, 50), 2, Qt::DashLine));
    widen(c->interval.lower), widen(c->interval.upper), widen(c->mean);
  }
  linesAcross(rect, p.chance, QPen(Qt::black, 1, Qt::DotLine));
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  for (int k = 0; k < 3; ++k) {
    ticker->addTick(k + 1, kMaps[k]);
    const ScoreSummary* s = find(all, kMaps[k], p);
    if (!s) continue;
    QCPGraph* g = plot->addGraph(x, y);
    g->setLineStyle(QCPGraph::lsNone);
    g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, kMapColours[k], 9));
    g->setData({k + 1.0}, {s->mean});
    auto* bars = new QCPErrorBars(x, y);
    bars->setDataPlottable(g);
    bars->setData({s->mean - s->interval.lower}, {s->interval.upper - s->mean});
    bars->setPen(QPen(kMapColours[k], 1.5));
    widen(s->interval.lower), widen(s->interval.upper), widen(s->mean);
  }
  x->setTicker(ticker);
  x->setTickLabelFont(QFont("sans", 8));
  x->setRange(0.4, 3.6);
  const double pad = std::max(0.05, 0.1 * (hi - lo));
  y->setRange(lo - pad, hi + pad);
  y->setLabel(p.label);
}

}  // namespace

void plotSaliencyScores(QCustomPlot* plot, const std::vector<ScoreSummary>& summaries) {
  plot->clearGraphs();
  plot->clearItems();
  plot->clearPlottables();
  plot->plotLayout()->clear();
  auto* title = new QCPTextElement(
      plot,
      "Saliency against annotators: mean, bootstrap 95% interval; dashed green = ceiling "
      "(human agreement), dotted = chance",
      QFont("sans", 9));
  plot->plotLayout()->addElement(0, 0, title);
  auto* row = new QCPLayoutGrid;
  plot->plotLayout()->addElement(1, 0, row);
  for (int k = 0; k < 3; ++k) {
    auto* rect = new QCPAxisRect(plot);
    row->addElement(0, k, rect);
    drawPanel(plot, rect, kPanels[k], summaries);
  }
  plot->replot();
}

std::vector<std::string> writeAnnotationPlots(const std::vector<ScoreSummary>& summaries,
                                              const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw Error("plots: the folder '" + dir + "' does not exist; create it first");
  }
  QCustomPlot plot;
  plot.resize(1020, 400);
  plotSaliencyScores(&plot, summaries);
  std::vector<std::string> written;
  for (const char* ext : {"png", "pdf", "svg"}) {
    const std::string path =
        (std::filesystem::path(dir) / (std::string("saliency_vs_annotators.") + ext)).string();
    exportPlot(&plot, QString::fromStdString(path), 1020, 400);
    written.push_back(path);
  }
  return written;
}

}  // namespace palpate::widgets

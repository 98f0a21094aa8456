// The saliency-against-annotators figure (annotation_plots.h).

#include "palpate/widgets/annotation_plots.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <qcustomplot.h>
#include <Eigen/Eigenvalues>
#include <QImage>
#include <QPainter>

#include "palpate/core/error.h"
#include "palpate/widgets/comparison_plots.h"
#include "palpate/widgets/palette.h"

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

// One panel: the points projected on the plane of their two largest spreads, farthest first.
void drawMap(QPainter& p, const QRect& box, const Cloud& cloud, const std::vector<double>& value,
             const QString& title) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> vals;
  for (std::size_t i = 0; i < cloud.size() && i < value.size(); ++i) {
    const Eigen::Vector3d w(cloud[i].x, cloud[i].y, cloud[i].z);
    if (!w.allFinite()) continue;
    pts.push_back(w);
    vals.push_back(value[i]);
    mean += w;
  }
  p.drawText(box.adjusted(0, 0, 0, -box.height() + 20), Qt::AlignHCenter, title);
  if (pts.size() < 3) return;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& w : pts) cov += (w - mean) * (w - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1),
                        depth = eig.eigenvectors().col(0);
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (const Eigen::Vector3d& w : pts) {
    umin = std::min(umin, (w - mean).dot(u)), umax = std::max(umax, (w - mean).dot(u));
    vmin = std::min(vmin, (w - mean).dot(v)), vmax = std::max(vmax, (w - mean).dot(v));
  }
  const QRect area = box.adjusted(10, 28, -10, -10);
  const double scale = std::min(area.width() / std::max(1e-9, umax - umin),
                                area.height() / std::max(1e-9, vmax - vmin));
  std::vector<std::size_t> order(pts.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return (pts[a] - mean).dot(depth) < (pts[b] - mean).dot(depth);
  });
  p.setPen(Qt::NoPen);
  for (std::size_t k : order) {
    const Eigen::Vector3d d = pts[k] - mean;
    const Rgb8 c = heatColour(vals[k]);
    p.setBrush(QColor(c[0], c[1], c[2]));
    const double x = area.center().x() + (d.dot(u) - 0.5 * (umin + umax)) * scale;
    const double y = area.center().y() - (d.dot(v) - 0.5 * (vmin + vmax)) * scale;
    p.drawEllipse(QPointF(x, y), 2.5, 2.5);
  }
  p.setPen(Qt::black);
}

}  // namespace

std::vector<std::string> writeConsensusFigures(const std::vector<study::SceneConsensus>& scenes,
                                               const std::string& dir) {
  std::vector<std::string> written;
  std::vector<std::string> done;  // objects drawn (their first scene)
  for (const study::SceneConsensus& s : scenes) {
    if (!s.cloud || std::find(done.begin(), done.end(), s.object) != done.end()) continue;
    done.push_back(s.object);
    QImage image(900, 460, QImage::Format_RGB32);
    image.fill(Qt::white);
    QPainter p(&image);
    p.setFont(QFont("sans", 10));
    drawMap(p, QRect(0, 0, 450, 430), *s.cloud, s.saliency,
            QString("%1, trial %2: the algorithm's saliency")
                .arg(QString::fromStdString(s.object))
                .arg(s.trial_index + 1));
    drawMap(p, QRect(450, 0, 450, 430), *s.cloud, s.consensus,
            QString("consensus of %1 annotator(s)").arg(s.annotators));
    p.drawText(QRect(0, 430, 900, 30), Qt::AlignHCenter,
               "heat map 0 (dark blue) to 1 (red); points seen along their axis of least spread");
    p.end();
    std::string name = s.object;
    for (char& ch : name) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    }
    const std::string path =
        (std::filesystem::path(dir) / ("saliency_vs_consensus_" + name + ".png")).string();
    if (!image.save(QString::fromStdString(path))) {
      throw Error("cannot write '" + path + "' (missing folder, disk full or no permission?)");
    }
    written.push_back(path);
  }
  return written;
}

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

#include "palpate/widgets/comparison_plots.h"

#include <cmath>
#include <filesystem>

#include <qcustomplot.h>
#include <QFileInfo>
#include <QFontMetrics>
#include <QSvgGenerator>
#include <QTableWidget>

#include "palpate/core/error.h"

namespace palpate::widgets {
namespace {

const QColor kHumanColour(40, 170, 60);      // the subject's green (Fig. 6)
const QColor kAlgorithmColour(40, 90, 230);  // the algorithm's blue

void checkRows(const std::vector<std::vector<double>>& rows, std::size_t cols, const char* what) {
  for (std::size_t t = 0; t < rows.size(); ++t) {
    if (rows[t].size() != cols) {
      throw Error(std::string(what) + ": trial " + std::to_string(t + 1) + " has " +
                  std::to_string(rows[t].size()) + " values for " + std::to_string(cols) +
                  " objects; give one value per object (NaN when missing)");
    }
  }
}

void checkRows(const std::vector<std::vector<MeanSe>>& rows, std::size_t cols, const char* what) {
  for (std::size_t t = 0; t < rows.size(); ++t) {
    if (rows[t].size() != cols) {
      throw Error(std::string(what) + ": trial " + std::to_string(t + 1) + " has " +
                  std::to_string(rows[t].size()) + " values for " + std::to_string(cols) +
                  " objects; give one value per object (NaN when missing)");
    }
  }
}

QString cellText(double v, int decimals) {
  return std::isfinite(v) ? QString::number(v, 'f', decimals) : QString("-");
}

// A title row above the axis rect, added once and updated on later calls.
void setTitle(QCustomPlot* plot, const QString& text) {
  QCPLayoutGrid* layout = plot->plotLayout();
  if (auto* title = qobject_cast<QCPTextElement*>(layout->element(0, 0))) {
    title->setText(text);
    return;
  }
  layout->insertRow(0);
  layout->addElement(0, 0, new QCPTextElement(plot, text, QFont("sans", 11, QFont::Bold)));
}

double finiteOr(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

// Whether the x tick labels, one per object, would leave less than a space between neighbours
// across the plot's width (its minimum width when not laid out yet).
bool labelsCrowd(QCustomPlot* plot, const std::vector<std::string>& labels) {
  const QFontMetrics fm(plot->xAxis->tickLabelFont());
  int widest = 0;
  for (const auto& l : labels) {
    widest = std::max(widest, fm.horizontalAdvance(QString::fromStdString(l)));
  }
  const int width = std::max({plot->width(), plot->minimumWidth(), 320}) - 80;  // minus margins
  const double per_label = static_cast<double>(width) / std::max<std::size_t>(1, labels.size());
  return widest + 2 * fm.horizontalAdvance(' ') > per_label;
}

QCPBars* addBars(QCustomPlot* plot, const QVector<double>& keys, const QVector<double>& values,
                 const QVector<double>& errors, const QColor& colour, const QString& name,
                 double width) {
  auto* bars = new QCPBars(plot->xAxis, plot->yAxis);
  bars->setName(name);
  bars->setWidth(width);
  bars->setPen(QPen(colour.darker(140)));
  bars->setBrush(colour);
  bars->setData(keys, values);
  auto* err = new QCPErrorBars(plot->xAxis, plot->yAxis);
  err->removeFromLegend();
  err->setDataPlottable(bars);
  err->setData(errors);
  err->setPen(QPen(Qt::black, 1.2));
  return bars;
}

}  // namespace

void validateTable1(const Table1Data& d) {
  checkRows(d.position_error_m, d.objects.size(), "Table I position error");
  checkRows(d.orientation_error_phi, d.objects.size(), "Table I orientation error");
  if (d.position_error_m.size() != d.orientation_error_phi.size()) {
    throw Error("Table I: " + std::to_string(d.position_error_m.size()) +
                " trials of position error but " + std::to_string(d.orientation_error_phi.size()) +
                " of orientation error; give both for every trial");
  }
  if (!d.conditions.empty() && d.position_error_m.size() % d.conditions.size() != 0) {
    throw Error("Table I: " + std::to_string(d.position_error_m.size()) + " rows for " +
                std::to_string(d.conditions.size()) +
                " conditions; give every condition the same number of trials");
  }
}

void validateFig7(const Fig7Data& d) {
  checkRows(d.human_entropy, d.objects.size(), "Fig. 7 human entropy");
  checkRows(d.algorithm_entropy, d.objects.size(), "Fig. 7 algorithm entropy");
  if (d.human_entropy.size() != d.algorithm_entropy.size()) {
    throw Error("Fig. 7: human entropy for " + std::to_string(d.human_entropy.size()) +
                " trials, algorithm entropy for " + std::to_string(d.algorithm_entropy.size()) +
                "; give both for every trial");
  }
}

void fillTable1(QTableWidget* table, const Table1Data& d) {
  validateTable1(d);
  const int trials = static_cast<int>(d.position_error_m.size());  // rows of each metric
  const int per_condition = d.trials();
  const int cols = static_cast<int>(d.objects.size());
  table->clear();
  table->setColumnCount(cols);
  table->setRowCount(2 * trials);
  QStringList headers;
  for (const auto& o : d.objects) headers << QString::fromStdString(o);
  table->setHorizontalHeaderLabels(headers);
  QStringList rows;
  for (const char* metric : {"Position error (m)", "Orientation error (phi, rad)"}) {
    for (int r = 0; r < trials; ++r) {
      const int t = per_condition > 0 ? r % per_condition : r;
      const QString condition =
          d.conditions.empty()
              ? QString()
              : QString::fromStdString(d.conditions[static_cast<std::size_t>(r / per_condition)]) +
                    ", ";
      rows << QString("%1, %2trial %3").arg(metric, condition).arg(t + 1);
    }
  }
  table->setVerticalHeaderLabels(rows);
  for (int t = 0; t < trials; ++t) {
    for (int c = 0; c < cols; ++c) {
      const auto put = [&](int row, double v, int decimals) {
        auto* item = new QTableWidgetItem(cellText(v, decimals));
        item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
        item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled);
        if (std::isfinite(v)) item->setData(Qt::UserRole, v);
        table->setItem(row, c, item);
      };
      put(t, d.position_error_m[t][c], 4);
      put(trials + t, d.orientation_error_phi[t][c], 3);
    }
  }
  table->resizeColumnsToContents();
}

void plotCosine(QCustomPlot* plot, const Fig7Data& d) {
  validateFig7(d);
  plot->clearPlottables();
  plot->clearItems();
  QVector<double> keys, values, errors;
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  bool negative = false;
  for (std::size_t t = 0; t < d.cosine.size(); ++t) {
    keys << static_cast<double>(t + 1);
    values << finiteOr(d.cosine[t].mean, 0.0);
    errors << finiteOr(d.cosine[t].standard_error, 0.0);
    negative = negative || d.cosine[t].mean < 0.0;
    ticker->addTick(static_cast<double>(t + 1), QString("Trial %1").arg(t + 1));
  }
  addBars(plot, keys, values, errors, kAlgorithmColour, "Cosine similarity", 0.5);
  plot->xAxis->setTicker(ticker);
  plot->xAxis->setRange(0.4, d.cosine.size() + 0.6);
  plot->yAxis->setRange(negative ? -1.0 : 0.0, 1.0);
  // Short axis labels (a long one is clipped on a small plot); the rest goes in the title.
  plot->yAxis->setLabel("Cosine similarity");
  setTitle(plot, QString("Cosine similarity of tactile descriptors\n%1 vs algorithm, mean ± S.E.")
                     .arg(QString::fromStdString(d.reference_label)));
  plot->legend->setVisible(false);
  plot->replot();
}

void plotEntropy(QCustomPlot* plot, const Fig7Data& d, int trial) {
  validateFig7(d);
  if (trial < 0 || trial >= static_cast<int>(d.human_entropy.size())) {
    throw Error("Fig. 7 entropy: trial " + std::to_string(trial + 1) + " requested, the data has " +
                std::to_string(d.human_entropy.size()) + " trials");
  }
  plot->clearPlottables();
  plot->clearItems();
  QVector<double> hk, hv, he, ak, av, ae;
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  double top = 0.0;
  const auto& human = d.human_entropy[static_cast<std::size_t>(trial)];
  const auto& algo = d.algorithm_entropy[static_cast<std::size_t>(trial)];
  for (std::size_t o = 0; o < d.objects.size(); ++o) {
    const double k = static_cast<double>(o + 1);
    hk << k - 0.18;
    ak << k + 0.18;
    hv << finiteOr(human[o].mean, 0.0);
    av << finiteOr(algo[o].mean, 0.0);
    he << finiteOr(human[o].standard_error, 0.0);
    ae << finiteOr(algo[o].standard_error, 0.0);
    top = std::max({top, hv.back() + he.back(), av.back() + ae.back()});
    ticker->addTick(k, QString::fromStdString(d.objects[o]));
  }
  addBars(plot, hk, hv, he, kHumanColour, QString::fromStdString(d.reference_label), 0.34);
  addBars(plot, ak, av, ae, kAlgorithmColour, "Algorithm", 0.34);
  plot->xAxis->setTicker(ticker);
  plot->xAxis->setRange(0.4, d.objects.size() + 0.6);
  // Object names side by side run together on a narrow plot: slant them when they would.
  plot->xAxis->setTickLabelRotation(labelsCrowd(plot, d.objects) ? -45 : 0);
  plot->yAxis->setRange(0.0, top > 0.0 ? top * 1.15 : 1.0);
  plot->yAxis->setLabel("Entropy (bits)");
  setTitle(plot, QString("Tactile image entropy, trial %1\nmean ± S.E.").arg(trial + 1));
  plot->legend->setVisible(true);
  plot->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignRight);
  plot->replot();
}

void exportPlot(QCustomPlot* plot, const QString& path, int width, int height) {
  const QString ext = QFileInfo(path).suffix().toLower();
  bool ok = false;
  if (ext == "png") {
    ok = plot->savePng(path, width, height);
  } else if (ext == "pdf") {
    ok = plot->savePdf(path, width, height);
  } else if (ext == "svg") {
    QSvgGenerator svg;
    svg.setFileName(path);
    svg.setSize(QSize(width, height));
    svg.setViewBox(QRect(0, 0, width, height));
    svg.setTitle("Palpate plot");
    QCPPainter painter;
    ok = painter.begin(&svg);
    if (ok) {
      plot->toPainter(&painter, width, height);
      ok = painter.end();
    }
  } else {
    throw Error("export '" + path.toStdString() + "': use the extension .png, .pdf or .svg");
  }
  const QFileInfo info(path);
  if (!ok || !info.exists() || info.size() == 0) {
    throw Error("cannot write '" + path.toStdString() +
                "' (missing folder, disk full or no permission?)");
  }
}

std::vector<std::string> writeFig7Plots(const Fig7Data& data, const std::string& dir,
                                        const std::vector<std::string>& formats) {
  validateFig7(data);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error("plots: the folder '" + dir + "' does not exist; create it first");
  }
  std::vector<std::string> written;
  auto save = [&](QCustomPlot& plot, const std::string& stem) {
    for (const std::string& f : formats) {
      const std::string path = (fs::path(dir) / (stem + "." + f)).string();
      exportPlot(&plot, QString::fromStdString(path));
      written.push_back(path);
    }
  };
  {
    QCustomPlot plot;
    plotCosine(&plot, data);
    save(plot, "fig7_cosine");
  }
  for (std::size_t t = 0; t < data.human_entropy.size(); ++t) {
    QCustomPlot plot;
    plotEntropy(&plot, data, static_cast<int>(t));
    save(plot, "fig7_entropy_trial" + std::to_string(t + 1));
  }
  return written;
}

}  // namespace palpate::widgets

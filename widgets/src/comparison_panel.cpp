#include "palpate/widgets/comparison_panel.h"

#include <algorithm>

#include <qcustomplot.h>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QTabWidget>
#include <QTableWidget>
#include <QTextStream>
#include <QVBoxLayout>

#include "palpate/core/error.h"

namespace palpate::widgets {

ComparisonPanel::ComparisonPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("comparisonPanel");
  auto* layout = new QVBoxLayout(this);
  tabs_ = new QTabWidget(this);
  table_ = new QTableWidget(this);
  table_->setObjectName("table1");
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  tabs_->addTab(table_, "Table I: distance to the nearest human grasp");
  // The plots side by side, each at a legible size; the page scrolls when they do not fit.
  plots_page_ = new QWidget(this);
  auto* plots_layout = new QHBoxLayout(plots_page_);
  cosine_ = new QCustomPlot(plots_page_);
  cosine_->setMinimumSize(260, 240);
  plots_layout->addWidget(cosine_, 1);
  auto* plots_scroll = new QScrollArea(this);
  plots_scroll->setWidget(plots_page_);
  plots_scroll->setWidgetResizable(true);
  plots_scroll->setFrameShape(QFrame::NoFrame);
  tabs_->addTab(plots_scroll, "Fig. 7: tactile similarity and entropy");
  layout->addWidget(tabs_);

  auto* row = new QHBoxLayout;
  auto* format = new QComboBox(this);
  format->addItems({"png", "pdf", "svg"});
  format->setObjectName("exportFormat");
  auto* button = new QPushButton("Export table and plots…", this);
  row->addStretch(1);
  row->addWidget(format);
  row->addWidget(button);
  layout->addLayout(row);
  connect(button, &QPushButton::clicked, this, [this, format] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Export into folder");
    if (dir.isEmpty()) return;
    try {
      const QStringList files = exportAll(dir, format->currentText());
      QMessageBox::information(this, "Export", QString("Wrote %1 files.").arg(files.size()));
    } catch (const Error& e) {
      QMessageBox::warning(this, "Export failed", e.what());
    }
  });
}

void ComparisonPanel::setTable1(const Table1Data& data) { fillTable1(table_, data); }

void ComparisonPanel::setFig7(const Fig7Data& data) {
  validateFig7(data);
  fig7_ = data;
  plotCosine(cosine_, data);
  while (entropy_.size() > data.human_entropy.size()) {
    delete entropy_.back();
    entropy_.pop_back();
  }
  while (entropy_.size() < data.human_entropy.size()) {
    auto* p = new QCustomPlot(plots_page_);
    plots_page_->layout()->addWidget(p);
    entropy_.push_back(p);
  }
  // Room for every object's pair of bars and its name under them.
  const int width = std::max(320, 120 + 64 * static_cast<int>(data.objects.size()));
  for (QCustomPlot* p : entropy_) p->setMinimumSize(width, 240);
  for (std::size_t t = 0; t < entropy_.size(); ++t) {
    plotEntropy(entropy_[t], data, static_cast<int>(t));
  }
}

QStringList ComparisonPanel::exportAll(const QString& dir, const QString& format) const {
  QStringList files;
  const QDir d(dir);
  if (!d.exists()) {
    throw Error("export: the folder '" + dir.toStdString() + "' does not exist");
  }
  // Table I as CSV in the table's own layout.
  const QString csv = d.filePath("table1.csv");
  QFile f(csv);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
    throw Error("cannot write '" + csv.toStdString() + "'");
  }
  QTextStream out(&f);
  out << "row";
  for (int c = 0; c < table_->columnCount(); ++c) {
    out << "," << table_->horizontalHeaderItem(c)->text();
  }
  out << "\n";
  for (int r = 0; r < table_->rowCount(); ++r) {
    out << '"' << table_->verticalHeaderItem(r)->text() << '"';
    for (int c = 0; c < table_->columnCount(); ++c) {
      const QTableWidgetItem* item = table_->item(r, c);
      out << ","
          << (item && item->data(Qt::UserRole).isValid()
                  ? QString::number(item->data(Qt::UserRole).toDouble(), 'g', 17)
                  : QString());
    }
    out << "\n";
  }
  f.close();
  files << csv;
  const QString cosine = d.filePath("fig7_cosine." + format);
  exportPlot(cosine_, cosine);
  files << cosine;
  for (std::size_t t = 0; t < entropy_.size(); ++t) {
    const QString path = d.filePath(QString("fig7_entropy_trial%1.%2").arg(t + 1).arg(format));
    exportPlot(entropy_[t], path);
    files << path;
  }
  return files;
}

}  // namespace palpate::widgets

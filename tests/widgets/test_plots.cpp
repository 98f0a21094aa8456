// Table I and Fig. 7 (QCustomPlot): layout, exports to PNG / PDF / SVG, bad data. No display
// needed (QT_QPA_PLATFORM=offscreen).

#include <filesystem>
#include <fstream>

#include <QHeaderView>
#include <QImage>
#include <QTableWidget>
#include <gtest/gtest.h>
#include <qcustomplot.h>

#include "palpate/core/error.h"
#include "palpate/widgets/comparison_panel.h"
#include "palpate/widgets/comparison_plots.h"
#include "temp_dir.h"

namespace palpate::widgets {
namespace {

namespace fs = std::filesystem;

// The paper's Table I values (as printed) are a convenient, recognizable input.
Table1Data paperTable1() {
  Table1Data d;
  d.objects = {"ap", "box", "kb", "le", "ob", "pc", "fb", "tb", "wg", "wb", "sc"};
  d.position_error_m = {
      {0.012, 0.018, 0.0004, 0.021, 0.015, 0.009, 0.034, 0.030, 0.017, 0.10, 0.013},
      {0.019, 0.018, 0.011, 0.013, 0.018, 0.029, 0.017, 0.027, 0.040, 0.011, 0.020}};
  d.orientation_error_phi = {
      {0.405, 0.166, 0.241, 0.173, 0.146, 0.143, 0.342, 0.420, 0.203, 0.219, 0.195},
      {0.433, 0.057, 0.341, 0.229, 0.225, 0.147, 0.388, 0.290, 0.203, 0.205, std::nan("")}};
  return d;
}

Fig7Data fig7() {
  Fig7Data d;
  d.cosine = {{0.76, 0.011}, {0.81, 0.012}};
  d.objects = {"ap", "box", "kb"};
  d.human_entropy = {{{2.1, 0.2}, {1.5, 0.1}, {2.4, 0.3}}, {{2.0, 0.1}, {1.7, 0.2}, {2.2, 0.1}}};
  d.algorithm_entropy = {{{2.0, 0.1}, {1.6, 0.2}, {std::nan(""), 0}},
                         {{1.9, 0.2}, {1.8, 0.1}, {2.3, 0.2}}};
  return d;
}

// A folder inside this test process's own temporary folder (tests/common/temp_dir.h).
fs::path freshDir(const std::string& name) {
  static const palpate::testing::TempDir root("palpate-widgets");
  const fs::path dir = root.fsPath() / name;
  fs::create_directories(dir);
  return dir;
}

TEST(Table1, ObjectColumnsAndTrialRowsAsInThePaper) {
  QTableWidget table;
  fillTable1(&table, paperTable1());
  EXPECT_EQ(table.columnCount(), 11);
  EXPECT_EQ(table.rowCount(), 4);
  EXPECT_EQ(table.horizontalHeaderItem(1)->text(), "box");
  EXPECT_EQ(table.verticalHeaderItem(0)->text(), "Position error (m), trial 1");
  EXPECT_EQ(table.verticalHeaderItem(3)->text(), "Orientation error (phi, rad), trial 2");
  EXPECT_EQ(table.item(0, 2)->text(), "0.0004");
  EXPECT_EQ(table.item(2, 0)->text(), "0.405");
  EXPECT_EQ(table.item(3, 10)->text(), "-");  // missing
  EXPECT_DOUBLE_EQ(table.item(1, 8)->data(Qt::UserRole).toDouble(), 0.040);
}

TEST(Table1, RaggedRowsAreRefused) {
  Table1Data d = paperTable1();
  d.position_error_m[1].pop_back();
  QTableWidget table;
  EXPECT_THROW(fillTable1(&table, d), Error);
  d = paperTable1();
  d.orientation_error_phi.pop_back();
  EXPECT_THROW(validateTable1(d), Error);
}

TEST(Fig7, PlotsExportToNonEmptyPngPdfAndSvg) {
  const fs::path dir = freshDir("palpate_fig7");
  QCustomPlot cosine, entropy;
  plotCosine(&cosine, fig7());
  plotEntropy(&entropy, fig7(), 1);
  EXPECT_EQ(cosine.plottableCount(), 2);   // bars + error bars
  EXPECT_EQ(entropy.plottableCount(), 4);  // human and algorithm, each with error bars
  for (const char* ext : {"png", "pdf", "svg"}) {
    const fs::path p = dir / (std::string("cosine.") + ext);
    exportPlot(&cosine, QString::fromStdString(p.string()), 500, 400);
    EXPECT_GT(fs::file_size(p), 500u) << ext;
  }
  const QImage png(QString::fromStdString((dir / "cosine.png").string()));
  EXPECT_EQ(png.width(), 500);
  EXPECT_EQ(png.height(), 400);
  std::ifstream pdf(dir / "cosine.pdf", std::ios::binary);
  std::string head(4, '\0');
  pdf.read(head.data(), 4);
  EXPECT_EQ(head, "%PDF");
  EXPECT_THROW(exportPlot(&cosine, QString::fromStdString((dir / "x.bmp").string())), Error);
  EXPECT_THROW(exportPlot(&cosine, "/nonexistent-folder/x.png"), Error);
}

TEST(Fig7, ReplottingKeepsOneTitleAndOneAxisRect) {
  QCustomPlot plot;
  plotEntropy(&plot, fig7(), 0);
  plotEntropy(&plot, fig7(), 1);
  EXPECT_EQ(plot.plotLayout()->rowCount(), 2);
  EXPECT_NE(plot.axisRect(), nullptr);
  EXPECT_THROW(plotEntropy(&plot, fig7(), 2), Error);
}

TEST(Fig7, HeadlessReportWritesEveryPlotInEveryFormat) {
  const fs::path dir = freshDir("palpate_report");
  const auto files = writeFig7Plots(fig7(), dir.string());
  EXPECT_EQ(files.size(), 9u);  // cosine + 2 entropy plots, x 3 formats
  for (const auto& f : files) EXPECT_GT(fs::file_size(f), 500u) << f;
  EXPECT_TRUE(fs::exists(dir / "fig7_entropy_trial2.pdf"));
}

TEST(ComparisonPanel, ExportsTableCsvAndPlots) {
  ComparisonPanel panel;
  panel.setTable1(paperTable1());
  panel.setFig7(fig7());
  EXPECT_EQ(panel.entropyPlots().size(), 2u);
  const fs::path dir = freshDir("palpate_panel");
  const QStringList files = panel.exportAll(QString::fromStdString(dir.string()), "png");
  EXPECT_EQ(files.size(), 4);  // table1.csv, cosine, 2 entropy plots
  std::ifstream csv(dir / "table1.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header.substr(0, 11), "row,ap,box,");
  EXPECT_NE(first.find("0.012"), std::string::npos);
}

}  // namespace
}  // namespace palpate::widgets

// The report's "Saliency against annotators" figure: drawn by writeStudyPlots (what
// `palpate study report` has palpate-gui do) for a study whose scripted annotators confirmed their
// labels, written as PNG, PDF and SVG and referenced from report.md; not drawn without
// annotations.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <QImage>

#include "palpate/study/annotation_task.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/study_definition.h"
#include "palpate/widgets/study_results.h"
#include "temp_dir.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::TempDir;
namespace fs = std::filesystem;

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AnnotationPlots, TheReportGetsTheSaliencyAgainstAnnotatorsFigure) {
  const TempDir dir;
  const std::string yaml = dir / "s.yaml";
  std::ofstream(yaml) << "palpate_study: 1\ntitle: Annotation\nseed: 11\nbackend: sim\n"
                         "trials_per_object: 1\ntasks: [annotation]\nobjects:\n"
                         "  - {name: mug, mesh: "
                      << PALPATE_SAMPLES
                      << "/objects/ycb/025_mug.ply}\nparticipants:\n"
                         "  - {id: A1, kind: scripted, script: \"annotate:curvature_decile\"}\n"
                         "  - {id: A2, kind: scripted, script: \"annotate:normal_edges\"}\n";
  const study::StudyDefinition def = study::loadStudyDefinition(yaml);
  study::registerSimulationBackends();
  auto backend = study::makeTrialBackend("sim", def);
  study::SessionStore::create(dir / "store", def);
  study::SessionStore store(dir / "store");
  const std::string out = dir / "report";
  fs::create_directories(out);
  std::ofstream(fs::path(out) / "report.md") << "# report\n";
  study::AnalysisOptions scripted;
  scripted.include_scripted = true;

  // Before any annotation is confirmed: no figure.
  for (const std::string& f : writeStudyPlots(store, out, scripted)) {
    EXPECT_EQ(f.find("saliency_vs_annotators"), std::string::npos) << f;
  }
  const auto run = study::runAnnotations(store, *backend, [](const study::ParticipantRow& p) {
    return study::makeScriptedAnnotator(p.script);
  });
  ASSERT_EQ(run.trials_done, 2u);
  std::ofstream(fs::path(out) / "report.md") << "# report\n";
  const std::vector<std::string> files = writeStudyPlots(store, out, scripted);
  for (const char* ext : {"png", "pdf", "svg"}) {
    const fs::path f = fs::path(out) / (std::string("saliency_vs_annotators.") + ext);
    EXPECT_NE(std::find(files.begin(), files.end(), f.string()), files.end()) << f;
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    EXPECT_GT(fs::file_size(f), 1000u) << f;
  }
  const QImage png(QString::fromStdString(out + "/saliency_vs_annotators.png"));
  ASSERT_FALSE(png.isNull());
  EXPECT_EQ(png.width(), 1020);
  // The algorithm's blue mark and the ceiling's green dashed line are drawn.
  auto pixelsNear = [&png](QColor c) {
    int n = 0;
    for (int y = 0; y < png.height(); ++y) {
      for (int x = 0; x < png.width(); ++x) {
        const QColor p = png.pixelColor(x, y);
        n += std::abs(p.red() - c.red()) + std::abs(p.green() - c.green()) +
                 std::abs(p.blue() - c.blue()) <
             30;
      }
    }
    return n;
  };
  EXPECT_GT(pixelsNear(QColor(40, 90, 230)), 30);
  EXPECT_GT(pixelsNear(QColor(40, 140, 50)), 30);
  const std::string md = readAll(out + "/report.md");
  EXPECT_NE(md.find("### Saliency against annotators"), std::string::npos);
  EXPECT_NE(md.find("![saliency_vs_annotators.png](saliency_vs_annotators.png)"),
            std::string::npos);
  // And the algorithm's map beside the consensus for the object.
  const std::string mug = out + "/saliency_vs_consensus_mug.png";
  EXPECT_NE(std::find(files.begin(), files.end(), mug), files.end());
  const QImage beside(QString::fromStdString(mug));
  ASSERT_FALSE(beside.isNull());
  EXPECT_EQ(beside.width(), 900);
  EXPECT_GT(palpate::testing::distinctColours(beside), 20u);  // two heat maps
  EXPECT_NE(md.find("![saliency_vs_consensus_mug.png](saliency_vs_consensus_mug.png)"),
            std::string::npos);
  // The figure shows the rows of the table: the summaries it draws are there.
  const auto summaries = study::annotationScoreSummaries(store, scripted);
  bool has_algorithm_auc = false;
  for (const ScoreSummary& s : summaries) {
    has_algorithm_auc |= s.map == "algorithm" && s.metric == "auc_judd" && s.n == 2;
  }
  EXPECT_TRUE(has_algorithm_auc);
}

}  // namespace
}  // namespace palpate::widgets

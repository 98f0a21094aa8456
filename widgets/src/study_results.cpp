#include "palpate/widgets/study_results.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include <QApplication>

#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"
#include "palpate/widgets/annotation_plots.h"

namespace palpate::widgets {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

Table1Data table1FromStudy(const study::TableOne& table, const std::string& condition) {
  Table1Data d;
  for (const auto& o : table.objects) d.objects.push_back(o.abbreviation);
  const std::size_t n = table.objects.size();
  d.position_error_m.assign(table.trials, std::vector<double>(n, kNaN));
  d.orientation_error_phi.assign(table.trials, std::vector<double>(n, kNaN));
  for (int t = 0; t < table.trials; ++t) {
    for (std::size_t o = 0; o < n; ++o) {
      const study::TableOneCell* c = table.find(condition, table.objects[o].name, t + 1);
      if (!c || c->grasps == 0) continue;
      d.position_error_m[t][o] = c->position_error_m;
      d.orientation_error_phi[t][o] = c->orientation_error_phi;
    }
  }
  return d;
}

Table1Data table1AllConditions(const study::TableOne& table) {
  Table1Data all;
  for (const auto& o : table.objects) all.objects.push_back(o.abbreviation);
  for (const std::string& condition : table.conditions) {
    const Table1Data one = table1FromStudy(table, condition);
    all.conditions.push_back(study::conditionLabel(condition));
    all.position_error_m.insert(all.position_error_m.end(), one.position_error_m.begin(),
                                one.position_error_m.end());
    all.orientation_error_phi.insert(all.orientation_error_phi.end(),
                                     one.orientation_error_phi.begin(),
                                     one.orientation_error_phi.end());
  }
  return all;
}

Fig7Data fig7FromStudy(const std::vector<study::Fig7Row>& rows,
                       const std::vector<study::ObjectColumn>& objects, int trials,
                       const std::string& condition) {
  if (trials < 1) throw Error("Fig. 7: trials = " + std::to_string(trials) + "; need >= 1");
  Fig7Data d;
  const MeanSe missing{kNaN, kNaN};
  d.cosine.assign(trials, missing);
  for (const auto& o : objects) d.objects.push_back(o.abbreviation);
  d.human_entropy.assign(trials, std::vector<MeanSe>(objects.size(), missing));
  d.algorithm_entropy = d.human_entropy;
  for (const auto& r : rows) {
    if (r.condition != condition || r.trial < 1 || r.trial > trials || r.n == 0) continue;
    const MeanSe v{r.mean, r.n > 1 ? r.standard_error : kNaN};
    const int t = r.trial - 1;
    if (r.object.empty()) {
      if (r.quantity == "cosine_similarity") d.cosine[t] = v;
      continue;
    }
    for (std::size_t o = 0; o < objects.size(); ++o) {
      if (objects[o].name != r.object) continue;
      if (r.quantity == "entropy_bits") d.algorithm_entropy[t][o] = v;
      if (r.quantity == "human_entropy_bits") d.human_entropy[t][o] = v;
    }
  }
  return d;
}

StudyResults loadStudyResults(const study::SessionStore& store, const std::string& condition,
                              const study::AnalysisOptions& options) {
  const study::ConditionResults c = study::loadConditionResults(store, condition, options);
  StudyResults r;
  if (c.table.conditions.empty()) {  // no results yet: the compared condition's empty rows
    r.table1 = table1FromStudy(c.table, condition);
    r.table1.conditions = {study::conditionLabel(condition)};
  } else {
    r.table1 = table1AllConditions(c.table);
  }
  r.fig7 = fig7FromStudy(c.fig7, c.objects, c.trials, condition);
  r.records = c.records;
  return r;
}

std::vector<std::string> writeStudyPlots(const study::SessionStore& store, const std::string& dir,
                                         const study::AnalysisOptions& options,
                                         const std::string& condition) {
  const StudyResults results = loadStudyResults(store, condition, options);
  // QCustomPlot is a QWidget: it needs a QApplication, and the offscreen platform needs no
  // display (docs/method.md "Verified on this kind of machine").
  std::unique_ptr<QApplication> own;
  if (!QApplication::instance()) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    static int argc = 1;
    static char arg0[] = "palpate";
    static char* argv[] = {arg0, nullptr};
    own = std::make_unique<QApplication>(argc, argv);
  }
  Fig7Data fig7 = results.fig7;
  fig7.reference_label = study::participantLabel(store, options);
  std::vector<std::string> files = writeFig7Plots(fig7, dir);
  // The annotation task's figure (annotation_plots.h), when its trials have confirmed labels.
  std::vector<std::string> annotation;
  if (study::hasAnnotationTables(store)) {
    const std::vector<ScoreSummary> s = study::annotationScoreSummaries(store, options);
    if (!s.empty()) {
      annotation = writeAnnotationPlots(s, dir);
      const auto per_object =
          writeConsensusFigures(study::annotationConsensus(store, options), dir);
      annotation.insert(annotation.end(), per_object.begin(), per_object.end());
    }
  }
  const std::filesystem::path md = std::filesystem::path(dir) / "report.md";
  if (std::filesystem::is_regular_file(md)) {
    std::ofstream out(md, std::ios::app);
    auto images = [&out](const std::vector<std::string>& list) {
      for (const auto& f : list) {
        const std::string name = std::filesystem::path(f).filename().string();
        if (std::filesystem::path(f).extension() == ".png")
          out << "![" << name << "](" << name << ")\n";
      }
    };
    out << "\n## Plots (Fig. 7, condition " << condition << ")\n\n";
    images(files);
    if (!annotation.empty()) {
      out << "\n### Saliency against annotators\n\n";
      images(annotation);
    }
    out << "\nAlso as PDF and SVG beside this file.\n";
    if (!out) throw Error("cannot append the plots to '" + md.string() + "'");
  }
  files.insert(files.end(), annotation.begin(), annotation.end());
  return files;
}

}  // namespace palpate::widgets

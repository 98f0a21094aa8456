// The annotation task (study/annotation_task.h): the `tasks` key, the store's annotation trials,
// strokes committed as they happen and replayed on resume, the scripted annotators, and the paper
// study with tasks: [annotation] run headless, whose exports recompute every AUC of
// saliency_scores.csv from annotations.csv and saliency_map.csv alone.

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/saliency_scores.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/export.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/study_definition.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using testing::errorOf;
using ::testing::HasSubstr;
using testing::TempDir;

// The participants of the annotation studies here: two scripted annotators.
const std::string kTwoAnnotators =
    "participants:\n"
    "  - {id: A1, kind: scripted, script: \"annotate:curvature_decile\"}\n"
    "  - {id: A2, kind: scripted, script: \"annotate:normal_edges\"}\n";

// One object, one trial, two scripted annotators.
std::string oneObjectYaml(const std::string& tasks = "tasks: [annotation]\n") {
  return "palpate_study: 1\ntitle: Annotation\nseed: 11\nbackend: sim\ntrials_per_object: 1\n"
         "objects:\n  - {name: mug, mesh: " +
         testing::ycb("025_mug.ply") + "}\n" + kTwoAnnotators + tasks;
}

std::unique_ptr<Annotator> byScript(const ParticipantRow& p) {
  return makeScriptedAnnotator(p.script);
}

std::unique_ptr<TrialBackend> simBackend(const StudyDefinition& def) {
  registerSimulationBackends();
  return makeTrialBackend("sim", def);
}

TEST(AnnotationTask, TasksKeyDefaultsToGraspsAndIsValidated) {
  const std::string where = testing::ycb("x.yaml");
  EXPECT_EQ(parseStudyDefinition(testing::smallStudyYaml(1), where).tasks,
            std::vector<Task>{Task::kGrasps});
  const StudyDefinition both =
      parseStudyDefinition(testing::smallStudyYaml(1, "tasks: [grasps, annotation]\n"), where);
  EXPECT_EQ(both.tasks, (std::vector<Task>{Task::kGrasps, Task::kAnnotation}));
  EXPECT_THAT(errorOf([&] {
                parseStudyDefinition(testing::smallStudyYaml(1, "tasks: [painting]\n"), where);
              }),
              HasSubstr("field 'tasks': unknown task 'painting'"));
  EXPECT_THAT(errorOf([&] {
                parseStudyDefinition(testing::smallStudyYaml(1, "tasks: [grasps, grasps]\n"),
                                     where);
              }),
              HasSubstr("listed twice"));
  EXPECT_THAT(
      errorOf([&] { parseStudyDefinition(testing::smallStudyYaml(1, "tasks: []\n"), where); }),
      HasSubstr("non-empty list"));
  std::string bad = oneObjectYaml();
  bad.replace(bad.find("normal_edges"), 12, "edges");
  EXPECT_THAT(errorOf([&] { parseStudyDefinition(bad, where); }),
              HasSubstr("unknown annotation rule 'edges'"));
}

TEST(AnnotationTask, GraspStudyHasNoAnnotationTablesNorOutputs) {
  const TempDir dir;
  const StudyDefinition def = parseStudyDefinition(testing::smallStudyYaml(1), dir / "s.yaml");
  SessionStore::create(dir / "store", def);
  SessionStore store(dir / "store");
  EXPECT_FALSE(hasAnnotationTables(store));
  EXPECT_TRUE(annotationTrials(store).empty());
  EXPECT_EQ(store.trials().size(), 6u);
  const ExportSummary e = exportStudy(store, dir / "export");
  EXPECT_FALSE(fs::exists(dir / "export/annotations.csv"));
  EXPECT_EQ(annotationReportSection(store, {}), "");
  for (const std::string& f : e.files) EXPECT_THAT(f, ::testing::Not(HasSubstr("saliency")));
}

TEST(AnnotationTask, AnnotationOnlyStudyHasAnnotationTrialsOnly) {
  const TempDir dir;
  const StudyDefinition def =
      parseStudyDefinition(testing::smallStudyYaml(2, "tasks: [annotation]\n"), dir / "s.yaml");
  SessionStore::create(dir / "store", def);
  SessionStore store(dir / "store");
  EXPECT_TRUE(store.trials().empty());
  const auto trials = annotationTrials(store);
  ASSERT_EQ(trials.size(), 12u);  // 2 participants x 3 objects x 2 trials
  for (const auto& t : trials) EXPECT_EQ(t.status, AnnotationStatus::kPending);
  EXPECT_EQ(trials[0].participant, "P01");
  EXPECT_EQ(trials[6].participant, "P02");
}

// `study new` and `study status` count the annotation trials (they said "0 of 0 trials
// finished" for an annotation study, before and after its run).
TEST(AnnotationTask, NewAndStatusCountTheAnnotationTrials) {
  const TempDir dir;
  const std::string yaml = testing::writeFile(dir / "a.yaml", oneObjectYaml());
  const std::string store = dir / "store";
  auto r = palpate::testing::runCli("study new " + yaml + " --store " + store);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 participant(s) = 2 annotation trials"));
  r = palpate::testing::runCli("study status " + yaml + " --store " + store);
  EXPECT_THAT(r.output, HasSubstr("0 of 0 grasp trials finished, 0 of 2 annotation trials"));
  ASSERT_EQ(palpate::testing::runCli("study run " + yaml + " --store " + store).code, 0);
  r = palpate::testing::runCli("study status " + yaml + " --store " + store);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 of 0 grasp trials finished, 2 of 2 annotation trials"));
  r = palpate::testing::runCli("study status " + yaml + " --store " + store + " --json");
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("annotation_trials"), 2);
  EXPECT_EQ(j.at("annotation_finished"), 2);
  EXPECT_EQ(j.at("participants").at(0).at("annotation").at("done"), 1);
  // Both tasks: the grasp trials and the annotation trials, each counted.
  const std::string both =
      testing::writeFile(dir / "b.yaml", oneObjectYaml("tasks: [grasps, annotation]\n"));
  r = palpate::testing::runCli("study new " + both + " --store " + (dir / "both"));
  EXPECT_THAT(r.output, HasSubstr("x 2 tasks = 4 trials (2 grasp, 2 annotation)")) << r.output;
}

TEST(AnnotationTask, StrokesAreCheckedCommittedAndReplayed) {
  const TempDir dir;
  const StudyDefinition def = parseStudyDefinition(oneObjectYaml(), dir / "s.yaml");
  SessionStore::create(dir / "store", def);
  SessionStore store(dir / "store");
  auto backend = simBackend(def);
  const std::int64_t id = annotationTrials(store).front().id;
  AnnotationStroke early;
  early.points = {0};
  EXPECT_THAT(errorOf([&] { commitStroke(store, id, early); }), HasSubstr("not active"));
  const AnnotationScene scene = beginAnnotation(store, *backend, id, "human", "");
  const std::size_t n = scene.cloud->size();
  ASSERT_GT(n, 100u);
  EXPECT_EQ(scene.saliency.size(), n);
  EXPECT_EQ(scene.geometric.size(), n);
  AnnotationStroke paint;
  paint.points = {3, 4, 5};
  paint.brush_px = 12;
  commitStroke(store, id, paint);
  AnnotationStroke erase;
  erase.kind = StrokeKind::kErase;
  erase.value = 0;
  erase.points = {4};
  commitStroke(store, id, erase);
  AnnotationStroke outside;
  outside.points = {static_cast<int>(n)};
  EXPECT_THAT(errorOf([&] { commitStroke(store, id, outside); }), HasSubstr("outside"));
  AnnotationStroke twice;
  twice.points = {7, 7};
  EXPECT_THAT(errorOf([&] { commitStroke(store, id, twice); }), HasSubstr("listed twice"));
  const auto strokes = annotationStrokes(store, id);
  ASSERT_EQ(strokes.size(), 2u);
  EXPECT_EQ(strokes[0].brush_px, 12);
  EXPECT_EQ(strokes[1].kind, StrokeKind::kErase);
  PointLabels expected(n, 0);
  expected[3] = expected[5] = 1;
  EXPECT_EQ(replayStrokes(n, strokes), expected);
  PointLabels other = expected;
  other[9] = 1;
  EXPECT_THAT(errorOf([&] { confirmAnnotation(store, id, other); }),
              HasSubstr("differ from what the trial's committed strokes leave"));
  confirmAnnotation(store, id, expected);
  EXPECT_EQ(*annotationLabels(store, id), expected);
  EXPECT_THAT(errorOf([&] { confirmAnnotation(store, id, expected); }), HasSubstr("done"));
  EXPECT_EQ(annotationTrials(store).front().subject_kind, "human");
}

// Raises `stop` after the wrapped annotator's first stroke (a kill between strokes).
class StopAfterOneStroke : public Annotator {
 public:
  StopAfterOneStroke(std::unique_ptr<Annotator> inner, std::atomic<bool>& stop)
      : inner_(std::move(inner)), stop_(stop) {}
  std::string kind() const override { return inner_->kind(); }
  std::string source() const override { return inner_->source(); }
  AnnotationAction next(const AnnotationView& view) override {
    AnnotationAction a = inner_->next(view);
    if (!a.confirm) stop_ = true;
    return a;
  }

 private:
  std::unique_ptr<Annotator> inner_;
  std::atomic<bool>& stop_;
};

TEST(AnnotationTask, StoppedBetweenStrokesResumesToTheSameLabels) {
  const TempDir dir;
  const StudyDefinition def = parseStudyDefinition(oneObjectYaml(), dir / "s.yaml");
  auto backend = simBackend(def);
  SessionStore::create(dir / "whole", def);
  {
    SessionStore store(dir / "whole");
    const AnnotationRunSummary s = runAnnotations(store, *backend, byScript);
    EXPECT_EQ(s.trials_done, 2u);
    EXPECT_FALSE(s.stopped);
  }
  SessionStore::create(dir / "stopped", def);
  std::atomic<bool> stop{false};
  {
    SessionStore store(dir / "stopped");
    AnnotationRunOptions ro;
    ro.stop = &stop;
    const AnnotationRunSummary s = runAnnotations(
        store, *backend,
        [&](const ParticipantRow& p) {
          return std::make_unique<StopAfterOneStroke>(byScript(p), stop);
        },
        ro);
    EXPECT_TRUE(s.stopped);
    const auto t = annotationTrials(store).front();
    EXPECT_EQ(t.status, AnnotationStatus::kActive);
    EXPECT_EQ(annotationStrokes(store, t.id).size(), 1u);  // the committed stroke is kept
  }
  {
    SessionStore store(dir / "stopped");  // a new process: the store as it was left
    const AnnotationRunSummary s = runAnnotations(store, *backend, byScript);
    EXPECT_EQ(s.trials_done, 2u);
  }
  SessionStore whole(dir / "whole"), resumed(dir / "stopped");
  const auto a = annotationTrials(whole), b = annotationTrials(resumed);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k].subject_kind, "scripted");
    EXPECT_EQ(b[k].subject_source, a[k].subject_source);
    const auto la = annotationLabels(whole, a[k].id), lb = annotationLabels(resumed, b[k].id);
    ASSERT_TRUE(la && lb);
    EXPECT_EQ(*la, *lb) << a[k].participant;
    EXPECT_EQ(annotationStrokes(whole, a[k].id).size(), annotationStrokes(resumed, b[k].id).size());
  }
}

// ---- the paper study, headless through the command line ----

using CsvRows = std::vector<std::map<std::string, std::string>>;

CsvRows readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  CsvRows rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::map<std::string, std::string> row;
    std::string cell;
    for (const std::string& h : header) {
      std::getline(ss, cell, ',');
      row[h] = cell;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// paper_study.yaml with tasks: [annotation] and two scripted annotators, paths made absolute.
std::string paperAnnotationYaml() {
  const fs::path studies = fs::path(PALPATE_SAMPLES).parent_path() / "studies";
  std::ifstream in(studies / "paper_study.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (std::size_t at; (at = text.find(" ../")) != std::string::npos;) {
    text.replace(at, 4, " " + (studies.parent_path() / "").string());
  }
  text = text.substr(0, text.find("\nparticipants:"));
  return text + "\n" + kTwoAnnotators + "tasks: [annotation]\n";
}

TEST(AnnotationStudy, PaperStudyRunsHeadlessAndItsExportsRecomputeEveryAuc) {
  const TempDir dir;
  const std::string yaml = testing::writeFile(dir / "paper_annotation.yaml", paperAnnotationYaml());
  const std::string store = dir / "store";
  auto r = palpate::testing::runCli("study run " + yaml + " --store " + store);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ran 44 annotation trial(s); 44 of 44 finished"));
  r = palpate::testing::runCli("study export " + yaml + " --store " + store + " --out " +
                               (dir / "export"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = palpate::testing::runCli("study report " + yaml + " --store " + store + " --out " +
                               (dir / "report") + " --include-scripted");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream md(dir / "report/report.md");
  std::stringstream report;
  report << md.rdbuf();
  EXPECT_THAT(report.str(), HasSubstr("## Saliency against annotators"));
  EXPECT_THAT(report.str(), HasSubstr("44 annotation(s) by 2 annotator(s) of 22 scene(s)"));
  for (const char* row :
       {"| annotators | consensus | fleiss_kappa |", "| ceiling | each annotator | auc_judd |",
        "| algorithm | each annotator | auc_judd |", "| geometric | each annotator | nss |",
        "| random | consensus | cc |"}) {
    EXPECT_THAT(report.str(), HasSubstr(row));
  }

  // Per (object, trial): the maps from saliency_map.csv, each annotator's labels from
  // annotations.csv; every AUC of saliency_scores.csv recomputed from them alone.
  using Key = std::pair<std::string, std::string>;
  std::map<Key, std::map<std::string, std::vector<double>>> maps;
  for (const auto& row : readCsv(dir / "export/saliency_map.csv")) {
    auto& m = maps[{row.at("object"), row.at("trial")}];
    for (const char* c : {"saliency", "salient", "geometric", "random"}) {
      m[c].push_back(std::stod(row.at(c)));
    }
  }
  std::map<Key, std::map<std::string, PointLabels>> labels;
  for (const auto& row : readCsv(dir / "export/annotations.csv")) {
    EXPECT_EQ(row.at("subject_kind"), "scripted");
    labels[{row.at("object"), row.at("trial")}][row.at("participant")].push_back(
        static_cast<std::uint8_t>(std::stoi(row.at("label"))));
  }
  ASSERT_EQ(maps.size(), 22u);
  ASSERT_EQ(labels.size(), 22u);
  std::size_t checked = 0;
  for (const auto& row : readCsv(dir / "export/saliency_scores.csv")) {
    if (row.at("metric") != "auc_judd") continue;
    const Key key{row.at("object"), row.at("trial")};
    const auto& m = maps.at(key);
    const auto& people = labels.at(key);
    const std::string who = row.at("who"), map = row.at("map");
    PointLabels truth;
    if (who == "consensus") {
      truth = majorityLabels(consensusMap({people.at("A1"), people.at("A2")}));
    } else {
      truth = people.at(who);
    }
    std::vector<double> values;
    if (map == "algorithm") values = m.at("saliency");
    if (map == "geometric") values = m.at("geometric");
    if (map == "random") values = m.at("random");
    if (map == "ceiling") {
      const PointLabels& other = people.at(who == "A1" ? "A2" : "A1");
      values.assign(other.begin(), other.end());
    }
    ASSERT_FALSE(values.empty()) << map;
    const double expected = aucJudd(values, truth);
    if (row.at("value").empty()) {
      EXPECT_TRUE(std::isnan(expected)) << key.first << " " << who << " " << map;
    } else {
      EXPECT_NEAR(std::stod(row.at("value")), expected, 1e-12)
          << key.first << " " << who << " " << map;
    }
    ++checked;
  }
  // 22 scenes x (3 maps x (2 annotators + consensus) + 2 ceiling rows).
  EXPECT_EQ(checked, 22u * 11u);
}

}  // namespace
}  // namespace palpate::study

// The annotation task's scores, exports and report section (annotation_task.h; docs/method.md
// "Saliency against annotators").

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "annotation_store_internal.h"
#include "number_text.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/annotation_task.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

using detail::fixed;
using detail::num;

// The random baseline's seed of a scene: the study seed and the scene only.
std::uint64_t sceneSeed(std::uint64_t study_seed, int object_index, int trial_index) {
  return deriveSeed(study_seed, {8, static_cast<std::uint64_t>(object_index),
                                 static_cast<std::uint64_t>(trial_index)});
}

bool included(const AnnotationTrialRow& t, const AnalysisOptions& options) {
  if (t.status != AnnotationStatus::kDone) return false;
  if (t.subject_kind != "human" && !options.include_scripted) return false;
  return !t.pilot || options.include_pilot;
}

// Confirmed trials by scene (object, trial), in object then trial order.
std::map<std::pair<int, int>, std::vector<AnnotationTrialRow>> trialsByScene(
    const SessionStore& store, const AnalysisOptions& options) {
  std::map<std::pair<int, int>, std::vector<AnnotationTrialRow>> out;
  for (const AnnotationTrialRow& t : annotationTrials(store)) {
    if (included(t, options)) out[{t.object_index, t.trial_index}].push_back(t);
  }
  return out;
}

class Csv {
 public:
  explicit Csv(const std::string& path) : path_(path), out_(path, std::ios::binary) {
    if (!out_) throw Error("cannot write '" + path + "' (no such folder or no permission?)");
  }
  std::ostream& os() { return out_; }
  void close() {
    out_.close();
    if (!out_) throw Error("writing '" + path_ + "' failed (disk full?)");
  }

 private:
  std::string path_;
  std::ofstream out_;
};

void writeAnnotations(const SessionStore& store, const std::string& path,
                      const std::map<std::pair<int, int>, std::vector<AnnotationTrialRow>>& scenes,
                      AnnotationExportSummary& summary) {
  Csv csv(path);
  csv.os() << "object,trial,participant,subject_kind,pilot,point,x,y,z,label\n";
  for (const auto& [key, trials] : scenes) {
    const AnnotationScene scene = *annotationScene(store, key.first, key.second);
    for (const AnnotationTrialRow& t : trials) {
      const PointLabels labels = *annotationLabels(store, t.id);
      ++summary.annotations;
      const std::string head = csvField(t.object) + "," + std::to_string(t.trial_index + 1) + "," +
                               csvField(t.participant) + "," + t.subject_kind + "," +
                               (t.pilot ? "1" : "0") + ",";
      for (std::size_t i = 0; i < labels.size(); ++i) {
        const PointT& p = (*scene.cloud)[i];
        csv.os() << head << i << "," << num(p.x) << "," << num(p.y) << "," << num(p.z) << ","
                 << static_cast<int>(labels[i]) << "\n";
      }
    }
  }
  csv.close();
}

void writeMaps(const SessionStore& store, const std::string& path,
               const std::map<std::pair<int, int>, std::vector<AnnotationTrialRow>>& scenes,
               AnnotationExportSummary& summary) {
  Csv csv(path);
  csv.os() << "object,trial,point,saliency,salient,geometric,random\n";
  const std::uint64_t seed = store.definition().seed;
  for (const auto& [key, trials] : scenes) {
    const AnnotationScene scene = *annotationScene(store, key.first, key.second);
    const std::vector<double> random =
        randomMap(scene.saliency.size(), sceneSeed(seed, key.first, key.second));
    ++summary.scenes;
    const std::string head = csvField(trials.front().object) + "," + std::to_string(key.second + 1);
    for (std::size_t i = 0; i < scene.saliency.size(); ++i) {
      csv.os() << head << "," << i << "," << num(scene.saliency[i]) << ","
               << static_cast<int>(scene.salient[i]) << "," << num(scene.geometric[i]) << ","
               << num(random[i]) << "\n";
    }
  }
  csv.close();
}

// The report's tables: pooled summaries, then agreement per object.
std::vector<ScoreSummary> summariesOf(const std::vector<SceneScores>& scores, std::uint64_t seed) {
  std::vector<ScoreRow> all;
  for (const SceneScores& s : scores) all.insert(all.end(), s.rows.begin(), s.rows.end());
  return summarizeScores(all, seed);
}

void reportSummaries(std::ostringstream& md, const std::vector<SceneScores>& scores,
                     std::uint64_t seed) {
  const std::vector<ScoreSummary> summaries = summariesOf(scores, seed);
  md << "| map | against | metric | n | mean | 95% interval |\n|---|---|---|---:|---:|---|\n";
  for (const char* map : {"annotators", "ceiling", "algorithm", "geometric", "random"}) {
    for (const ScoreSummary& s : summaries) {
      if (s.map != map) continue;
      md << "| " << s.map << " | " << (s.consensus ? "consensus" : "each annotator") << " | "
         << s.metric << " | " << s.n << " | " << fixed(s.mean, 3) << " | ["
         << fixed(s.interval.lower, 3) << ", " << fixed(s.interval.upper, 3) << "] |\n";
    }
  }
  md << "\nAgreement per object (mean over its trials):\n\n| object | trials | annotators | "
        "Fleiss' kappa | pairwise IoU |\n|---|---:|---:|---:|---:|\n";
  std::map<std::string, std::vector<const SceneScores*>> by_object;
  for (const SceneScores& s : scores) by_object[s.object].push_back(&s);
  for (const auto& [object, list] : by_object) {
    double kappa = 0, iou = 0;
    std::size_t nk = 0, ni = 0;
    std::set<std::string> people;
    for (const SceneScores* s : list) {
      people.insert(s->participants.begin(), s->participants.end());
      for (const ScoreRow& r : s->rows) {
        if (r.map != "annotators" || !std::isfinite(r.value)) continue;
        if (r.metric == "fleiss_kappa") kappa += r.value, ++nk;
        if (r.metric == "pairwise_iou") iou += r.value, ++ni;
      }
    }
    md << "| " << object << " | " << list.size() << " | " << people.size() << " | "
       << fixed(nk ? kappa / nk : NAN, 3) << " | " << fixed(ni ? iou / ni : NAN, 3) << " |\n";
  }
}

}  // namespace

std::vector<SceneScores> scoreAnnotations(const SessionStore& store,
                                          const AnalysisOptions& options) {
  std::vector<SceneScores> out;
  if (!hasAnnotationTables(store)) return out;
  const std::uint64_t seed = store.definition().seed;
  for (const auto& [key, trials] : trialsByScene(store, options)) {
    const AnnotationScene scene = *annotationScene(store, key.first, key.second);
    SceneScores s;
    s.object = trials.front().object;
    s.trial_index = key.second;
    ScoringInput in;
    in.algorithm = scene.saliency;
    in.algorithm_salient = scene.salient;
    in.geometric = scene.geometric;
    in.seed = sceneSeed(seed, key.first, key.second);
    for (const AnnotationTrialRow& t : trials) {
      in.annotators.push_back(*annotationLabels(store, t.id));
      in.names.push_back(t.participant);
      s.participants.push_back(t.participant);
    }
    s.rows = scoreSaliencyAgainstAnnotators(in);
    out.push_back(std::move(s));
  }
  return out;
}

AnnotationExportSummary exportAnnotations(const SessionStore& store, const std::string& dir) {
  AnnotationExportSummary summary;
  if (!hasAnnotationTables(store)) return summary;
  const AnalysisOptions everyone{true, true};
  const auto scenes = trialsByScene(store, everyone);
  auto path = [&](const char* name) {
    summary.files.push_back(fs::absolute(fs::path(dir) / name).string());
    return summary.files.back();
  };
  writeAnnotations(store, path("annotations.csv"), scenes, summary);
  writeMaps(store, path("saliency_map.csv"), scenes, summary);
  Csv csv(path("saliency_scores.csv"));
  csv.os() << "object,trial,who,map,metric,value\n";
  for (const SceneScores& s : scoreAnnotations(store, everyone)) {
    for (const ScoreRow& r : s.rows) {
      csv.os() << csvField(s.object) << "," << s.trial_index + 1 << "," << csvField(r.who) << ","
               << r.map << "," << r.metric << "," << num(r.value) << "\n";
      ++summary.score_rows;
    }
  }
  csv.close();
  return summary;
}

std::vector<SceneConsensus> annotationConsensus(const SessionStore& store,
                                                const AnalysisOptions& options) {
  std::vector<SceneConsensus> out;
  if (!hasAnnotationTables(store)) return out;
  for (const auto& [key, trials] : trialsByScene(store, options)) {
    const AnnotationScene scene = *annotationScene(store, key.first, key.second);
    std::vector<PointLabels> labels;
    for (const AnnotationTrialRow& t : trials) labels.push_back(*annotationLabels(store, t.id));
    SceneConsensus c;
    c.object = trials.front().object;
    c.trial_index = key.second;
    c.annotators = labels.size();
    c.cloud = scene.cloud;
    c.saliency = scene.saliency;
    c.consensus = consensusMap(labels);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ScoreSummary> annotationScoreSummaries(const SessionStore& store,
                                                   const AnalysisOptions& options) {
  return summariesOf(scoreAnnotations(store, options), store.definition().seed);
}

std::string annotationReportSection(const SessionStore& store, const AnalysisOptions& options) {
  if (!hasAnnotationTables(store)) return "";
  const std::vector<SceneScores> scores = scoreAnnotations(store, options);
  std::ostringstream md;
  md << "\n## Saliency against annotators\n\n";
  if (scores.empty()) {
    md << "No included annotation is confirmed yet (confirmed trials of human, non-pilot "
          "participants; use --include-scripted / --include-pilot for others).\n";
    return md.str();
  }
  std::size_t annotations = 0;
  std::set<std::string> people;
  for (const SceneScores& s : scores) {
    annotations += s.participants.size();
    people.insert(s.participants.begin(), s.participants.end());
  }
  md << annotations << " annotation(s) by " << people.size() << " annotator(s) of " << scores.size()
     << " scene(s) (object, trial). The algorithm's saliency map, the "
     << "curvature map (geometric) and a uniform random map (chance) are scored against each "
        "annotator (AUC-Judd, NSS, IoU and F1 of the salient flag) and against the consensus "
        "(CC with the mean label; the others against the majority labels); the ceiling is the "
        "other annotators' consensus scored the same way against each annotator "
        "(docs/method.md \"Saliency against annotators\"). Mean over the annotations (or "
        "scenes, for the consensus and agreement rows) with a bootstrap 95% interval.\n\n";
  reportSummaries(md, scores, store.definition().seed);
  md << "\nThe figure saliency_vs_annotators.png (under Plots, drawn when the GUI part is "
        "built) shows the AUC-Judd, NSS and CC rows: each map's mean with its interval, chance "
        "and the ceiling marked; saliency_vs_consensus_OBJECT.png shows the algorithm's map "
        "beside the annotators' consensus for each object. saliency_map.csv and annotations.csv "
        "(palpate study export) "
        "hold the algorithm's map and every annotation per point.\n";
  return md.str();
}

}  // namespace palpate::study

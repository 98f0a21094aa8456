// palpate score-saliency --map MAP.ply --labels A.ply [B.ply ...] [--out DIR]: the saliency map
// scored against annotations of its points, with the chance and geometric baselines and, with two
// annotations or more, their agreement and the leave-one-annotator-out ceiling (docs/method.md
// "Saliency against annotators").

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "palpate/core/annotation_files.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/normals.h"
#include "palpate/core/saliency_scores.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;

struct ScoreSaliencyOptions {
  std::string map;
  std::vector<std::string> labels;
  std::string out;
  std::uint64_t seed = 1;
};

// Each annotation's name: its file name without extension, made unique by its folders.
std::vector<std::string> annotationNames(const std::vector<std::string>& paths) {
  std::vector<std::vector<std::string>> candidates;
  for (const std::string& p : paths) {
    const fs::path path(p);
    candidates.push_back(
        {path.stem().string(), (path.parent_path().filename() / path.stem()).string(), p});
  }
  return injectiveNames(paths, candidates);
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

void writeRows(const fs::path& path, const std::vector<ScoreRow>& rows) {
  std::ofstream out(path);
  out << "who,map,metric,value\n";
  for (const ScoreRow& r : rows) {
    out << r.who << "," << r.map << "," << r.metric << "," << number(r.value) << "\n";
  }
  out.flush();
  if (!out) throw Error("cannot write '" + path.string() + "' (disk full or no permission?)");
}

nlohmann::json summaryJson(const std::vector<ScoreSummary>& summaries) {
  nlohmann::json rows = nlohmann::json::array();
  auto value = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (const ScoreSummary& s : summaries) {
    rows.push_back({{"map", s.map},
                    {"metric", s.metric},
                    {"who", s.consensus ? "consensus" : "annotators"},
                    {"n", s.n},
                    {"mean", value(s.mean)},
                    {"interval_95", {value(s.interval.lower), value(s.interval.upper)}}});
  }
  return rows;
}

void printSummaries(const std::vector<ScoreSummary>& summaries, std::size_t annotations) {
  std::cout << "map         against      metric        mean     95% interval (over " << annotations
            << " annotation" << (annotations == 1 ? "" : "s") << ")\n";
  for (const ScoreSummary& s : summaries) {
    std::cout << std::left << std::setw(12) << s.map << std::setw(13)
              << (s.consensus ? "consensus" : "annotators") << std::setw(14) << s.metric
              << std::right << std::setw(8) << number(std::round(s.mean * 1000) / 1000);
    if (s.n > 1) {
      std::cout << "  [" << number(std::round(s.interval.lower * 1000) / 1000) << ", "
                << number(std::round(s.interval.upper * 1000) / 1000) << "]";
    }
    std::cout << "\n";
  }
}

void runScoreSaliency(const ScoreSaliencyOptions& o) {
  const SaliencyMapFile map = loadSaliencyMapFile(o.map);
  ScoringInput in;
  in.algorithm = map.saliency;
  in.algorithm_salient = map.salient;
  in.names = annotationNames(o.labels);
  in.seed = o.seed;
  for (const std::string& path : o.labels) {
    AnnotationFile labels = loadAnnotationFile(path);
    checkSamePoints(*map.cloud, o.map, *labels.cloud, path);
    in.annotators.push_back(std::move(labels.labels));
  }
  in.geometric = curvatureMap(computeNormals(*map.cloud));
  const std::vector<ScoreRow> rows = scoreSaliencyAgainstAnnotators(in);
  const std::vector<ScoreSummary> summaries = summarizeScores(rows, o.seed);
  std::cout << fs::path(o.map).filename().string() << ": " << map.cloud->size() << " points, "
            << std::count(map.salient.begin(), map.salient.end(), 1) << " salient"
            << (map.has_salient ? "" : " (saliency >= 0.5: the file has no 'salient' field)")
            << "; " << o.labels.size() << " annotation" << (o.labels.size() == 1 ? "" : "s")
            << "\n";
  printSummaries(summaries, o.labels.size());
  if (o.out.empty()) return;
  ensureDirectory(o.out);
  writeRows(fs::path(o.out) / "saliency_scores.csv", rows);
  nlohmann::json summary = {{"map", o.map},      {"labels", o.labels},
                            {"names", in.names}, {"points", map.cloud->size()},
                            {"seed", o.seed},    {"summaries", summaryJson(summaries)}};
  writeJsonFile((fs::path(o.out) / "summary.json").string(), summary);
  std::cout << "-> " << o.out << "\n";
}

const RegisterCommand kRegister("score-saliency", [](CLI::App& parent) {
  auto o = std::make_shared<ScoreSaliencyOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "score-saliency",
      "Score a saliency map against painted annotations of its points (AUC-Judd, NSS, CC, IoU, "
      "F1), with chance and curvature baselines, agreement and the ceiling");
  cmd->add_option("--map", o->map,
                  "Saliency map: a PLY/PCD with a per-vertex 'saliency' "
                  "(e.g. palpate saliency's saliency.ply)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--labels", o->labels,
                  "Annotations of the map's points: PLY/PCD files with a per-vertex 'label' "
                  "(1 painted, 0 not)")
      ->required()
      ->expected(1, -1)
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Folder for saliency_scores.csv and summary.json");
  cmd->add_option("--seed", o->seed, "Seed of the random baseline and the bootstrap")
      ->capture_default_str();
  cmd->callback([o] { runScoreSaliency(*o); });
});

}  // namespace
}  // namespace palpate::app

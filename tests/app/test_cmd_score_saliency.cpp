// palpate score-saliency: a real saliency.ply (palpate saliency on milk_color.pcd) scored against
// annotation files; every score the command writes is checked against core's metrics on the same
// vectors, and mismatched files are refused with exit code 2 and a message naming them.

#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/annotation_files.h"
#include "palpate/core/saliency_scores.h"
#include "temp_dir.h"

namespace {

using palpate::AnnotationRule;
using palpate::PointLabels;
using palpate::testing::CliResult;
using palpate::testing::readJsonFile;
using palpate::testing::runCli;
using palpate::testing::TempDir;

class ScoreSaliencyCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("palpate-score-saliency");
    const CliResult r = runCli("saliency " + std::string(PALPATE_TEST_DATA) +
                               "/milk_color.pcd --out " + (dir_->fsPath() / "map").string());
    ASSERT_EQ(r.code, 0) << r.output;
    map_ = (dir_->fsPath() / "map" / "saliency.ply").string();
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // An annotation of the map's points written to the suite's folder.
  static std::string writeLabels(const std::string& name, const palpate::Cloud& cloud,
                                 const PointLabels& labels) {
    const std::string path = (dir_->fsPath() / (name + ".ply")).string();
    palpate::saveAnnotationFile(path, cloud, labels);
    return path;
  }

  static std::unique_ptr<TempDir> dir_;
  static std::string map_;
};
std::unique_ptr<TempDir> ScoreSaliencyCommand::dir_;
std::string ScoreSaliencyCommand::map_;

// saliency_scores.csv as (who, map, metric) -> value.
std::map<std::tuple<std::string, std::string, std::string>, double> readScores(
    const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "who,map,metric,value");
  std::map<std::tuple<std::string, std::string, std::string>, double> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string who, map, metric, value;
    std::getline(ss, who, ',');
    std::getline(ss, map, ',');
    std::getline(ss, metric, ',');
    std::getline(ss, value, ',');
    out[{who, map, metric}] = value == "NaN" ? std::nan("") : std::stod(value);
  }
  return out;
}

TEST_F(ScoreSaliencyCommand, ScoresAgainstTwoAnnotationsAsCoreDoes) {
  const palpate::SaliencyMapFile map = palpate::loadSaliencyMapFile(map_);
  ASSERT_TRUE(map.has_salient);
  // Annotator "flag" painted exactly the map's salient points; "edges" the normal_edges rule.
  const PointLabels edges = palpate::scriptedAnnotation(*map.cloud, AnnotationRule::kNormalEdges);
  const std::string a = writeLabels("flag", *map.cloud, map.salient);
  const std::string b = writeLabels("edges", *map.cloud, edges);
  const TempDir out;
  const CliResult r =
      runCli("score-saliency --map " + map_ + " --labels " + a + " " + b + " --out " + out.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 annotations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fleiss_kappa"), std::string::npos) << r.output;
  const auto scores = readScores(out.path() + "/saliency_scores.csv");
  // The salient flag against itself: IoU and F1 exactly 1.
  EXPECT_DOUBLE_EQ(scores.at({"flag", "algorithm", "iou"}), 1.0);
  EXPECT_DOUBLE_EQ(scores.at({"flag", "algorithm", "f1"}), 1.0);
  EXPECT_NEAR(scores.at({"flag", "algorithm", "auc_judd"}),
              palpate::aucJudd(map.saliency, map.salient), 1e-9);
  EXPECT_NEAR(scores.at({"edges", "algorithm", "nss"}),
              palpate::normalizedScanpathSaliency(map.saliency, edges), 1e-9);
  const std::vector<double> consensus = palpate::consensusMap({map.salient, edges});
  EXPECT_NEAR(scores.at({"consensus", "algorithm", "cc"}),
              palpate::pearsonCorrelation(map.saliency, consensus), 1e-9);
  EXPECT_NEAR(scores.at({"consensus", "annotators", "fleiss_kappa"}),
              palpate::fleissKappa({map.salient, edges}), 1e-9);
  EXPECT_NEAR(scores.at({"consensus", "annotators", "pairwise_iou"}),
              palpate::labelOverlap(map.salient, edges).iou, 1e-9);
  // The ceiling for "flag" is the other annotation itself (one other): its AUC is that of the
  // edges labels used as a map.
  std::vector<double> edge_map(edges.begin(), edges.end());
  EXPECT_NEAR(scores.at({"flag", "ceiling", "auc_judd"}), palpate::aucJudd(edge_map, map.salient),
              1e-9);
  for (const char* m : {"random", "geometric"}) {
    EXPECT_TRUE(scores.count({"edges", m, "auc_judd"})) << m;
  }
  const auto summary = readJsonFile(out.path() + "/summary.json");
  EXPECT_EQ(summary["names"], (nlohmann::json{"flag", "edges"}));
  EXPECT_EQ(summary["points"].get<std::size_t>(), map.cloud->size());
}

TEST_F(ScoreSaliencyCommand, RefusesLabelsOfAnotherCloud) {
  const palpate::SaliencyMapFile map = palpate::loadSaliencyMapFile(map_);
  // One point fewer.
  palpate::Cloud fewer = *map.cloud;
  fewer.points.pop_back();
  fewer.width = fewer.points.size();
  PointLabels labels(fewer.size(), 0);
  labels[0] = 1;
  const std::string short_file = writeLabels("short", fewer, labels);
  CliResult r = runCli("score-saliency --map " + map_ + " --labels " + short_file);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("short.ply' has " + std::to_string(fewer.size()) + " points"),
            std::string::npos)
      << r.output;
  // Same count, one point moved by 2 mm.
  palpate::Cloud moved = *map.cloud;
  moved[5].x += 0.002f;
  const std::string moved_file = writeLabels("moved", moved, PointLabels(moved.size(), 1));
  r = runCli("score-saliency --map " + map_ + " --labels " + moved_file);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("point 5 of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("same points in the same order"), std::string::npos) << r.output;
}

TEST_F(ScoreSaliencyCommand, RefusesFilesWithoutTheirField) {
  // The map as labels: it has no 'label'... it has one (the combined label), of other values.
  CliResult r = runCli("score-saliency --map " + map_ + " --labels " + map_);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("an annotation's labels are 1 (painted) or 0 (not)"), std::string::npos)
      << r.output;
  // An annotation as the map: no 'saliency'.
  const palpate::SaliencyMapFile map = palpate::loadSaliencyMapFile(map_);
  const std::string labels = writeLabels("plain", *map.cloud, map.salient);
  r = runCli("score-saliency --map " + labels + " --labels " + labels);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no 'saliency' field"), std::string::npos) << r.output;
  r = runCli("score-saliency --map " + map_);
  EXPECT_EQ(r.code, 2) << r.output;
}

}  // namespace

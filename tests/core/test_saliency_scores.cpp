// Known answers of the saliency-against-annotators metrics (core/saliency_scores.h): every
// expected value below is worked out by hand in the comment beside it.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/core/saliency_scores.h"
#include "saliency_shapes.h"

namespace palpate {
namespace {

using test::distanceToBoxEdge;
using test::shapeBox;

double rowValue(const std::vector<ScoreRow>& rows, const std::string& who, const std::string& map,
                const std::string& metric) {
  for (const ScoreRow& r : rows) {
    if (r.who == who && r.map == map && r.metric == metric) return r.value;
  }
  ADD_FAILURE() << "no row " << who << " / " << map << " / " << metric;
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(SaliencyScores, AucJuddByHand) {
  // P = 2 painted (0.9, 0.7), N = 3. Threshold 0.9: TPR 1/2, FPR 0 -> (0, 0.5); threshold 0.7:
  // TPR 1, FPR 1/3 (0.8 is above) -> (1/3, 1); then (1, 1).
  // Area: 0 + (1/3)(0.5 + 1)/2 + (2/3)(1) = 0.25 + 2/3 = 11/12.
  EXPECT_NEAR(aucJudd({0.9, 0.8, 0.7, 0.6, 0.5}, {1, 0, 1, 0, 0}), 11.0 / 12.0, 1e-12);
  // A perfect map: threshold 0.9 -> (0, 1), then (1, 1): area 1.
  EXPECT_NEAR(aucJudd({0.9, 0.1, 0.2}, {1, 0, 0}), 1.0, 1e-12);
  // The worst: the painted point lowest. Threshold 0.1: (1, 1) at once: area 1/2 (the diagonal;
  // AUC-Judd never goes below the chord from the origin to its first threshold).
  EXPECT_NEAR(aucJudd({0.9, 0.8, 0.1}, {0, 0, 1}), 0.5, 1e-12);
  // Thresholds only at painted values: 0.95 (unpainted) and 0.5 (unpainted) around 0.9 (painted).
  // Threshold 0.9: TPR 1, FPR 1/2 -> (0.5, 1). Area 0.5 * 0.5 + 0.5 * 1 = 0.75.
  EXPECT_NEAR(aucJudd({0.5, 0.9, 0.95}, {0, 1, 0}), 0.75, 1e-12);
}

TEST(SaliencyScores, AucJuddTiesCountTogether) {
  // A constant map: one threshold with TPR = FPR = 1: the diagonal, 0.5.
  EXPECT_NEAR(aucJudd({0.3, 0.3, 0.3, 0.3}, {1, 0, 0, 1}), 0.5, 1e-12);
  // The painted point tied with two unpainted ones: threshold 0.5 gives TPR 1, FPR 2/3:
  // area (2/3)(0 + 1)/2 + (1/3)(1) = 2/3.
  EXPECT_NEAR(aucJudd({0.5, 0.5, 0.5, 0.2}, {1, 0, 0, 0}), 2.0 / 3.0, 1e-12);
  // The order of the points does not matter.
  EXPECT_NEAR(aucJudd({0.2, 0.5, 0.5, 0.5}, {0, 0, 1, 0}), 2.0 / 3.0, 1e-12);
}

TEST(SaliencyScores, AucJuddUndefinedAndBadInput) {
  EXPECT_TRUE(std::isnan(aucJudd({0.1, 0.2}, {0, 0})));  // nothing painted
  EXPECT_TRUE(std::isnan(aucJudd({0.1, 0.2}, {1, 1})));  // everything painted
  EXPECT_THROW(aucJudd({0.1, 0.2}, {1}), Error);
  EXPECT_THROW(aucJudd({0.1, std::nan("")}, {1, 0}), Error);
}

TEST(SaliencyScores, NssByHand) {
  // Map 1, 2, 3, 4: mean 2.5, population variance (2.25 + 0.25 + 0.25 + 2.25) / 4 = 1.25.
  const double sd = std::sqrt(1.25);
  EXPECT_NEAR(normalizedScanpathSaliency({1, 2, 3, 4}, {0, 0, 0, 1}), 1.5 / sd, 1e-12);
  // Points 1 and 4 painted: z = -1.5/sd and +1.5/sd, mean 0.
  EXPECT_NEAR(normalizedScanpathSaliency({1, 2, 3, 4}, {1, 0, 0, 1}), 0.0, 1e-12);
  EXPECT_NEAR(normalizedScanpathSaliency({1, 2, 3, 4}, {1, 1, 0, 0}), -1.0 / sd, 1e-12);
  EXPECT_TRUE(std::isnan(normalizedScanpathSaliency({2, 2, 2}, {1, 0, 0})));  // constant
  EXPECT_TRUE(std::isnan(normalizedScanpathSaliency({1, 2, 3}, {0, 0, 0})));  // none painted
}

TEST(SaliencyScores, PearsonByHand) {
  EXPECT_NEAR(pearsonCorrelation({1, 2, 3}, {2, 4, 6}), 1.0, 1e-12);
  EXPECT_NEAR(pearsonCorrelation({1, 2, 3}, {3, 2, 1}), -1.0, 1e-12);
  // Deviations (-1.5, -0.5, 0.5, 1.5) and (-1.5, 0.5, -0.5, 1.5): 4 / sqrt(5 * 5) = 0.8.
  EXPECT_NEAR(pearsonCorrelation({1, 2, 3, 4}, {1, 3, 2, 4}), 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(pearsonCorrelation({1, 1, 1}, {1, 2, 3})));
  EXPECT_THROW(pearsonCorrelation({1, 2}, {1, 2, 3}), Error);
}

TEST(SaliencyScores, OverlapByHand) {
  // a = {0, 1, 4}, b = {0, 2, 4}: both 2, union 4 -> IoU 1/2; F1 = 2 * 2 / (3 + 3) = 2/3.
  const Overlap o = labelOverlap({1, 1, 0, 0, 1}, {1, 0, 1, 0, 1});
  EXPECT_EQ(o.both, 2u);
  EXPECT_NEAR(o.iou, 0.5, 1e-12);
  EXPECT_NEAR(o.f1, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(labelOverlap({1, 0}, {0, 1}).iou, 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(labelOverlap({0, 0}, {0, 0}).iou));
  EXPECT_TRUE(std::isnan(labelOverlap({0, 0}, {0, 0}).f1));
}

// A: 1 1 0 0, B: 1 0 0 0, C: 1 1 1 0 (three annotators, four points).
const std::vector<PointLabels> kThree{{1, 1, 0, 0}, {1, 0, 0, 0}, {1, 1, 1, 0}};

TEST(SaliencyScores, FleissKappaAndPairwiseIouByHand) {
  // Painted counts per point 3, 2, 1, 0 of n = 3. P_i = (yes^2 + no^2 - n) / (n (n - 1)):
  // 1, 1/3, 1/3, 1 -> P = 2/3. p_yes = 6/12 = 1/2, Pe = 1/4 + 1/4 = 1/2.
  // kappa = (2/3 - 1/2) / (1 - 1/2) = 1/3.
  EXPECT_NEAR(fleissKappa(kThree), 1.0 / 3.0, 1e-12);
  // IoU: AB 1/2, AC 2/3, BC 1/3 -> mean 1/2.
  EXPECT_NEAR(meanPairwiseIou(kThree), 0.5, 1e-12);
  // Perfect agreement on a mixed labelling: P = 1, Pe = 1/2 -> 1.
  EXPECT_NEAR(fleissKappa({{1, 0, 1, 0}, {1, 0, 1, 0}}), 1.0, 1e-12);
  // Complete disagreement of two annotators: P = 0, Pe = 1/2 -> -1.
  EXPECT_NEAR(fleissKappa({{1, 0}, {0, 1}}), -1.0, 1e-12);
  // Nobody painted anything: Pe = 1, undefined.
  EXPECT_TRUE(std::isnan(fleissKappa({{0, 0}, {0, 0}})));
  EXPECT_TRUE(std::isnan(fleissKappa({{1, 0}})));
  EXPECT_TRUE(std::isnan(meanPairwiseIou({{1, 0}})));
}

TEST(SaliencyScores, ConsensusAndMajority) {
  const std::vector<double> c = consensusMap(kThree);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NEAR(c[0], 1.0, 1e-12);
  EXPECT_NEAR(c[1], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(c[2], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(c[3], 0.0, 1e-12);
  EXPECT_EQ(majorityLabels(c), (PointLabels{1, 1, 0, 0}));
  EXPECT_THROW(consensusMap({}), Error);
  EXPECT_THROW(consensusMap({{1, 0}, {1}}), Error);
}

TEST(SaliencyScores, TableRowsByHand) {
  ScoringInput in;
  in.algorithm = {0.9, 0.6, 0.3, 0.1};
  in.algorithm_salient = {1, 0, 0, 0};
  in.annotators = kThree;
  in.names = {"A", "B", "C"};
  const std::vector<ScoreRow> rows = scoreSaliencyAgainstAnnotators(in);
  // Against A (points 0, 1 painted): the map orders them first: AUC 1. The flag {0} vs {0, 1}:
  // IoU 1/2, F1 2/3.
  EXPECT_NEAR(rowValue(rows, "A", "algorithm", "auc_judd"), 1.0, 1e-12);
  EXPECT_NEAR(rowValue(rows, "A", "algorithm", "iou"), 0.5, 1e-12);
  EXPECT_NEAR(rowValue(rows, "A", "algorithm", "f1"), 2.0 / 3.0, 1e-12);
  // NSS against B (point 0): mean 0.475, population sd sqrt(0.091875 + ... ) computed here.
  const double mean = (0.9 + 0.6 + 0.3 + 0.1) / 4;
  const double var = (std::pow(0.9 - mean, 2) + std::pow(0.6 - mean, 2) + std::pow(0.3 - mean, 2) +
                      std::pow(0.1 - mean, 2)) /
                     4;
  EXPECT_NEAR(rowValue(rows, "B", "algorithm", "nss"), (0.9 - mean) / std::sqrt(var), 1e-12);
  // CC with the consensus (1, 2/3, 1/3, 0).
  EXPECT_NEAR(rowValue(rows, "consensus", "algorithm", "cc"),
              pearsonCorrelation(in.algorithm, {1.0, 2.0 / 3.0, 1.0 / 3.0, 0.0}), 1e-12);
  // Ceiling for A: B and C's consensus (1, 1/2, 1/2, 0), majority {0, 1, 2}, against A {0, 1}:
  // thresholds 1 -> (0, 1/2), 1/2 -> TPR 1, FPR 1/2 -> area 0 + 0.5 * 0.75 + 0.5 = 0.875.
  // IoU of {0, 1, 2} with {0, 1}: 2/3.
  EXPECT_NEAR(rowValue(rows, "A", "ceiling", "auc_judd"), 0.875, 1e-12);
  EXPECT_NEAR(rowValue(rows, "A", "ceiling", "iou"), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(rowValue(rows, "consensus", "annotators", "fleiss_kappa"), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(rowValue(rows, "consensus", "annotators", "pairwise_iou"), 0.5, 1e-12);
  // The random baseline flags as many points as the algorithm (one): its IoU with A is 1/2 or 0.
  const double random_iou = rowValue(rows, "A", "random", "iou");
  EXPECT_TRUE(random_iou == 0.5 || random_iou == 0.0) << random_iou;
}

TEST(SaliencyScores, TableRefusesMismatchedInput) {
  ScoringInput in;
  in.algorithm = {0.9, 0.6};
  in.algorithm_salient = {1, 0};
  in.annotators = {{1, 0, 0}};
  in.names = {"A"};
  EXPECT_THROW(scoreSaliencyAgainstAnnotators(in), Error);
  in.annotators = {{1, 0}};
  in.names = {};
  EXPECT_THROW(scoreSaliencyAgainstAnnotators(in), Error);
  in.names = {"A"};
  const std::vector<ScoreRow> one = scoreSaliencyAgainstAnnotators(in);
  for (const ScoreRow& r : one) EXPECT_NE(r.map, "ceiling");  // no ceiling with one annotator
}

TEST(SaliencyScores, BaselinesAreSeededAndChance) {
  const std::vector<double> a = randomMap(20000, 7), b = randomMap(20000, 7),
                            c = randomMap(20000, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (double v : a) ASSERT_TRUE(v >= 0.0 && v < 1.0);
  // Chance: against any fixed labelling a uniform random map scores AUC ~ 0.5, NSS ~ 0.
  PointLabels labels(a.size(), 0);
  for (std::size_t i = 0; i < labels.size(); i += 7) labels[i] = 1;
  EXPECT_NEAR(aucJudd(a, labels), 0.5, 0.02);
  EXPECT_NEAR(normalizedScanpathSaliency(a, labels), 0.0, 0.05);

  Normals n;
  n.curvature = {0.1f, std::nanf(""), 0.2f};
  const std::vector<double> g = curvatureMap(n);
  EXPECT_NEAR(g[0], 0.5, 1e-6);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_NEAR(g[2], 1.0, 1e-6);
  EXPECT_EQ(topPoints({0.3, 0.9, 0.9, 0.1}, 2), (PointLabels{0, 1, 1, 0}));
  EXPECT_EQ(topPoints({0.3, 0.9, 0.9, 0.1}, 1), (PointLabels{0, 1, 0, 0}));  // tie: lower index
}

TEST(SaliencyScores, SummaryMeansOverUnitsWithIntervals) {
  const std::vector<ScoreRow> rows{{"A", "algorithm", "auc_judd", 0.6},
                                   {"B", "algorithm", "auc_judd", 0.8},
                                   {"C", "algorithm", "auc_judd", std::nan("")},
                                   {"consensus", "algorithm", "cc", 0.4}};
  const std::vector<ScoreSummary> s = summarizeScores(rows, 3, {1000, 0.95});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].metric, "auc_judd");
  EXPECT_FALSE(s[0].consensus);
  EXPECT_EQ(s[0].n, 2u);
  EXPECT_NEAR(s[0].mean, 0.7, 1e-12);
  EXPECT_GE(s[0].interval.lower, 0.6);
  EXPECT_LE(s[0].interval.upper, 0.8);
  EXPECT_TRUE(s[1].consensus);
  EXPECT_NEAR(s[1].mean, 0.4, 1e-12);
}

TEST(SaliencyScores, ScriptedRulesAreDeterministicAndGeometric) {
  const Eigen::Vector3d size(0.06, 0.06, 0.06);
  const Cloud box = shapeBox(size, 0.002);
  const PointLabels edges = scriptedAnnotation(box, AnnotationRule::kNormalEdges);
  EXPECT_EQ(edges, scriptedAnnotation(box, AnnotationRule::kNormalEdges));
  std::size_t painted = 0, near_edges = 0;
  for (std::size_t i = 0; i < box.size(); ++i) {
    const double d = distanceToBoxEdge(box[i].getVector3fMap().cast<double>(), size);
    if (edges[i]) ++painted;
    // The k = 10 normals blend within about 4 mm of an edge and the 30 neighbours compared lie
    // within about 6 mm: nothing farther than 10 mm from an edge can be painted.
    near_edges += d < 0.004 ? 1 : 0;
    if (d > 0.010) {
      EXPECT_EQ(edges[i], 0) << "point " << i << " at " << d << " m from an edge";
    }
  }
  // The band along the edges: at least every point within 4 mm of one.
  EXPECT_GE(painted, near_edges) << near_edges << " points within 4 mm of an edge";
  for (std::size_t i = 0; i < box.size(); ++i) {
    const double d = distanceToBoxEdge(box[i].getVector3fMap().cast<double>(), size);
    if (d < 0.004) {
      EXPECT_EQ(edges[i], 1) << "point " << i << " at " << d << " m from an edge";
    }
  }

  const PointLabels decile = scriptedAnnotation(box, AnnotationRule::kCurvatureDecile);
  std::size_t count = 0;
  for (std::uint8_t l : decile) count += l;
  EXPECT_EQ(count, (box.size() + 9) / 10);
  // The painted points are the most curved: none has less surface variation than an unpainted.
  const Normals n = computeNormals(box);
  float lowest_painted = 1.f, highest_unpainted = 0.f;
  for (std::size_t i = 0; i < box.size(); ++i) {
    if (decile[i]) lowest_painted = std::min(lowest_painted, n.curvature[i]);
    if (!decile[i]) highest_unpainted = std::max(highest_unpainted, n.curvature[i]);
  }
  EXPECT_GE(lowest_painted, highest_unpainted);
  EXPECT_EQ(annotationRuleFromString("normal_edges"), AnnotationRule::kNormalEdges);
  EXPECT_THROW(annotationRuleFromString("edges"), Error);
}

}  // namespace
}  // namespace palpate

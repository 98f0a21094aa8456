#pragma once

// The saliency map scored against people's annotations (docs/method.md "Saliency against
// annotators"): AUC-Judd, NSS, CC, IoU and F1 of one map against painted point labels, agreement
// between annotators (pairwise IoU, Fleiss' kappa), the leave-one-annotator-out ceiling, the
// chance (uniform random) and geometric (curvature) baselines, and the scripted annotators' rules.
// A label vector holds one entry per point: 1 = painted, 0 = not. Every map and label vector of
// one scoring has the same length (one entry per point of one cloud); a mismatch or a non-finite
// map value throws palpate::Error. An undefined score (no painted point, a constant map, nothing
// to overlap) is NaN, never 0.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "palpate/core/normals.h"
#include "palpate/core/statistics.h"
#include "palpate/core/types.h"

namespace palpate {

using PointLabels = std::vector<std::uint8_t>;  // per point, 1 = painted

// AUC-Judd (Judd et al. 2009, as in Bylinskii et al. 2018): the thresholds are the distinct map
// values at painted points; at threshold t the true-positive rate is the fraction of painted points
// with value >= t and the false-positive rate the fraction of unpainted points with value >= t.
// The curve runs from (0, 0) through the thresholds in decreasing order to (1, 1) and is integrated
// by trapezoids. Ties are exact, without the benchmark's random jitter: points of equal value are
// counted together (a constant map scores 0.5). NaN when no point or every point is painted.
double aucJudd(const std::vector<double>& map, const PointLabels& painted);

// NSS: the mean, over painted points, of the map z-scored over all points (population standard
// deviation). NaN when nothing is painted or the map is constant.
double normalizedScanpathSaliency(const std::vector<double>& map, const PointLabels& painted);

// CC: Pearson's correlation of two per-point vectors. NaN when either is constant.
double pearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b);

// The annotators' consensus: the mean label per point (in [0, 1]). Throws for no annotator.
std::vector<double> consensusMap(const std::vector<PointLabels>& annotators);
// Points painted by at least half of the annotators (consensus >= 0.5).
PointLabels majorityLabels(const std::vector<double>& consensus);

struct Overlap {
  std::size_t a = 0, b = 0;  // points flagged in each
  std::size_t both = 0;      // in both
  double iou = 0.0;          // both / (a + b - both); NaN when neither flags a point
  double f1 = 0.0;           // 2 both / (a + b); NaN when neither flags a point
};
Overlap labelOverlap(const PointLabels& a, const PointLabels& b);

// Fleiss' kappa (Fleiss 1971) of two categories (painted or not) over the points, every annotator
// rating every point: (P - Pe) / (1 - Pe), P the mean per-point agreement, Pe the agreement
// expected from the category proportions. NaN with fewer than 2 annotators or Pe = 1 (all
// annotators gave every point the same label).
double fleissKappa(const std::vector<PointLabels>& annotators);
// Mean IoU over the annotator pairs (pairs whose IoU is NaN left out); NaN with fewer than 2.
double meanPairwiseIou(const std::vector<PointLabels>& annotators);

// One map against one annotation: AUC-Judd and NSS of the values, IoU and F1 of the flag.
struct MapScores {
  double auc_judd = 0.0, nss = 0.0, iou = 0.0, f1 = 0.0;
};
MapScores scoreMap(const std::vector<double>& map, const PointLabels& flag,
                   const PointLabels& painted);

// The chance baseline: uniform values in [0, 1) from std::mt19937_64(seed) (53-bit doubles made
// by this code, so the map is the same on every standard library).
std::vector<double> randomMap(std::size_t points, std::uint64_t seed);
// The geometric baseline: the surface variation of the normals (normals.h), divided by its
// maximum; points without a normal get 0.
std::vector<double> curvatureMap(const Normals& normals);
// Flags the `count` points of highest value (ties by lower index): a baseline's salient flag has
// as many points as the algorithm's, so their IoU and F1 compare like with like.
PointLabels topPoints(const std::vector<double>& map, std::size_t count);

// Maps named "algorithm", "random" and "geometric" by the scorer (saliency_scores.csv's `map`),
// "ceiling" for the leave-one-annotator-out consensus and "annotators" for the agreement rows.
struct ScoreRow {
  std::string who;     // an annotator's name, or "consensus"
  std::string map;     // algorithm | random | geometric | ceiling | annotators
  std::string metric;  // auc_judd | nss | cc | iou | f1 | pairwise_iou | fleiss_kappa
  double value = 0.0;
};

struct ScoringInput {
  std::vector<double> algorithm;  // the algorithm's per-point saliency value
  PointLabels algorithm_salient;  // its salient flag
  std::vector<double> geometric;  // curvatureMap(); empty = no geometric baseline
  std::vector<PointLabels> annotators;
  std::vector<std::string> names;  // one per annotator (rows' `who`)
  std::uint64_t seed = 1;          // the random map's
};

// Rows: per annotator and map (algorithm, random, geometric) auc_judd, nss, iou, f1; per map the
// consensus rows: cc against the consensus and auc_judd, nss, iou, f1 against the majority
// labels; with two annotators or more, per annotator the ceiling's auc_judd, nss, iou, f1 and cc
// (the others' consensus as the map, their majority as its flag, against this annotator; cc
// against this annotator's labels) and the consensus rows pairwise_iou and fleiss_kappa (map
// "annotators"). Throws palpate::Error for
// mismatched lengths, non-finite values, no annotator or a name count that differs.
std::vector<ScoreRow> scoreSaliencyAgainstAnnotators(const ScoringInput& input);

// Mean and bootstrap interval over units (trials, or annotators of one cloud) of the rows with
// the same map and metric; a summary per (map, metric) in first-seen order, NaN values left out.
struct ScoreSummary {
  std::string map, metric;
  bool consensus = false;  // summarizes the "consensus" rows
  std::size_t n = 0;       // finite values
  double mean = 0.0;       // NaN when n = 0
  Interval interval;       // NaN bounds when n = 0
};
std::vector<ScoreSummary> summarizeScores(const std::vector<ScoreRow>& rows, std::uint64_t seed,
                                          const BootstrapParams& bootstrap = {});

// The scripted annotators' rules (docs/method.md "Annotation task"), deterministic:
//   curvature_decile: the 10% of points of highest surface variation (normals of the saliency
//     stage, k = 50; at least one point; ties by lower index);
//   normal_edges: points with one of their `k` nearest neighbours whose normal is more than
//     `angle_deg` away from theirs, the normals from `edge_normal_k` neighbours (fewer than the
//     saliency stage's 50, which blend a box's 90-degree edge over about 15 mm so that neighbours
//     never differ by 30 degrees).
enum class AnnotationRule { kCurvatureDecile, kNormalEdges };
const char* toString(AnnotationRule rule);  // "curvature_decile" | "normal_edges"
AnnotationRule annotationRuleFromString(const std::string& text);  // throws palpate::Error
const std::vector<AnnotationRule>& allAnnotationRules();

struct AnnotationRuleParams {
  NormalParams normals;     // curvature_decile: the saliency stage's defaults (k = 50)
  int edge_normal_k = 10;   // normal_edges: neighbours of each normal, [3, 50]
  int k = 30;               // normal_edges: neighbours compared, [1, 50]
  double angle_deg = 30.0;  // normal_edges: (0, 180)
};
PointLabels scriptedAnnotation(const Cloud& cloud, AnnotationRule rule,
                               const AnnotationRuleParams& params = {});

}  // namespace palpate

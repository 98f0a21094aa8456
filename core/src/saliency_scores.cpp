// The metrics of a saliency map against annotations (saliency_scores.h; docs/method.md
// "Saliency against annotators").

#include "palpate/core/saliency_scores.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "palpate/core/error.h"

namespace palpate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void checkMap(const std::vector<double>& map, const char* what) {
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (!std::isfinite(map[i])) {
      throw Error(std::string(what) + ": the map's value at point " + std::to_string(i) +
                  " is not finite; a saliency map has a finite value at every point");
    }
  }
}

void checkSizes(std::size_t map, std::size_t labels, const char* what) {
  if (map != labels) {
    throw Error(std::string(what) + ": the map has " + std::to_string(map) +
                " points and the labels " + std::to_string(labels) +
                "; score a map against labels of the same cloud");
  }
}

std::size_t countPainted(const PointLabels& labels) {
  return static_cast<std::size_t>(
      std::count_if(labels.begin(), labels.end(), [](std::uint8_t l) { return l != 0; }));
}

}  // namespace

double aucJudd(const std::vector<double>& map, const PointLabels& painted) {
  checkSizes(map.size(), painted.size(), "AUC-Judd");
  checkMap(map, "AUC-Judd");
  const std::size_t positives = countPainted(painted);
  const std::size_t negatives = map.size() - positives;
  if (positives == 0 || negatives == 0) return kNaN;
  std::vector<std::size_t> order(map.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return map[a] > map[b]; });
  // Walk groups of equal value from the top; a group with a painted point is a threshold.
  double auc = 0.0, last_tpr = 0.0, last_fpr = 0.0;
  std::size_t tp = 0, fp = 0;
  for (std::size_t g = 0; g < order.size();) {
    std::size_t end = g;
    bool threshold = false;
    while (end < order.size() && map[order[end]] == map[order[g]]) {
      if (painted[order[end]]) {
        ++tp;
        threshold = true;
      } else {
        ++fp;
      }
      ++end;
    }
    if (threshold) {
      const double tpr = static_cast<double>(tp) / positives;
      const double fpr = static_cast<double>(fp) / negatives;
      auc += (fpr - last_fpr) * (tpr + last_tpr) / 2.0;
      last_tpr = tpr;
      last_fpr = fpr;
    }
    g = end;
  }
  auc += (1.0 - last_fpr) * (1.0 + last_tpr) / 2.0;
  return auc;
}

double normalizedScanpathSaliency(const std::vector<double>& map, const PointLabels& painted) {
  checkSizes(map.size(), painted.size(), "NSS");
  checkMap(map, "NSS");
  const std::size_t positives = countPainted(painted);
  if (positives == 0 || map.empty()) return kNaN;
  const double mean = std::accumulate(map.begin(), map.end(), 0.0) / map.size();
  double ss = 0.0;
  for (double v : map) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / map.size());
  if (!(sd > 0.0)) return kNaN;
  double sum = 0.0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (painted[i]) sum += (map[i] - mean) / sd;
  }
  return sum / positives;
}

double pearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  checkSizes(a.size(), b.size(), "CC");
  checkMap(a, "CC");
  checkMap(b, "CC");
  if (a.empty()) return kNaN;
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / b.size();
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (!(saa > 0.0) || !(sbb > 0.0)) return kNaN;
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> consensusMap(const std::vector<PointLabels>& annotators) {
  if (annotators.empty()) throw Error("consensus: no annotation; pass at least one label vector");
  std::vector<double> mean(annotators.front().size(), 0.0);
  for (const PointLabels& labels : annotators) {
    checkSizes(mean.size(), labels.size(), "consensus");
    for (std::size_t i = 0; i < labels.size(); ++i) mean[i] += labels[i] ? 1.0 : 0.0;
  }
  for (double& v : mean) v /= static_cast<double>(annotators.size());
  return mean;
}

PointLabels majorityLabels(const std::vector<double>& consensus) {
  PointLabels out(consensus.size());
  for (std::size_t i = 0; i < consensus.size(); ++i) out[i] = consensus[i] >= 0.5 ? 1 : 0;
  return out;
}

Overlap labelOverlap(const PointLabels& a, const PointLabels& b) {
  checkSizes(a.size(), b.size(), "IoU");
  Overlap o;
  for (std::size_t i = 0; i < a.size(); ++i) {
    o.a += a[i] ? 1 : 0;
    o.b += b[i] ? 1 : 0;
    o.both += (a[i] && b[i]) ? 1 : 0;
  }
  if (o.a + o.b == 0) {
    o.iou = o.f1 = kNaN;
  } else {
    o.iou = static_cast<double>(o.both) / static_cast<double>(o.a + o.b - o.both);
    o.f1 = 2.0 * static_cast<double>(o.both) / static_cast<double>(o.a + o.b);
  }
  return o;
}

double fleissKappa(const std::vector<PointLabels>& annotators) {
  if (annotators.size() < 2) return kNaN;
  const std::size_t points = annotators.front().size();
  for (const PointLabels& l : annotators) checkSizes(points, l.size(), "Fleiss' kappa");
  if (points == 0) return kNaN;
  const double n = static_cast<double>(annotators.size());
  double agreement = 0.0, painted_total = 0.0;
  for (std::size_t i = 0; i < points; ++i) {
    double yes = 0.0;
    for (const PointLabels& l : annotators) yes += l[i] ? 1.0 : 0.0;
    const double no = n - yes;
    agreement += (yes * yes + no * no - n) / (n * (n - 1.0));
    painted_total += yes;
  }
  const double p_bar = agreement / points;
  const double p_yes = painted_total / (points * n);
  const double p_e = p_yes * p_yes + (1.0 - p_yes) * (1.0 - p_yes);
  if (p_e >= 1.0) return kNaN;
  return (p_bar - p_e) / (1.0 - p_e);
}

double meanPairwiseIou(const std::vector<PointLabels>& annotators) {
  double sum = 0.0;
  std::size_t pairs = 0;
  for (std::size_t a = 0; a < annotators.size(); ++a) {
    for (std::size_t b = a + 1; b < annotators.size(); ++b) {
      const double iou = labelOverlap(annotators[a], annotators[b]).iou;
      if (std::isnan(iou)) continue;
      sum += iou;
      ++pairs;
    }
  }
  return pairs ? sum / pairs : kNaN;
}

MapScores scoreMap(const std::vector<double>& map, const PointLabels& flag,
                   const PointLabels& painted) {
  checkSizes(map.size(), flag.size(), "map scores (salient flag)");
  MapScores s;
  s.auc_judd = aucJudd(map, painted);
  s.nss = normalizedScanpathSaliency(map, painted);
  const Overlap o = labelOverlap(flag, painted);
  s.iou = o.iou;
  s.f1 = o.f1;
  return s;
}

}  // namespace palpate

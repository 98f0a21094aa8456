// Baselines, the score table of one cloud, its summaries and the scripted annotators' rules
// (saliency_scores.h; docs/method.md "Saliency against annotators").

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <tuple>

#include "palpate/core/error.h"
#include "palpate/core/saliency_scores.h"

namespace palpate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Indices of the `count` highest finite values (ties by lower index), flagged.
PointLabels flagHighest(const std::vector<double>& values, std::size_t count) {
  std::vector<std::size_t> order;
  order.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) order.push_back(i);
  }
  count = std::min(count, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count), order.end(),
                    [&](std::size_t a, std::size_t b) {
                      return values[a] > values[b] || (values[a] == values[b] && a < b);
                    });
  PointLabels out(values.size(), 0);
  for (std::size_t k = 0; k < count; ++k) out[order[k]] = 1;
  return out;
}

std::vector<double> asValues(const PointLabels& labels) {
  std::vector<double> v(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) v[i] = labels[i] ? 1.0 : 0.0;
  return v;
}

void checkInput(const ScoringInput& in) {
  const std::size_t n = in.algorithm.size();
  if (in.annotators.empty()) {
    throw Error("saliency scores: no annotation; pass at least one label vector");
  }
  if (in.names.size() != in.annotators.size()) {
    throw Error("saliency scores: " + std::to_string(in.names.size()) + " names for " +
                std::to_string(in.annotators.size()) + " annotations; name each annotation once");
  }
  auto same = [&](std::size_t size, const std::string& what) {
    if (size != n) {
      throw Error("saliency scores: " + what + " has " + std::to_string(size) +
                  " points, the map " + std::to_string(n) + "; score labels of the map's cloud");
    }
  };
  same(in.algorithm_salient.size(), "the salient flag");
  if (!in.geometric.empty()) same(in.geometric.size(), "the geometric map");
  for (std::size_t a = 0; a < in.annotators.size(); ++a) {
    same(in.annotators[a].size(), "annotation '" + in.names[a] + "'");
  }
}

void addScores(std::vector<ScoreRow>& rows, const std::string& who, const std::string& map,
               const MapScores& s) {
  rows.push_back({who, map, "auc_judd", s.auc_judd});
  rows.push_back({who, map, "nss", s.nss});
  rows.push_back({who, map, "iou", s.iou});
  rows.push_back({who, map, "f1", s.f1});
}

// The leave-one-annotator-out ceiling and the agreement rows.
void addCeiling(std::vector<ScoreRow>& rows, const ScoringInput& in) {
  for (std::size_t a = 0; a < in.annotators.size(); ++a) {
    std::vector<PointLabels> others;
    for (std::size_t b = 0; b < in.annotators.size(); ++b) {
      if (b != a) others.push_back(in.annotators[b]);
    }
    const std::vector<double> c = consensusMap(others);
    addScores(rows, in.names[a], "ceiling", scoreMap(c, majorityLabels(c), in.annotators[a]));
    rows.push_back(
        {in.names[a], "ceiling", "cc", pearsonCorrelation(c, asValues(in.annotators[a]))});
  }
  rows.push_back({"consensus", "annotators", "pairwise_iou", meanPairwiseIou(in.annotators)});
  rows.push_back({"consensus", "annotators", "fleiss_kappa", fleissKappa(in.annotators)});
}

}  // namespace

std::vector<double> randomMap(std::size_t points, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(points);
  for (double& x : v) x = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return v;
}

std::vector<double> curvatureMap(const Normals& normals) {
  double top = 0.0;
  for (float c : normals.curvature) {
    if (std::isfinite(c)) top = std::max(top, static_cast<double>(c));
  }
  std::vector<double> v(normals.curvature.size(), 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float c = normals.curvature[i];
    if (std::isfinite(c) && top > 0.0) v[i] = c / top;
  }
  return v;
}

PointLabels topPoints(const std::vector<double>& map, std::size_t count) {
  return flagHighest(map, count);
}

std::vector<ScoreRow> scoreSaliencyAgainstAnnotators(const ScoringInput& in) {
  checkInput(in);
  struct Candidate {
    std::string name;
    std::vector<double> values;
    PointLabels flag;
  };
  const std::size_t salient = static_cast<std::size_t>(std::count_if(
      in.algorithm_salient.begin(), in.algorithm_salient.end(), [](std::uint8_t f) { return f; }));
  std::vector<Candidate> maps{{"algorithm", in.algorithm, in.algorithm_salient}};
  std::vector<double> random = randomMap(in.algorithm.size(), in.seed);
  PointLabels random_flag = topPoints(random, salient);
  maps.push_back({"random", std::move(random), std::move(random_flag)});
  if (!in.geometric.empty())
    maps.push_back({"geometric", in.geometric, topPoints(in.geometric, salient)});

  const std::vector<double> consensus = consensusMap(in.annotators);
  const PointLabels majority = majorityLabels(consensus);
  std::vector<ScoreRow> rows;
  for (const Candidate& m : maps) {
    for (std::size_t a = 0; a < in.annotators.size(); ++a) {
      addScores(rows, in.names[a], m.name, scoreMap(m.values, m.flag, in.annotators[a]));
    }
    rows.push_back({"consensus", m.name, "cc", pearsonCorrelation(m.values, consensus)});
    addScores(rows, "consensus", m.name, scoreMap(m.values, m.flag, majority));
  }
  if (in.annotators.size() >= 2) addCeiling(rows, in);
  return rows;
}

std::vector<ScoreSummary> summarizeScores(const std::vector<ScoreRow>& rows, std::uint64_t seed,
                                          const BootstrapParams& bootstrap) {
  std::vector<ScoreSummary> out;
  std::map<std::tuple<std::string, std::string, bool>, std::size_t> where;
  std::vector<std::vector<double>> values;
  for (const ScoreRow& r : rows) {
    const bool consensus = r.who == "consensus";
    const auto key = std::make_tuple(r.map, r.metric, consensus);
    auto it = where.find(key);
    if (it == where.end()) {
      it = where.emplace(key, out.size()).first;
      ScoreSummary s;
      s.map = r.map;
      s.metric = r.metric;
      s.consensus = consensus;
      out.push_back(s);
      values.emplace_back();
    }
    values[it->second].push_back(r.value);
  }
  std::mt19937_64 rng(seed);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const Summary s = summarize(values[k]);
    out[k].n = s.n;
    out[k].mean = s.mean;
    out[k].interval = s.n ? bootstrapMeanInterval(values[k], rng, bootstrap) : Interval{kNaN, kNaN};
  }
  return out;
}

}  // namespace palpate

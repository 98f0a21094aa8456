#pragma once

// Informativeness relative to chance (docs/tactile_model.md "Oracle"): on trials picked by the
// informativeness oracle, whose probes cover the whole pool, each condition's mean probe entropy
// x is placed between the pool's mean (chance: what a blind pick acquires on average) and the
// oracle's set (the best any n_a grasps of that pool acquire):
//     normalized = (x - chance) / (oracle - chance)
// 0 = chance, 1 = the oracle, < 0 = worse than chance. Averaged over trials with a seeded
// percentile bootstrap interval; the positive control tests the oracle's set against the random
// control, paired over trials (Wilcoxon signed-rank): it says whether the entropy metric can
// detect a real difference at all on these trials.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "palpate/core/statistics.h"
#include "palpate/study/analysis.h"

namespace palpate::study {

// (x - chance) / (oracle - chance); NaN when a value is not finite or oracle - chance < 1e-9
// (a pool whose grasps all acquire the same: nothing to tell apart).
double normalizedInformativeness(double x, double chance, double oracle);

struct InformativenessTrial {
  std::string participant;
  std::string object;
  int trial = 1;                                       // 1-based
  std::size_t pool_probes = 0;                         // oracle probes with a finite entropy
  std::size_t pool_faults = 0;                         // oracle probes that faulted
  double chance = 0;                                   // mean entropy over the pool (bits)
  double pool_p10 = 0, pool_median = 0, pool_p90 = 0;  // the pool's distribution (bits)
  double oracle = 0;                                   // mean entropy of the oracle's set (bits)
  std::map<std::string, double> condition_entropy;     // condition -> mean of its probes (bits)
  std::map<std::string, double> normalized;            // condition -> normalized score
};

struct ConditionInformativeness {
  std::string condition;
  std::size_t trials = 0;   // trials with a finite score
  double mean = 0;          // mean normalized score over those trials
  Interval interval;        // bootstrap over trials (NaN bounds with no trial)
  double mean_entropy = 0;  // mean over trials of the condition's mean entropy (bits)
};

struct PositiveControl {
  std::size_t trials = 0;
  double oracle_entropy = 0;  // mean over trials (bits)
  double random_entropy = 0;
  WilcoxonResult test;  // oracle set vs random control, paired over trials
};

struct InformativenessReport {
  std::vector<InformativenessTrial> trials;  // oracle trials only
  std::vector<ConditionInformativeness> conditions;
  PositiveControl control;
  bool empty() const { return trials.empty(); }
};

// From per-trial figures (the normalized scores are recomputed from chance, oracle and
// condition_entropy). `seed` seeds the bootstrap.
InformativenessReport summarizeInformativeness(std::vector<InformativenessTrial> trials,
                                               const std::vector<std::string>& conditions,
                                               std::uint64_t seed = 1,
                                               const BootstrapParams& bootstrap = {});

// One oracle trial's figures: chance and the pool's distribution from its oracle probes, the
// oracle's value from the grasps of `oracle_set`, each condition's mean of its probes' entropies
// (`condition_entropies`: condition -> one entropy per metric row, NaN when missing).
InformativenessTrial informativenessTrial(
    const TrialRow& trial, const std::vector<OracleProbe>& pool, const std::vector<int>& oracle_set,
    const std::map<std::string, std::vector<double>>& condition_entropies);

// Finished trials that have oracle probes (SessionStore::oracleProbes), as AnalysisOptions
// includes them; condition entropies from the metric rows (the executed probes).
InformativenessReport loadInformativeness(const SessionStore& store,
                                          const AnalysisOptions& options = {});

}  // namespace palpate::study

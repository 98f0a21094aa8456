#include "palpate/study/informativeness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "palpate/core/error.h"
#include "store_internal.h"
#include "summary_stats.h"

namespace palpate::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double meanOf(const std::vector<double>& v) { return detail::meanSe(v).mean; }

// Linear-interpolation quantile of the finite values (NaN when none).
double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

double normalizedInformativeness(double x, double chance, double oracle) {
  if (!std::isfinite(x) || !std::isfinite(chance) || !std::isfinite(oracle)) return kNaN;
  const double span = oracle - chance;
  if (span < 1e-9) return kNaN;
  return (x - chance) / span;
}

InformativenessReport summarizeInformativeness(std::vector<InformativenessTrial> trials,
                                               const std::vector<std::string>& conditions,
                                               std::uint64_t seed,
                                               const BootstrapParams& bootstrap) {
  InformativenessReport rep;
  for (auto& t : trials) {
    t.normalized.clear();
    for (const auto& [cond, x] : t.condition_entropy) {
      t.normalized[cond] = normalizedInformativeness(x, t.chance, t.oracle);
    }
  }
  rep.trials = std::move(trials);
  std::mt19937_64 rng(seed);
  for (const std::string& cond : conditions) {
    ConditionInformativeness c;
    c.condition = cond;
    std::vector<double> scores, entropies;
    for (const auto& t : rep.trials) {
      const auto it = t.normalized.find(cond);
      if (it != t.normalized.end() && std::isfinite(it->second)) scores.push_back(it->second);
      const auto e = t.condition_entropy.find(cond);
      if (e != t.condition_entropy.end()) entropies.push_back(e->second);
    }
    c.trials = scores.size();
    c.mean = meanOf(scores);
    c.mean_entropy = meanOf(entropies);
    c.interval =
        scores.empty() ? Interval{kNaN, kNaN} : bootstrapMeanInterval(scores, rng, bootstrap);
    rep.conditions.push_back(c);
  }
  std::vector<double> oracle, random;
  for (const auto& t : rep.trials) {
    const auto it = t.condition_entropy.find("random");
    if (it == t.condition_entropy.end() || !std::isfinite(it->second) || !std::isfinite(t.oracle)) {
      continue;
    }
    oracle.push_back(t.oracle);
    random.push_back(it->second);
  }
  rep.control.trials = oracle.size();
  rep.control.oracle_entropy = meanOf(oracle);
  rep.control.random_entropy = meanOf(random);
  if (!oracle.empty()) {
    rep.control.test = wilcoxonSignedRank(oracle, random);
  } else {
    rep.control.test.p_value = kNaN;
  }
  return rep;
}

InformativenessTrial informativenessTrial(const TrialRow& t, const std::vector<OracleProbe>& pool,
                                          const std::vector<int>& oracle_set,
                                          const std::map<std::string, std::vector<double>>& rows) {
  InformativenessTrial it;
  it.participant = t.participant;
  it.object = t.object;
  it.trial = t.trial_index + 1;
  std::map<int, double> entropy;
  std::vector<double> values;
  for (const auto& p : pool) {
    if (p.ok && std::isfinite(p.entropy_bits)) {
      values.push_back(p.entropy_bits);
      entropy[p.grasp_id] = p.entropy_bits;
    } else {
      ++it.pool_faults;
    }
  }
  it.pool_probes = values.size();
  it.chance = meanOf(values);
  it.pool_p10 = quantile(values, 0.1);
  it.pool_median = quantile(values, 0.5);
  it.pool_p90 = quantile(values, 0.9);
  std::vector<double> picked;
  for (int id : oracle_set) {
    const auto e = entropy.find(id);
    picked.push_back(e == entropy.end() ? kNaN : e->second);
  }
  it.oracle = meanOf(picked);
  for (const auto& [cond, v] : rows) it.condition_entropy[cond] = meanOf(v);
  return it;
}

InformativenessReport loadInformativeness(const SessionStore& store,
                                          const AnalysisOptions& options) {
  std::map<std::int64_t, bool> pilot;
  for (const auto& p : store.participants()) pilot[p.id] = p.pilot;
  std::vector<InformativenessTrial> trials;
  std::vector<std::string> conditions;
  for (const TrialRow& t : store.trials()) {
    if (t.status != TrialStatus::kDone) continue;
    if (t.subject_kind != "human" && !options.include_scripted) continue;
    if (pilot[t.participant_id] && !options.include_pilot) continue;
    const std::vector<OracleProbe> probes = store.oracleProbes(t.id);
    if (probes.empty()) continue;
    std::vector<int> picked;
    for (const auto& s : store.selections(t.id)) {
      if (s.condition == "human")
        picked.insert(picked.end(), s.grasp_ids.begin(), s.grasp_ids.end());
    }
    const SqlTable rows = detail::StoreSql::query(
        store, "SELECT condition, entropy_bits FROM metrics WHERE trial_id = " +
                   std::to_string(t.id) + " ORDER BY id");
    std::map<std::string, std::vector<double>> by_condition;
    for (const auto& r : rows.rows) {
      const std::string cond = std::get<std::string>(r.at(0));
      by_condition[cond].push_back(detail::sqlReal(r.at(1)));
      if (std::find(conditions.begin(), conditions.end(), cond) == conditions.end()) {
        conditions.push_back(cond);
      }
    }
    trials.push_back(informativenessTrial(t, probes, picked, by_condition));
  }
  return summarizeInformativeness(std::move(trials), conditions);
}

}  // namespace palpate::study

#include "palpate/study/trial_probes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "palpate/core/error.h"
#include "palpate/core/glcm.h"
#include "palpate/study/analysis.h"
#include "palpate/study/analysis_settings.h"
#include "store_internal.h"

namespace palpate::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One metric row of the trial (analysis.h's MetricRecord carries no trial id).
struct Metric {
  std::string condition;
  int grasp_id = -1;
  int human_grasp_id = -1;
  double cosine = kNaN;
  double entropy = kNaN;
  double human_entropy = kNaN;
  std::string missing_reason;
};

std::vector<Metric> trialMetrics(const SessionStore& store, std::int64_t trial_id) {
  const SqlTable t = detail::StoreSql::query(
      store,
      "SELECT condition, grasp_id, human_grasp_id, cosine_similarity, entropy_bits, "
      "human_entropy_bits, missing_reason FROM metrics WHERE trial_id = " +
          std::to_string(trial_id) + " ORDER BY id");
  std::vector<Metric> out;
  for (const auto& row : t.rows) {
    Metric m;
    m.condition = detail::sqlText(row.at(0));
    m.grasp_id = static_cast<int>(detail::sqlInteger(row.at(1), -1));
    m.human_grasp_id = static_cast<int>(detail::sqlInteger(row.at(2), -1));
    m.cosine = detail::sqlReal(row.at(3));
    m.entropy = detail::sqlReal(row.at(4));
    m.human_entropy = detail::sqlReal(row.at(5));
    m.missing_reason = detail::sqlText(row.at(6));
    out.push_back(std::move(m));
  }
  return out;
}

// The participant's set first, then the conditions in the study's order (Condition's).
int setRank(const std::string& name) {
  if (name == kHumanSelection) return 0;
  const auto& all = allConditions();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (name == toString(all[i])) return static_cast<int>(i) + 1;
  }
  return static_cast<int>(all.size()) + 1;
}

// The metric row's reason for a missing figure (it has one reason for all of them).
std::string reasonFor(double value, const std::string& reason, const char* what) {
  if (std::isfinite(value)) return "";
  return reason.empty() ? std::string("the analysis recorded no ") + what : reason;
}

std::string faultText(const ProbeResult& p) {
  return "the probe faulted" + (p.fault_step.empty() ? std::string() : " at " + p.fault_step) +
         (p.fault.empty() ? std::string() : ": " + p.fault);
}

// The row of a probe before the metrics: contact taxels and core's probe entropy.
TrialProbeRow rowOf(const ProbeResult& p, const std::vector<std::string>& conditions,
                    const GlcmParams& glcm) {
  TrialProbeRow r;
  r.grasp_id = p.grasp_id;
  r.conditions = conditions;
  r.probe = p;
  for (int k = 0; k < 2; ++k)
    r.contact_taxels[k] = static_cast<int>(p.pads[k].contact_points.size());
  if (!p.ok) {
    r.entropy_missing_reason = faultText(p);
    r.pairing_note = faultText(p);
    return r;
  }
  try {
    r.entropy_bits = probeEntropy(p, glcm).probe;
  } catch (const Error& e) {
    r.entropy_missing_reason = e.what();
  }
  if (!std::isfinite(r.entropy_bits) && r.entropy_missing_reason.empty()) {
    r.entropy_missing_reason = "no pad has a pair of taxels with a reading (eq. 5-6)";
  }
  return r;
}

}  // namespace

const TrialProbeRow* TrialProbes::find(const std::string& condition, int grasp_id) const {
  for (const auto& g : groups) {
    if (g.condition != condition) continue;
    for (const auto& r : g.rows) {
      if (r.grasp_id == grasp_id) return &r;
    }
  }
  return nullptr;
}

TrialProbes loadTrialProbes(const SessionStore& store, std::int64_t trial_id) {
  const TrialRow trial = store.trial(trial_id);  // throws for an unknown trial
  TrialProbes out;
  out.trial_id = trial_id;
  out.glcm = analysisSettingsFromJson(store.definition().analysis).glcm;
  std::vector<StoredSelection> sels = store.selections(trial_id);
  std::stable_sort(sels.begin(), sels.end(),
                   [](const StoredSelection& a, const StoredSelection& b) {
                     return setRank(a.condition) < setRank(b.condition);
                   });
  std::map<int, std::vector<std::string>> sets_of;
  for (const auto& s : sels) {
    for (int id : s.grasp_ids) sets_of[id].push_back(s.condition);
  }
  std::map<int, ProbeResult> probes;
  for (const ProbeResult& p : store.probes(trial_id)) probes[p.grasp_id] = p;
  out.oracle_probes = store.oracleProbes(trial_id).size();

  const std::vector<Metric> metrics = trialMetrics(store, trial_id);
  out.metrics = !metrics.empty();
  for (const auto& s : sels) {
    TrialProbeGroup g;
    g.condition = s.condition;
    g.label =
        s.condition == kHumanSelection ? participantLabel(trial) : conditionLabel(s.condition);
    g.grasp_ids = s.grasp_ids;
    const bool human = s.condition == kHumanSelection;
    for (int id : s.grasp_ids) {
      const auto p = probes.find(id);
      if (p == probes.end()) continue;  // not executed (yet)
      TrialProbeRow r = rowOf(p->second, sets_of[id], out.glcm);
      if (human) {
        // Every condition grasp paired with this participant grasp; its entropy as the metric
        // rows recorded it for the reference side.
        for (const Metric& m : metrics) {
          if (m.human_grasp_id != id) continue;
          r.pairs.push_back(
              {m.condition, m.grasp_id, m.cosine, reasonFor(m.cosine, m.missing_reason, "cosine")});
          // The first row with a finite entropy (a row whose compared side failed may lack it).
          if (!r.entropy_from_metrics || !std::isfinite(r.entropy_bits)) {
            r.entropy_from_metrics = true;
            r.entropy_bits = m.human_entropy;
            r.entropy_missing_reason = reasonFor(m.human_entropy, m.missing_reason, "entropy");
          }
        }
        if (r.pairs.empty() && r.probe.ok) {
          r.pairing_note = out.metrics
                               ? "no condition grasp has it as its nearest participant grasp"
                               : "the trial's metrics are not computed yet";
        }
      } else {
        const auto m = std::find_if(metrics.begin(), metrics.end(), [&](const Metric& x) {
          return x.condition == s.condition && x.grasp_id == id;
        });
        if (m != metrics.end()) {
          r.pairs.push_back({kHumanSelection, m->human_grasp_id, m->cosine,
                             reasonFor(m->cosine, m->missing_reason, "cosine")});
          r.pairing_note.clear();
          r.entropy_from_metrics = true;
          r.entropy_bits = m->entropy;
          r.entropy_missing_reason = reasonFor(m->entropy, m->missing_reason, "entropy");
        } else if (r.probe.ok) {
          r.pairing_note = "the trial's metrics are not computed yet";
        }
      }
      g.rows.push_back(std::move(r));
    }
    out.groups.push_back(std::move(g));
  }
  for (const auto& [id, sets] : sets_of) {
    (void)sets;
    if (probes.count(id)) ++out.probes;
  }
  return out;
}

std::size_t addExecutedProbe(TrialProbes& probes, const ProbeResult& probe) {
  std::vector<std::string> sets;
  for (const auto& g : probes.groups) {
    if (std::find(g.grasp_ids.begin(), g.grasp_ids.end(), probe.grasp_id) != g.grasp_ids.end()) {
      sets.push_back(g.condition);
    }
  }
  if (sets.empty()) return 0;
  bool listed = false;
  for (auto& g : probes.groups) {
    if (std::find(sets.begin(), sets.end(), g.condition) == sets.end()) continue;
    const auto at = std::find_if(g.rows.begin(), g.rows.end(), [&](const TrialProbeRow& x) {
      return x.grasp_id == probe.grasp_id;
    });
    if (at != g.rows.end()) {
      listed = true;  // read from the store already, perhaps with the metrics' figures: kept
      continue;
    }
    TrialProbeRow r = rowOf(probe, sets, probes.glcm);
    if (r.probe.ok) r.pairing_note = "the trial's metrics are not computed yet";
    // Keep the set's order: before the first listed row that comes later in the set.
    const auto pos = std::find(g.grasp_ids.begin(), g.grasp_ids.end(), probe.grasp_id);
    auto before = g.rows.begin();
    while (before != g.rows.end() && std::find(g.grasp_ids.begin(), pos, before->grasp_id) != pos) {
      ++before;
    }
    g.rows.insert(before, std::move(r));
  }
  if (!listed) ++probes.probes;
  return sets.size();
}

}  // namespace palpate::study

// A sweep combination's results, recomputed from its store's probes with the combination's
// analysis settings (docs/architecture.md "Sweeps"): the protocol's metrics step replayed through
// the backend's compare(), and on oracle trials the oracle's ranking redone from its recorded
// pool probes. Nothing here probes.

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "palpate/core/error.h"
#include "palpate/study/oracle_probe.h"
#include "palpate/study/sweep.h"
#include "study_util.h"
#include "summary_stats.h"

namespace palpate::study {

namespace {

using nlohmann::json;

const StoredSelection* selectionOf(const std::vector<StoredSelection>& all, const std::string& c) {
  for (const auto& s : all) {
    if (s.condition == c) return &s;
  }
  return nullptr;
}

std::vector<Grasp> graspsOf(const GraspPool& pool, const std::vector<int>& ids) {
  std::vector<Grasp> out;
  for (int id : ids) {
    const auto it = std::find_if(pool.grasps.begin(), pool.grasps.end(),
                                 [&](const Grasp& g) { return g.id == id; });
    PALPATE_CHECK(it != pool.grasps.end(), "grasp " << id << " is not in the trial's pool");
    out.push_back(*it);
  }
  return out;
}

using detail::probesOfIds;

// One finished trial's reference set under the settings: the recorded picks, or on an oracle
// trial the picks the oracle makes with this GLCM from its recorded pool probes (with those
// probes: the oracle probed each grasp with the execution step's seed).
struct Reference {
  std::vector<int> ids;
  std::vector<ProbeResult> probes;
  std::vector<OracleProbe> pool_figures;  // empty unless an oracle trial
};

Reference referenceOf(const SessionStore& store, const TrialRow& t, const GraspPool& pool,
                      const std::vector<StoredSelection>& sels,
                      const std::vector<ProbeResult>& probes, const AnalysisSettings& a) {
  Reference r;
  const StoredSelection* human = selectionOf(sels, "human");
  PALPATE_CHECK(human, "trial " << t.id << " is done without the subject's selection");
  const std::vector<ProbeResult> pool_probes = store.oracleObservations(t.id);
  if (pool_probes.empty()) {
    r.ids = human->grasp_ids;
    r.probes = probesOfIds(probes, r.ids);
    return r;
  }
  const PadGeometry pad;
  for (const ProbeResult& p : pool_probes) {
    r.pool_figures.push_back(oracleFigures(p, pad.pitchX() * pad.pitchY(), a.glcm));
  }
  r.ids = oraclePicks(r.pool_figures, pool, t.n_a);
  r.probes = probesOfIds(pool_probes, r.ids);
  return r;
}

MetricRecord recordOf(const TrialRow& t, const ParticipantRow& p, const ObjectColumn& o,
                      int object_position, const std::string& condition, const MatchMetrics& m) {
  MetricRecord r;
  r.participant = p.code;
  r.subject_kind = t.subject_kind;
  r.pilot = p.pilot;
  r.object = o.name;
  r.abbreviation = o.abbreviation;
  r.object_position = object_position;
  r.trial = t.trial_index + 1;
  r.condition = condition;
  r.grasp_id = m.grasp_id;
  r.human_grasp_id = m.reference_grasp_id;
  r.position_error_m = m.position_error_m;
  r.orientation_error_phi = m.orientation_error_phi;
  r.orientation_error_geodesic_rad = m.orientation_error_geodesic_rad;
  r.orientation_error_jaw_symmetric_rad = m.orientation_error_jaw_symmetric_rad;
  r.cosine_similarity = m.cosine_similarity;
  r.entropy_bits = m.entropy_bits;
  r.human_entropy_bits = m.reference_entropy_bits;
  r.missing_reason = m.missing_reason;
  return r;
}

json meanSeJson(const std::vector<double>& v) {
  const detail::MeanSe s = detail::meanSe(v);
  return {{"n", s.n}, {"missing", s.missing}, {"mean", s.mean}, {"se", s.se}};
}

// Per condition: the mean over trials of each trial's mean probe entropy, the cosine over all
// rows, Table I's errors as the mean of its cells, the normalized informativeness.
json conditionJson(const std::string& cond, const std::vector<MetricRecord>& records,
                   const TableOne& table, const InformativenessReport& info) {
  std::map<std::tuple<std::string, std::string, int>, std::vector<double>> per_trial;
  std::vector<double> cosine, participant;
  for (const MetricRecord& r : records) {
    if (r.condition != cond) continue;
    per_trial[{r.participant, r.object, r.trial}].push_back(r.entropy_bits);
    cosine.push_back(r.cosine_similarity);
  }
  std::vector<double> trial_entropy, pos, phi;
  for (const auto& [key, v] : per_trial) trial_entropy.push_back(detail::meanSe(v).mean);
  for (const TableOneCell& c : table.cells) {
    if (c.condition != cond) continue;
    pos.push_back(c.position_error_m);
    phi.push_back(c.orientation_error_phi);
  }
  json j = {{"mean_entropy_bits", detail::meanSe(trial_entropy).mean},
            {"cosine", meanSeJson(cosine)},
            {"position_error_m", detail::meanSe(pos).mean},
            {"orientation_error_phi", detail::meanSe(phi).mean},
            {"normalized", nullptr}};
  for (const ConditionInformativeness& c : info.conditions) {
    if (c.condition != cond) continue;
    j["normalized"] = {{"trials", c.trials},
                       {"mean", c.mean},
                       {"lower", c.interval.lower},
                       {"upper", c.interval.upper}};
  }
  return j;
}

}  // namespace

json combinationResults(const SessionStore& store, TrialBackend& backend, const AnalysisSettings& a,
                        const AnalysisOptions& options) {
  const StudyDefinition def = store.definition();
  const std::vector<ObjectColumn> objects = loadObjectColumns(store);
  std::map<std::int64_t, ParticipantRow> participants;
  for (const auto& p : store.participants()) participants[p.id] = p;
  std::vector<std::string> conditions;
  for (Condition c : def.conditions) conditions.push_back(toString(c));
  std::vector<MetricRecord> records;
  std::vector<InformativenessTrial> info;
  std::size_t total = 0, done = 0, skipped = 0;
  for (const TrialRow& t : store.trials()) {
    ++total;
    skipped += t.status == TrialStatus::kSkipped;
    if (t.status != TrialStatus::kDone) continue;
    ++done;
    const ParticipantRow& p = participants.at(t.participant_id);
    if ((t.subject_kind != "human" && !options.include_scripted) ||
        (p.pilot && !options.include_pilot)) {
      continue;
    }
    const GraspPool pool = store.pool(*store.currentPoolId(t.id));
    const auto sels = store.selections(t.id);
    const auto probes = store.probes(t.id);
    const Reference ref = referenceOf(store, t, pool, sels, probes, a);
    const std::vector<Grasp> reference = graspsOf(pool, ref.ids);
    std::map<std::string, std::vector<double>> entropies;
    for (const std::string& cond : conditions) {
      const StoredSelection* s = selectionOf(sels, cond);
      PALPATE_CHECK(s, "condition " << cond << " has no selection in trial " << t.id);
      const auto matches = backend.compare(reference, ref.probes, graspsOf(pool, s->grasp_ids),
                                           probesOfIds(probes, s->grasp_ids));
      for (const MatchMetrics& m : matches) {
        records.push_back(recordOf(t, p, objects.at(t.object_index), t.object_index, cond, m));
        entropies[cond].push_back(m.entropy_bits);
      }
    }
    if (!ref.pool_figures.empty()) {
      info.push_back(informativenessTrial(t, ref.pool_figures, ref.ids, entropies));
    }
  }
  const TableOne table = computeTableOne(records, objects, store.trialsPerObject(), options);
  const InformativenessReport rep = summarizeInformativeness(std::move(info), conditions);
  json conds = json::object();
  for (const std::string& c : conditions) conds[c] = conditionJson(c, records, table, rep);
  return {{"trials",
           {{"total", total},
            {"done", done},
            {"skipped", skipped},
            {"finished", done + skipped == total}}},
          {"informativeness_trials", rep.trials.size()},
          {"analysis", analysisSettingsJson(a)},
          {"conditions", conds},
          {"positive_control",
           {{"trials", rep.control.trials},
            {"oracle_entropy_bits", rep.control.oracle_entropy},
            {"random_entropy_bits", rep.control.random_entropy},
            {"p_value", rep.control.test.p_value}}}};
}

}  // namespace palpate::study

#include "palpate/study/analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "palpate/core/error.h"
#include "store_internal.h"
#include "summary_stats.h"

namespace palpate::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();


std::vector<MetricRecord> readRecords(const SqlTable& t) {
  std::vector<MetricRecord> out;
  for (const auto& row : t.rows) {
    MetricRecord r;
    int i = 0;
    r.participant = detail::sqlText(row[i++]);
    r.subject_kind = detail::sqlText(row[i++]);
    r.pilot = detail::sqlInteger(row[i++], 0) != 0;
    r.object = detail::sqlText(row[i++]);
    r.abbreviation = detail::sqlText(row[i++]);
    r.object_position = static_cast<int>(detail::sqlInteger(row[i++], 0));
    r.trial = static_cast<int>(detail::sqlInteger(row[i++], 0)) + 1;
    r.condition = detail::sqlText(row[i++]);
    r.grasp_id = static_cast<int>(detail::sqlInteger(row[i++], 0));
    r.human_grasp_id = static_cast<int>(detail::sqlInteger(row[i++], 0));
    r.position_error_m = detail::sqlReal(row[i++]);
    r.orientation_error_phi = detail::sqlReal(row[i++]);
    r.orientation_error_geodesic_rad = detail::sqlReal(row[i++]);
    r.orientation_error_jaw_symmetric_rad = detail::sqlReal(row[i++]);
    r.cosine_similarity = detail::sqlReal(row[i++]);
    r.entropy_bits = detail::sqlReal(row[i++]);
    r.human_entropy_bits = detail::sqlReal(row[i++]);
    r.missing_reason = detail::sqlText(row[i++]);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

bool includedInAnalysis(const MetricRecord& r, const AnalysisOptions& o) {
  if (r.subject_kind != "human" && !o.include_scripted) return false;
  if (r.pilot && !o.include_pilot) return false;
  return true;
}

ConditionResults loadConditionResults(const SessionStore& store, const std::string& condition,
                                      const AnalysisOptions& options) {
  ConditionResults r;
  r.condition = condition;
  r.objects = loadObjectColumns(store);
  r.trials = store.trialsPerObject();
  const std::vector<MetricRecord> records = loadMetricRecords(store);
  r.table = computeTableOne(records, r.objects, r.trials, options);
  r.fig7 = computeFig7(records, r.objects, r.trials, options);
  for (const auto& m : records) {
    if (includedInAnalysis(m, options) && m.condition == condition) ++r.records;
  }
  return r;
}

std::vector<MetricRecord> loadMetricRecords(const SessionStore& store) {
  return readRecords(detail::StoreSql::query(
      store,
      "SELECT p.code, t.subject_kind, p.pilot, o.name, o.abbreviation, o.position, "
      "t.trial_index, m.condition, m.grasp_id, m.human_grasp_id, m.position_error_m, "
      "m.orientation_error_phi, m.orientation_error_geodesic_rad, "
      "m.orientation_error_jaw_symmetric_rad, m.cosine_similarity, m.entropy_bits, "
      "m.human_entropy_bits, m.missing_reason FROM metrics m JOIN trials t ON t.id = m.trial_id "
      "JOIN participants p ON p.id = t.participant_id JOIN objects o ON o.id = t.object_id "
      "ORDER BY p.position, t.sequence, m.id"));
}

std::vector<MetricRecord> loadAgreementRecords(const SessionStore& store) {
  return readRecords(detail::StoreSql::query(
      store,
      "SELECT rp.code, CASE WHEN t.subject_kind = 'human' AND rt.subject_kind = 'human' THEN "
      "'human' ELSE 'scripted' END, MAX(p.pilot, rp.pilot), o.name, o.abbreviation, o.position, "
      "t.trial_index, 'participant:' || p.code, a.grasp_id, a.reference_grasp_id, "
      "a.position_error_m, a.orientation_error_phi, a.orientation_error_geodesic_rad, "
      "a.orientation_error_jaw_symmetric_rad, a.cosine_similarity, a.entropy_bits, "
      "a.reference_entropy_bits, a.missing_reason FROM agreement a JOIN trials t ON t.id = "
      "a.trial_id JOIN trials rt ON rt.id = a.reference_trial_id JOIN participants p ON p.id = "
      "t.participant_id JOIN participants rp ON rp.id = rt.participant_id JOIN objects o ON "
      "o.id = t.object_id ORDER BY rp.position, p.position, o.position, t.trial_index, a.id"));
}

std::vector<ObjectColumn> loadObjectColumns(const SessionStore& store) {
  std::vector<ObjectColumn> out;
  for (const auto& row :
       detail::StoreSql::query(store, "SELECT name, abbreviation FROM objects ORDER BY position")
           .rows) {
    out.push_back({detail::sqlText(row[0]), detail::sqlText(row[1])});
  }
  return out;
}

const TableOneCell* TableOne::find(const std::string& condition, const std::string& object,
                                   int trial) const {
  for (const auto& c : cells) {
    if (c.condition == condition && c.object == object && c.trial == trial) return &c;
  }
  return nullptr;
}

std::vector<double> TableOne::row(const std::string& condition, const std::string& metric) const {
  std::vector<double> out;
  for (const auto& o : objects) {
    for (int t = 1; t <= trials; ++t) {
      const TableOneCell* c = find(condition, o.name, t);
      if (!c) {
        out.push_back(kNaN);
      } else if (metric == "position_error_m") {
        out.push_back(c->position_error_m);
      } else if (metric == "orientation_error_phi") {
        out.push_back(c->orientation_error_phi);
      } else if (metric == "orientation_error_geodesic_rad") {
        out.push_back(c->orientation_error_geodesic_rad);
      } else if (metric == "orientation_error_jaw_symmetric_rad") {
        out.push_back(c->orientation_error_jaw_symmetric_rad);
      } else {
        throw Error("Table I has no metric '" + metric + "'");
      }
    }
  }
  return out;
}

TableOne computeTableOne(const std::vector<MetricRecord>& records,
                         const std::vector<ObjectColumn>& objects, int trials,
                         const AnalysisOptions& options) {
  TableOne table;
  table.objects = objects;
  table.trials = trials;
  // (condition, object, trial, participant) -> the trial's grasp rows.
  std::map<std::tuple<std::string, std::string, int, std::string>, std::vector<const MetricRecord*>>
      groups;
  std::vector<std::string> conditions;
  for (const auto& r : records) {
    if (!includedInAnalysis(r, options)) continue;
    if (std::find(conditions.begin(), conditions.end(), r.condition) == conditions.end()) {
      conditions.push_back(r.condition);
    }
    groups[{r.condition, r.object, r.trial, r.participant}].push_back(&r);
  }
  table.conditions = conditions;
  for (const auto& cond : conditions) {
    for (int t = 1; t <= trials; ++t) {
      for (const auto& o : objects) {
        std::vector<double> pos, phi, geo, jaw;
        TableOneCell cell;
        cell.condition = cond;
        cell.object = o.name;
        cell.trial = t;
        for (const auto& [key, rows] : groups) {
          if (std::get<0>(key) != cond || std::get<1>(key) != o.name || std::get<2>(key) != t) {
            continue;
          }
          std::vector<double> p, f, g, j;
          for (const MetricRecord* r : rows) {
            p.push_back(r->position_error_m);
            f.push_back(r->orientation_error_phi);
            g.push_back(r->orientation_error_geodesic_rad);
            j.push_back(r->orientation_error_jaw_symmetric_rad);
          }
          pos.push_back(detail::meanSe(p).mean);
          phi.push_back(detail::meanSe(f).mean);
          geo.push_back(detail::meanSe(g).mean);
          jaw.push_back(detail::meanSe(j).mean);
          cell.grasps += rows.size();
          ++cell.participants;
        }
        if (cell.participants == 0) continue;
        cell.position_error_m = detail::meanSe(pos).mean;
        cell.orientation_error_phi = detail::meanSe(phi).mean;
        cell.orientation_error_geodesic_rad = detail::meanSe(geo).mean;
        cell.orientation_error_jaw_symmetric_rad = detail::meanSe(jaw).mean;
        table.cells.push_back(cell);
      }
    }
  }
  return table;
}

std::vector<Fig7Row> computeFig7(const std::vector<MetricRecord>& records,
                                 const std::vector<ObjectColumn>& objects, int trials,
                                 const AnalysisOptions& options) {
  std::vector<Fig7Row> out;
  std::vector<std::string> conditions;
  for (const auto& r : records) {
    if (includedInAnalysis(r, options) &&
        std::find(conditions.begin(), conditions.end(), r.condition) == conditions.end()) {
      conditions.push_back(r.condition);
    }
  }
  auto add = [&](const std::string& cond, const std::string& object, int trial,
                 const std::string& quantity) {
    std::vector<double> v;
    for (const auto& r : records) {
      if (!includedInAnalysis(r, options) || r.condition != cond || r.trial != trial) continue;
      if (!object.empty() && r.object != object) continue;
      v.push_back(quantity == "cosine_similarity" ? r.cosine_similarity
                  : quantity == "entropy_bits"    ? r.entropy_bits
                                                  : r.human_entropy_bits);
    }
    if (v.empty()) return;
    const detail::MeanSe s = detail::meanSe(v);
    out.push_back({cond, object, trial, quantity, s.n, s.missing, s.mean, s.se});
  };
  for (const auto& cond : conditions) {
    for (int t = 1; t <= trials; ++t) add(cond, "", t, "cosine_similarity");
    for (int t = 1; t <= trials; ++t) {
      for (const auto& o : objects) {
        add(cond, o.name, t, "cosine_similarity");
        add(cond, o.name, t, "entropy_bits");
        add(cond, o.name, t, "human_entropy_bits");
      }
    }
  }
  return out;
}

std::vector<AgreementCell> computeAgreement(const std::vector<MetricRecord>& records,
                                            const AnalysisOptions& options) {
  // (reference, other, object position, trial) in first-seen order.
  using Key = std::tuple<std::string, std::string, int, int>;
  std::map<Key, std::vector<const MetricRecord*>> groups;
  std::vector<Key> order;
  for (const auto& r : records) {
    if (!includedInAnalysis(r, options)) continue;
    const Key key{r.participant, r.condition, r.object_position, r.trial};
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&r);
  }
  std::vector<AgreementCell> out;
  for (const auto& key : order) {
    const auto& rows = groups[key];
    AgreementCell c;
    c.reference = rows.front()->participant;
    c.other = rows.front()->condition.substr(std::string("participant:").size());
    c.object = rows.front()->object;
    c.trial = rows.front()->trial;
    c.grasps = rows.size();
    std::vector<double> p, f, g;
    for (const MetricRecord* r : rows) {
      p.push_back(r->position_error_m);
      f.push_back(r->orientation_error_phi);
      g.push_back(r->orientation_error_geodesic_rad);
    }
    c.position_error_m = detail::meanSe(p).mean;
    c.orientation_error_phi = detail::meanSe(f).mean;
    c.orientation_error_geodesic_rad = detail::meanSe(g).mean;
    out.push_back(c);
  }
  return out;
}

}  // namespace palpate::study

#include "palpate/study/subject_record.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "store_internal.h"

namespace palpate::study {

namespace {

// The picks' state changes one event makes: none for a select of a picked grasp or a deselect of
// an unpicked one (replayPicks skips those too).
bool changes(const std::vector<int>& picks, const HistoryEvent& e) {
  const bool picked = std::find(picks.begin(), picks.end(), e.grasp_id) != picks.end();
  return e.kind == SubjectEventKind::kSelect ? !picked : picked;
}

void applyChange(std::vector<int>& picks, const PickChange& c) {
  if (c.picked) {
    picks.push_back(c.grasp_id);
  } else {
    picks.erase(std::find(picks.begin(), picks.end(), c.grasp_id));
  }
}

}  // namespace

SubjectHistory replaySubjectHistory(const std::vector<HistoryEvent>& events) {
  SubjectHistory h;
  std::vector<int> state;  // as the undo stack sees it (order may differ from replayPicks')
  std::vector<std::pair<SubjectEventKind, int>> plain;
  for (const HistoryEvent& e : events) {
    plain.emplace_back(e.kind, e.grasp_id);
    if (e.kind == SubjectEventKind::kUndo) {
      if (h.done.empty()) continue;
      const PickChange c = h.done.back();
      h.done.pop_back();
      applyChange(state, {c.grasp_id, !c.picked});
      h.undone.insert(h.undone.begin(), c);
      continue;
    }
    if (e.kind != SubjectEventKind::kSelect && e.kind != SubjectEventKind::kDeselect) continue;
    if (!changes(state, e)) continue;
    const PickChange c{e.grasp_id, e.kind == SubjectEventKind::kSelect};
    if (e.redo && !h.undone.empty() && h.undone.front() == c) {
      h.undone.erase(h.undone.begin());
    } else {
      h.undone.clear();  // a fresh action (or a redo that does not match): no redo left
    }
    applyChange(state, c);
    h.done.push_back(c);
  }
  h.picks = replayPicks(plain);
  return h;
}

SubjectHistory subjectHistory(const SessionStore& store, std::int64_t trial_id) {
  const std::string id = std::to_string(trial_id);
  const SqlTable t = detail::StoreSql::query(
      store,
      "SELECT kind, COALESCE(grasp_id, -1), payload_json FROM events WHERE trial_id = " + id +
          " AND id > (SELECT COALESCE(MAX(id), 0) FROM events WHERE trial_id = " + id +
          " AND kind = 'selection_start') AND kind IN ('select', 'deselect', 'undo') ORDER BY id");
  std::vector<HistoryEvent> events;
  for (const auto& row : t.rows) {
    HistoryEvent e;
    const std::string kind = detail::sqlText(row[0]);
    e.kind = kind == "select"     ? SubjectEventKind::kSelect
             : kind == "deselect" ? SubjectEventKind::kDeselect
                                  : SubjectEventKind::kUndo;
    e.grasp_id = static_cast<int>(detail::sqlInteger(row[1], -1));
    const auto payload = nlohmann::json::parse(detail::sqlText(row[2]), nullptr, false);
    e.redo = payload.is_object() && payload.value("redo", false);
    events.push_back(e);
  }
  return replaySubjectHistory(events);
}

int undoTarget(const SessionStore& store, std::int64_t trial_id) {
  const SubjectHistory h = subjectHistory(store, trial_id);
  return h.done.empty() ? -1 : h.done.back().grasp_id;
}

std::vector<ProtocolDeviation> protocolDeviations(const SessionStore& store,
                                                  std::int64_t trial_id) {
  const SqlTable t = detail::StoreSql::query(
      store,
      "SELECT trial_id, wall_time, payload_json FROM events WHERE kind IN ('pause', 'resume') "
      "AND (" +
          std::to_string(trial_id) + " = 0 OR trial_id = " + std::to_string(trial_id) +
          ") ORDER BY id");
  std::vector<ProtocolDeviation> out;
  for (const auto& row : t.rows) {
    const std::int64_t trial = detail::sqlInteger(row[0], 0);
    const auto payload = nlohmann::json::parse(detail::sqlText(row[2]), nullptr, false);
    if (!payload.is_object() || !payload.contains("deviation")) continue;  // the trial's own
    const std::string kind = payload.value("deviation", "");
    if (kind == "subject_mode_left") {
      ProtocolDeviation d;
      d.trial_id = trial;
      d.left_at = detail::sqlText(row[1]);
      d.picks_at_leave = payload.value("picks", 0);
      out.push_back(d);
      continue;
    }
    if (kind != "subject_mode_returned") continue;
    // Handed back: closes this trial's latest open deviation.
    for (auto it = out.rbegin(); it != out.rend(); ++it) {
      if (it->trial_id == trial && it->returned_at.empty()) {
        it->returned_at = detail::sqlText(row[1]);
        break;
      }
    }
  }
  return out;
}

std::string describeDeviations(const std::vector<ProtocolDeviation>& deviations) {
  std::string out;
  for (const ProtocolDeviation& d : deviations) {
    if (!out.empty()) out += "; ";
    out += "subject mode left during the selection at " + d.left_at + " (" +
           std::to_string(d.picks_at_leave) + " picks), " +
           (d.returned_at.empty() ? std::string("not handed back")
                                  : "handed back at " + d.returned_at);
  }
  return out;
}

}  // namespace palpate::study

#pragma once

// What the store keeps of a subject's selection beyond the picks (docs/operator_view.md
// "Leaving subject mode", docs/robustness.md): the undo / redo history rebuilt from the stored
// events (so a selection resumed after a kill undoes as it would have), and the protocol
// deviations of a trial (the operator took the view back while the subject was still picking).

#include <cstdint>
#include <string>
#include <vector>

#include "palpate/study/session_store.h"

namespace palpate::study {

// One stored subject event as the history needs it: select / deselect / undo, the grasp whose
// state changed, and whether a select / deselect was a redo (payload {"redo": true}).
struct HistoryEvent {
  SubjectEventKind kind = SubjectEventKind::kSelect;
  int grasp_id = -1;
  bool redo = false;
};

// One change of a pick state: the grasp and its state after the change.
struct PickChange {
  int grasp_id = -1;
  bool picked = false;
  bool operator==(const PickChange& o) const {
    return grasp_id == o.grasp_id && picked == o.picked;
  }
};

// The subject's undo / redo history: applying `done` in order to an empty selection gives the
// picks; `undone` are the changes Redo re-applies, next first. A fresh select or deselect clears
// `undone`, as an undo stack does; a redo (stored as the select or deselect it re-applies, with
// the redo flag) takes the next one of `undone`.
struct SubjectHistory {
  std::vector<int> picks;  // replayPicks of the same events
  std::vector<PickChange> done;
  std::vector<PickChange> undone;
};
SubjectHistory replaySubjectHistory(const std::vector<HistoryEvent>& events);
// The events since the trial's latest selection_start, replayed.
SubjectHistory subjectHistory(const SessionStore& store, std::int64_t trial_id);
// The grasp the next undo reverts (the last of `done`), -1 when there is nothing to undo.
int undoTarget(const SessionStore& store, std::int64_t trial_id);

// The operator left subject mode while the subject was picking and, when they handed it back,
// returned it (SessionStore::recordSubjectModeChange: "pause" / "resume" events with a
// "deviation" payload). Times are the events' wall-clock times (UTC, ISO 8601).
struct ProtocolDeviation {
  std::int64_t trial_id = 0;
  std::string left_at;
  std::string returned_at;  // "" when the view was not handed back (yet)
  int picks_at_leave = 0;   // the subject's picks when the operator took the view
};
// Every deviation of one trial (trial_id > 0) or of all trials (0), in the order they happened.
std::vector<ProtocolDeviation> protocolDeviations(const SessionStore& store,
                                                  std::int64_t trial_id = 0);
// "subject mode left during the selection at T (k picks), handed back at T2"; several joined by
// "; "; "" for none. What trials.csv's protocol_deviation column and the report say.
std::string describeDeviations(const std::vector<ProtocolDeviation>& deviations);

}  // namespace palpate::study

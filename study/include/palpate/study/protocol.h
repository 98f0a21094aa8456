#pragma once

// The protocol engine (paper IV, docs/method.md "Study protocol"): steps a trial through
//   capture -> pool -> algorithm and control selections -> subject selection (blind: the subject
//   is told n_a only; exactly n_a picks) -> execution of every grasp -> metrics,
// committing each step to the session store as it completes. Any step can be interrupted (a
// crash, a pause); the engine resumes at the step the store says is next, with the subject's
// committed picks. The GUI drives the subject calls (select, deselect, undo, viewChange, confirm)
// itself; headless runs use a Subject (scripted_participant.h) through runTrial/runStudy.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palpate/study/session_store.h"
#include "palpate/study/study_definition.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

// What the subject may see while picking: the cloud, the pool and n_a, never the algorithm's set.
struct SubjectView {
  const TrialRow* trial = nullptr;
  const Cloud* cloud = nullptr;
  const GraspPool* pool = nullptr;
  int n_a = 0;
  std::vector<int> picks;   // current picks, in order
  std::size_t actions = 0;  // subject actions committed so far in this selection
};

// One subject action, from a scripted Subject or the GUI (ProtocolEngine::apply).
struct SubjectAction {
  using Kind = SubjectEventKind;
  Kind kind = Kind::kConfirm;
  int grasp_id = -1;               // select / deselect / redo
  bool picked = false;             // redo: the grasp's pick state after it
  Pose camera = Pose::Identity();  // view change: base_from_view camera pose
};

// A participant in a headless run. next() must depend only on the view (and the subject's own
// seed), so that a resumed selection continues as it would have.
class Subject {
 public:
  virtual ~Subject() = default;
  virtual std::string kind() const = 0;    // "scripted" (a human uses the GUI, not this)
  virtual std::string source() const = 0;  // "policy" or the pick file: stored with the trial
  virtual SubjectAction next(const SubjectView& view) = 0;
};

struct EngineOptions {
  std::string command;  // the command line, stored with the session
};

class ProtocolEngine {
 public:
  // Reads the definition back from the store (the store is the truth, not the YAML beside it).
  ProtocolEngine(SessionStore& store, TrialBackend& backend, const EngineOptions& options = {});

  const StudyDefinition& definition() const { return def_; }
  SessionStore& store() { return store_; }

  // The next trial to run (active or paused first, then pending), in participant then sequence
  // order; restricted to one participant code when given. nullopt when all are done or skipped.
  std::optional<TrialRow> nextTrial(const std::string& participant = "") const;

  // Starts a pending trial (recording who picks), or resumes a paused one.
  void begin(std::int64_t trial_id, const std::string& subject_kind,
             const std::string& subject_source);
  // Runs the automatic steps from where the trial stands until it needs the subject (returns
  // kSubject) or is done (kDone). `stop` is checked between steps (and between probes).
  TrialStep advance(std::int64_t trial_id, const std::atomic<bool>* stop = nullptr);

  // ---- the subject's calls; each commits one event ----
  // Throws unless the trial waits for the subject. The view's pointers stay valid until the next
  // call.
  SubjectView subjectView(std::int64_t trial_id);
  void select(std::int64_t trial_id, int grasp_id);
  void deselect(std::int64_t trial_id, int grasp_id);
  void undo(std::int64_t trial_id);
  void viewChange(std::int64_t trial_id, const Pose& camera);
  // Exactly n_a distinct picks, or palpate::Error and nothing written.
  void confirm(std::int64_t trial_id);
  // One of the above by kind. A redo is recorded as the select (picked) or deselect it
  // re-applies: a later undo then reverts it, as the store's replayPicks expects.
  void apply(std::int64_t trial_id, const SubjectAction& action);

  // The grasps execution probes, in order: the human's picks, then each condition's set in the
  // study's order, every grasp once. Empty before the selections.
  std::vector<int> probeOrder(std::int64_t trial_id) const;
  // Those of probeOrder without a stored probe yet.
  std::vector<int> probesRemaining(std::int64_t trial_id) const;

  void pause(std::int64_t trial_id, const std::string& reason);
  void redoCapture(std::int64_t trial_id, const std::string& reason);
  void skip(std::int64_t trial_id, const std::string& reason);

  // Headless: begin/resume the trial and run it to the end with `subject`. Returns false when
  // `stop` was raised (the trial is then paused, and resumes where it stood).
  bool runTrial(std::int64_t trial_id, Subject& subject, const std::atomic<bool>* stop = nullptr);

 private:
  void doCapture(const TrialRow& t);
  void doPool(const TrialRow& t);
  void doSelect(const TrialRow& t);
  bool doExecute(const TrialRow& t, const std::atomic<bool>* stop);
  void doMetrics(const TrialRow& t);
  CaptureResult loadCapture(std::int64_t trial_id);
  void checkPickable(std::int64_t trial_id, int grasp_id);

  SessionStore& store_;
  TrialBackend& backend_;
  StudyDefinition def_;
  // The capture of the trial in hand, reloaded from its file (checksum verified) after commit.
  std::int64_t cached_cloud_id_ = 0;
  CaptureResult cached_capture_;
  TrialRow view_trial_;  // what the last SubjectView points to
  GraspPool view_pool_;
};

// Pool grasps for the control conditions (paper IV controls; each exactly n_a, from the pool):
// uniform random without replacement, and lowest ranking cost (ties by id). Throws
// palpate::Error when the pool has fewer than n_a grasps.
std::vector<int> randomControl(const GraspPool& pool, int n_a, std::uint64_t seed);
std::vector<int> topRankedControl(const GraspPool& pool, int n_a);

struct RunOptions {
  std::string participant;                  // only this participant code ("" = all, in order)
  const std::atomic<bool>* stop = nullptr;  // raised by SIGINT/SIGTERM in the CLI: pause and return
  // Called after each finished trial: (done, total) trials of the run's participants.
  std::function<void(std::size_t, std::size_t, const TrialRow&)> progress;
  // Headless runs without an operator (demo, soak, batch studies): > 0 means a trial whose step
  // fails (no object found, empty pool, n_a = 0 ...) has its capture redone up to this many
  // times, then is skipped with the error as the reason; both are recorded on the trial. 0 = stop
  // at the first failure and let the operator decide (the error is thrown).
  int unattended_attempts = 0;
};

struct RunSummary {
  std::size_t trials_done = 0;   // finished in this call
  std::size_t trials_total = 0;  // trials of the participants run
  std::size_t trials_remaining = 0;
  bool stopped = false;  // paused by `stop`
  std::size_t recaptures = 0;     // unattended: captures redone after a failure
  std::size_t trials_skipped = 0;  // unattended: trials given up, with the error as reason
};

// Runs every remaining trial headless, one Subject per participant from `subject_for`.
RunSummary runStudy(
    ProtocolEngine& engine,
    const std::function<std::unique_ptr<Subject>(const ParticipantRow&)>& subject_for,
    const RunOptions& options = {});

}  // namespace palpate::study

#pragma once

// The operator's workflow of one study, UI-free (docs/architecture.md "Libraries and layers"):
// what the GUI's study mode decides (which step is next for a trial, running the pipeline up to
// the subject, checking that a trial may be executed and how many probes it still needs, a
// trial's scene with the algorithm's set and the subject's picks, the subject's actions, a
// trial's executed probes, the results for the comparison panel), over the session store and
// the protocol engine. The GUI's StudyController runs these calls in its worker thread, forwards
// the results as signals and draws; it decides nothing itself.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "palpate/core/saliency.h"
#include "palpate/core/tactile_poses.h"
#include "palpate/core/types.h"
#include "palpate/study/analysis.h"
#include "palpate/study/protocol.h"
#include "palpate/study/session_store.h"
#include "palpate/study/subject_record.h"
#include "palpate/study/trial_backend.h"
#include "palpate/study/trial_probes.h"

namespace palpate::study {

// What the operator does next with a trial.
enum class OperatorStep {
  kRunPipeline,  // capture, pool and selections remain: run the pipeline
  kSubject,      // the selection waits for the subject
  kExecute,      // the subject confirmed: execute the conditions (and the metrics)
  kResults,      // done: look at the results
  kSkipped,      // given up (its reason is on the trial)
};
const char* toString(OperatorStep step);
// The next step of a trial as the store last described it (status and step); the GUI uses this on
// the row it read while idle, OperatorWorkflow::nextStep on a fresh read.
OperatorStep operatorStepOf(const TrialRow& trial);

// A trial as the 3D view shows it, at or after the subject step.
struct OperatorScene {
  std::int64_t trial_id = 0;
  TrialStep step = TrialStep::kSubject;
  CloudPtr cloud;  // the current capture (base frame)
  CloudGrid grid;  // its depth grid (CaptureResult::grid); empty when not organized
  GraspPool pool;
  std::vector<int> algorithm_ids;  // the algorithm's set: hidden from the subject
  int n_a = 0;                     // what the subject is told
  std::vector<int> picks;          // the subject's picks, in order (replayed while picking)
  SubjectHistory history;          // while picking: their undo / redo history (subject_record.h)
  // The saliency layers of the capture (computeSaliency with the study's method params) and the
  // tactile poses on them; a null map when not asked for, or with layers_note saying why they
  // could not be computed.
  SaliencyParams params;
  std::shared_ptr<const SaliencyMap> map;
  std::vector<TactilePose> tactile_poses;
  std::string layers_note;
};

class OperatorWorkflow {
 public:
  // Begins a session on the store (ProtocolEngine) with `backend`; both must outlive this.
  OperatorWorkflow(SessionStore& store, TrialBackend& backend, const EngineOptions& options = {});

  SessionStore& store() { return store_; }
  const SessionStore& store() const { return store_; }
  const StudyDefinition& definition() const { return engine_.definition(); }

  OperatorStep nextStep(std::int64_t trial_id) const;

  // Begins (or resumes) the trial for a human subject and runs the automatic steps up to the
  // subject. Returns false when `stop` stopped it first. Throws palpate::Error when the trial is
  // already past the subject step (execute it or look at its results).
  bool runToSubject(std::int64_t trial_id, const std::atomic<bool>* stop = nullptr);

  // The grasps execution will still probe, in order (ProtocolEngine::probesRemaining). Throws
  // palpate::Error unless the subject has confirmed (the trial is at execute or metrics).
  std::vector<int> checkExecutable(std::int64_t trial_id) const;
  // Executes the conditions and computes the metrics. When `stop` interrupts it, the trial is
  // paused ("aborted by the operator"; it resumes where it stood) and false is returned.
  bool execute(std::int64_t trial_id, const std::atomic<bool>* stop = nullptr);

  // The trial's scene; `with_layers` adds the saliency layers (one computeSaliency: seconds).
  // Throws palpate::Error before the trial has a capture and a pool.
  OperatorScene scene(std::int64_t trial_id, bool with_layers) const;

  // The algorithm's set and the subject's stored picks of a trial (empty before they exist).
  std::vector<int> algorithmSet(std::int64_t trial_id) const;
  std::vector<int> humanPicks(std::int64_t trial_id) const;

  // The subject's action, committed now (ProtocolEngine::apply). Throws palpate::Error when the
  // store refuses it (e.g. confirm with the wrong count).
  void apply(std::int64_t trial_id, const SubjectAction& action);
  // The operator takes the view back while the subject picks (left) or hands it back: recorded
  // as a protocol deviation (SessionStore::recordSubjectModeChange). Throws palpate::Error
  // unless the trial waits for the subject.
  void recordSubjectModeChange(std::int64_t trial_id, bool left, int picks);
  std::vector<ProtocolDeviation> deviations(std::int64_t trial_id) const;

  // The trial's executed probes by condition, with the analysis' entropy, pair and cosine of each
  // (loadTrialProbes; docs/operator_view.md "Probes of a trial"). Throws palpate::Error for an
  // unknown trial.
  TrialProbes probes(std::int64_t trial_id) const;

  // Table I and Fig. 7 of one condition against the human reference, for the comparison panel.
  ConditionResults results(const std::string& condition = toString(Condition::kAlgorithm),
                           const AnalysisOptions& options = {}) const;

 private:
  std::vector<int> selectionOf(std::int64_t trial_id, const std::string& condition) const;

  SessionStore& store_;
  ProtocolEngine engine_;
};

}  // namespace palpate::study

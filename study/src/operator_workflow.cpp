#include "palpate/study/operator_workflow.h"

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/method_params.h"
#include "palpate/core/pipeline.h"

namespace palpate::study {

const char* toString(OperatorStep step) {
  switch (step) {
    case OperatorStep::kRunPipeline:
      return "run_pipeline";
    case OperatorStep::kSubject:
      return "subject";
    case OperatorStep::kExecute:
      return "execute";
    case OperatorStep::kResults:
      return "results";
    case OperatorStep::kSkipped:
      return "skipped";
  }
  return "unknown";
}

OperatorWorkflow::OperatorWorkflow(SessionStore& store, TrialBackend& backend,
                                   const EngineOptions& options)
    : store_(store), engine_(store, backend, options) {}

OperatorStep OperatorWorkflow::nextStep(std::int64_t trial_id) const {
  return operatorStepOf(store_.trial(trial_id));
}

OperatorStep operatorStepOf(const TrialRow& t) {
  if (t.status == TrialStatus::kSkipped) return OperatorStep::kSkipped;
  if (t.status == TrialStatus::kDone) return OperatorStep::kResults;
  switch (t.step) {
    case TrialStep::kCapture:
    case TrialStep::kPool:
    case TrialStep::kSelect:
      return OperatorStep::kRunPipeline;
    case TrialStep::kSubject:
      return OperatorStep::kSubject;
    case TrialStep::kExecute:
    case TrialStep::kMetrics:
      return OperatorStep::kExecute;
    case TrialStep::kDone:
      return OperatorStep::kResults;
  }
  return OperatorStep::kRunPipeline;
}

bool OperatorWorkflow::runToSubject(std::int64_t trial_id, const std::atomic<bool>* stop) {
  engine_.begin(trial_id, "human", "gui");
  const TrialStep step = engine_.advance(trial_id, stop);
  if (step == TrialStep::kSubject) return true;
  if (stop && stop->load()) return false;
  throw Error("trial " + std::to_string(trial_id) + " is past the subject step (" + toString(step) +
              "); execute it or look at its results");
}

std::vector<int> OperatorWorkflow::checkExecutable(std::int64_t trial_id) const {
  const TrialRow t = store_.trial(trial_id);
  if (t.step != TrialStep::kExecute && t.step != TrialStep::kMetrics) {
    throw Error("trial " + std::to_string(trial_id) + " is at step " + toString(t.step) +
                "; the subject must confirm their picks before the conditions are executed");
  }
  return engine_.probesRemaining(trial_id);
}

bool OperatorWorkflow::execute(std::int64_t trial_id, const std::atomic<bool>* stop) {
  engine_.begin(trial_id, "human", "gui");  // resumes a paused (aborted) trial
  const TrialStep step = engine_.advance(trial_id, stop);
  if (step == TrialStep::kDone) return true;
  engine_.pause(trial_id, "aborted by the operator");
  return false;
}

std::vector<int> OperatorWorkflow::selectionOf(std::int64_t trial_id,
                                               const std::string& condition) const {
  for (const auto& sel : store_.selections(trial_id)) {
    if (sel.condition == condition) return sel.grasp_ids;
  }
  return {};
}

std::vector<int> OperatorWorkflow::algorithmSet(std::int64_t trial_id) const {
  return selectionOf(trial_id, toString(Condition::kAlgorithm));
}

std::vector<int> OperatorWorkflow::humanPicks(std::int64_t trial_id) const {
  return selectionOf(trial_id, kHumanSelection);
}

OperatorScene OperatorWorkflow::scene(std::int64_t trial_id, bool with_layers) const {
  OperatorScene s;
  s.trial_id = trial_id;
  const TrialRow t = store_.trial(trial_id);
  const auto capture = store_.currentCapture(trial_id);
  const auto pool_id = store_.currentPoolId(trial_id);
  if (!capture || !pool_id) {
    throw Error("trial " + std::to_string(trial_id) +
                " has no capture or pool yet; run its pipeline first");
  }
  s.step = t.step;
  LoadedCloud loaded = loadCloud(store_.verifiedCaptureFile(trial_id, *capture));
  s.cloud = loaded.cloud;
  s.grid = std::move(loaded.grid);
  s.pool = store_.pool(*pool_id);
  s.n_a = t.n_a;
  s.algorithm_ids = algorithmSet(trial_id);
  // While the subject picks, their picks are the committed events replayed; after the confirm,
  // the stored set.
  if (t.step == TrialStep::kSubject) {
    s.history = subjectHistory(store_, trial_id);
    s.picks = s.history.picks;
  } else {
    s.picks = humanPicks(trial_id);
  }
  if (!with_layers) return s;
  try {
    const MethodParams method = methodParamsFromJson(definition().method);
    s.params = method.saliency;
    PipelineOptions run;  // the saliency layers and the tactile poses only
    run.pool = false;
    run.selection = false;
    PipelineResult layers = runTactilePipeline(s.cloud, method, run);
    s.tactile_poses = std::move(layers.tactile_poses);
    s.map = std::move(layers.saliency);
  } catch (const Error& e) {
    s.layers_note = std::string("No saliency layers for this capture: ") + e.what();
  }
  return s;
}

void OperatorWorkflow::apply(std::int64_t trial_id, const SubjectAction& action) {
  engine_.apply(trial_id, action);
}

void OperatorWorkflow::recordSubjectModeChange(std::int64_t trial_id, bool left, int picks) {
  store_.recordSubjectModeChange(trial_id, left, picks);
}

std::vector<ProtocolDeviation> OperatorWorkflow::deviations(std::int64_t trial_id) const {
  return protocolDeviations(store_, trial_id);
}

TrialProbes OperatorWorkflow::probes(std::int64_t trial_id) const {
  return loadTrialProbes(store_, trial_id);
}

ConditionResults OperatorWorkflow::results(const std::string& condition,
                                           const AnalysisOptions& options) const {
  return loadConditionResults(store_, condition, options);
}

}  // namespace palpate::study

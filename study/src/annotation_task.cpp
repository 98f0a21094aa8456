// The annotation task's steps, the scripted annotators and the headless run (annotation_task.h;
// docs/method.md "Annotation task").

#include "palpate/study/annotation_task.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "annotation_store_internal.h"
#include "palpate/core/error.h"
#include "palpate/core/method_params.h"
#include "palpate/core/saliency.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

// Capture of (object, trial) with a seed of the study and the scene only, so that the scene is
// the same whoever's trial captures it; then the algorithm's map and the curvature baseline.
void captureScene(SessionStore& store, TrialBackend& backend, const AnnotationTrialRow& t) {
  const StudyDefinition def = store.definition();
  CaptureRequest req;
  req.object = &def.objects.at(static_cast<std::size_t>(t.object_index));
  req.object_index = t.object_index;
  req.trial_index = t.trial_index;
  req.base_from_object = objectPose(def, t.object_index, t.trial_index);
  req.seed = deriveSeed(def.seed, {7, static_cast<std::uint64_t>(t.object_index),
                                   static_cast<std::uint64_t>(t.trial_index)});
  req.record_dir = (fs::path(store.dir()) / "captures" /
                    ("annotation_object" + std::to_string(t.object_index + 1) + "_trial" +
                     std::to_string(t.trial_index + 1)))
                       .string();
  const CaptureResult c = backend.capture(req);
  if (!c.cloud || c.cloud->empty()) {
    throw Error("the capture of '" + t.object + "' (annotation trial " +
                std::to_string(t.trial_index + 1) +
                ") gave no points; check the object and the camera, then resume");
  }
  const MethodParams method = methodParamsFromJson(def.method);
  const SaliencyMap map = computeSaliency(*c.cloud, method.saliency);
  AnnotationScene scene;
  scene.object_index = t.object_index;
  scene.trial_index = t.trial_index;
  scene.source = c.source;
  scene.saliency.assign(map.saliency.begin(), map.saliency.end());
  scene.salient = map.salient;
  scene.geometric = curvatureMap(map.normals);
  detail::insertAnnotationScene(store, scene, *c.cloud, c.grid);
}

AnnotationScene sceneOf(const SessionStore& store, const AnnotationTrialRow& t) {
  auto scene = annotationScene(store, t.object_index, t.trial_index);
  PALPATE_CHECK(scene.has_value(), "annotation trial " << t.id << " has no scene");
  return *scene;
}

AnnotationTrialRow activeTrial(const SessionStore& store, std::int64_t trial_id, const char* what) {
  const AnnotationTrialRow t = detail::annotationTrial(store, trial_id);
  if (t.status != AnnotationStatus::kActive) {
    throw Error(std::string(what) + ": annotation trial " + std::to_string(trial_id) + " (" +
                t.participant + ", " + t.object + ", trial " + std::to_string(t.trial_index + 1) +
                ") is " + toString(t.status) + ", not active; begin it first");
  }
  return t;
}

void checkStroke(const AnnotationStroke& stroke, std::size_t points) {
  if (stroke.value > 1) {
    throw Error("stroke: label " + std::to_string(stroke.value) + " is not 0 or 1");
  }
  std::vector<int> sorted = stroke.points;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    if (sorted[k] < 0 || static_cast<std::size_t>(sorted[k]) >= points) {
      throw Error("stroke: point " + std::to_string(sorted[k]) + " is outside the scene's " +
                  std::to_string(points) + " points");
    }
    if (k > 0 && sorted[k] == sorted[k - 1]) {
      throw Error("stroke: point " + std::to_string(sorted[k]) + " is listed twice");
    }
  }
}

class ScriptedAnnotator : public Annotator {
 public:
  explicit ScriptedAnnotator(AnnotationRule rule) : rule_(rule) {}
  std::string kind() const override { return "scripted"; }
  std::string source() const override { return std::string("annotate:") + toString(rule_); }

  AnnotationAction next(const AnnotationView& view) override {
    const std::vector<AnnotationStroke>& plan = planFor(view);
    AnnotationAction a;
    if (view.strokes >= plan.size()) {
      a.confirm = true;
    } else {
      a.stroke = plan[view.strokes];
    }
    return a;
  }

 private:
  // The rule's points in two paint strokes: the lower half of their indices, then the rest.
  const std::vector<AnnotationStroke>& planFor(const AnnotationView& view) {
    const std::int64_t id = view.trial ? view.trial->id : 0;
    auto it = plans_.find(id);
    if (it != plans_.end()) return it->second;
    const PointLabels labels = scriptedAnnotation(*view.cloud, rule_);
    std::vector<int> points;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i]) points.push_back(static_cast<int>(i));
    }
    std::vector<AnnotationStroke> plan;
    const std::size_t half = points.size() / 2;
    for (const auto& [from, to] : {std::pair<std::size_t, std::size_t>{0, half},
                                   std::pair<std::size_t, std::size_t>{half, points.size()}}) {
      if (from == to) continue;
      AnnotationStroke s;
      s.points.assign(points.begin() + static_cast<std::ptrdiff_t>(from),
                      points.begin() + static_cast<std::ptrdiff_t>(to));
      plan.push_back(std::move(s));
    }
    return plans_.emplace(id, std::move(plan)).first->second;
  }

  AnnotationRule rule_;
  std::map<std::int64_t, std::vector<AnnotationStroke>> plans_;
};

// Runs one trial to its Confirm; false when `stop` was raised first (the trial stays active).
bool runAnnotationTrial(SessionStore& store, TrialBackend& backend, const AnnotationTrialRow& t,
                        Annotator& annotator, const std::atomic<bool>* stop) {
  const AnnotationScene scene =
      beginAnnotation(store, backend, t.id, annotator.kind(), annotator.source());
  const AnnotationTrialRow row = detail::annotationTrial(store, t.id);
  while (true) {
    if (stop && stop->load()) return false;
    const std::vector<AnnotationStroke> strokes = annotationStrokes(store, t.id);
    AnnotationView view;
    view.trial = &row;
    view.cloud = scene.cloud.get();
    view.labels = replayStrokes(scene.cloud->size(), strokes);
    view.strokes = strokes.size();
    const AnnotationAction a = annotator.next(view);
    if (a.confirm) {
      confirmAnnotation(store, t.id, view.labels);
      return true;
    }
    commitStroke(store, t.id, a.stroke);
  }
}

}  // namespace

AnnotationScene beginAnnotation(SessionStore& store, TrialBackend& backend, std::int64_t trial_id,
                                const std::string& subject_kind,
                                const std::string& subject_source) {
  const AnnotationTrialRow t = detail::annotationTrial(store, trial_id);
  if (t.status == AnnotationStatus::kDone) {
    throw Error("annotation trial " + std::to_string(trial_id) + " (" + t.participant + ", " +
                t.object + ", trial " + std::to_string(t.trial_index + 1) +
                ") is already confirmed");
  }
  if (!annotationScene(store, t.object_index, t.trial_index)) captureScene(store, backend, t);
  if (t.status == AnnotationStatus::kPending) {
    detail::markAnnotationStarted(store, trial_id, subject_kind, subject_source);
  }
  return sceneOf(store, t);
}

void commitStroke(SessionStore& store, std::int64_t trial_id, const AnnotationStroke& stroke) {
  const AnnotationTrialRow t = activeTrial(store, trial_id, "stroke");
  checkStroke(stroke, sceneOf(store, t).saliency.size());
  detail::insertAnnotationStroke(store, trial_id, stroke);
}

void confirmAnnotation(SessionStore& store, std::int64_t trial_id, const PointLabels& labels) {
  const AnnotationTrialRow t = activeTrial(store, trial_id, "confirm");
  const std::size_t points = sceneOf(store, t).saliency.size();
  if (labels.size() != points) {
    throw Error("confirm: " + std::to_string(labels.size()) + " labels for the scene's " +
                std::to_string(points) + " points");
  }
  // The labels are what the committed strokes leave: nothing painted goes unrecorded.
  if (labels != replayStrokes(points, annotationStrokes(store, trial_id))) {
    throw Error(
        "confirm: the labels differ from what the trial's committed strokes leave; "
        "commit every stroke before confirming");
  }
  detail::insertAnnotationLabels(store, trial_id, labels);
}

bool isAnnotationSpec(const std::string& spec) {
  return spec.rfind("scripted:annotate:", 0) == 0 || spec.rfind("annotate:", 0) == 0;
}

std::unique_ptr<Annotator> makeScriptedAnnotator(const std::string& spec) {
  if (!isAnnotationSpec(spec)) {
    throw Error("'" + spec +
                "' is not a scripted annotator; annotation trials take "
                "scripted:annotate:RULE (RULE curvature_decile or normal_edges)");
  }
  const std::string rule = spec.substr(spec.rfind(':') + 1);
  return std::make_unique<ScriptedAnnotator>(annotationRuleFromString(rule));
}

AnnotationRunSummary runAnnotations(
    SessionStore& store, TrialBackend& backend,
    const std::function<std::unique_ptr<Annotator>(const ParticipantRow&)>& annotator_for,
    const AnnotationRunOptions& options) {
  AnnotationRunSummary summary;
  std::map<std::int64_t, ParticipantRow> participants;
  for (const ParticipantRow& p : store.participants()) participants[p.id] = p;
  std::map<std::int64_t, std::unique_ptr<Annotator>> annotators;
  std::vector<AnnotationTrialRow> todo;
  for (const AnnotationTrialRow& t : annotationTrials(store)) {
    if (!options.participant.empty() && t.participant != options.participant) continue;
    ++summary.trials_total;
    if (t.status != AnnotationStatus::kDone) todo.push_back(t);
  }
  summary.trials_remaining = todo.size();
  for (const AnnotationTrialRow& t : todo) {
    auto& annotator = annotators[t.participant_id];
    if (!annotator) annotator = annotator_for(participants.at(t.participant_id));
    if (!runAnnotationTrial(store, backend, t, *annotator, options.stop)) {
      summary.stopped = true;
      return summary;
    }
    ++summary.trials_done;
    --summary.trials_remaining;
    if (options.progress) {
      options.progress(summary.trials_total - summary.trials_remaining, summary.trials_total, t);
    }
  }
  return summary;
}

}  // namespace palpate::study

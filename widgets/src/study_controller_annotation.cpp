// The annotation task from the GUI (study_controller.h; study/annotation_task.h): the scene is
// captured and its maps computed on the worker, the subject's strokes and Confirm are committed
// on the GUI thread as they happen.

#include "palpate/core/error.h"
#include "palpate/widgets/study_controller.h"

namespace palpate::widgets {

void StudyController::beginAnnotation(std::int64_t trial_id) {
  startJob(trial_id, [this, trial_id] {
    post([this] { emit progress(0.1, "Preparing the object to paint…"); });
    // A human paints in the GUI (the headless run records its scripted annotators).
    const study::AnnotationScene s =
        study::beginAnnotation(*store_, *backend_, trial_id, "human", "gui");
    AnnotationTrialScene scene;
    scene.trial_id = trial_id;
    for (const study::AnnotationTrialRow& t : study::annotationTrials(*store_)) {
      if (t.id == trial_id) scene.trial = t;
    }
    scene.cloud = s.cloud;
    scene.grid = s.grid;
    scene.strokes = study::annotationStrokes(*store_, trial_id);
    post([this, scene] {
      emit progress(1.0, "Ready for the subject to paint");
      emit annotationReady(scene);
    });
    return true;
  });
}

bool StudyController::commitAnnotationStroke(std::int64_t trial_id,
                                             const study::AnnotationStroke& stroke) {
  if (busy_) {
    emit failed(trial_id, "the study is busy; the stroke was not recorded");
    return false;
  }
  try {
    study::commitStroke(*store_, trial_id, stroke);
    return true;
  } catch (const Error& e) {
    emit failed(trial_id, QString::fromUtf8(e.what()));
    return false;
  }
}

bool StudyController::confirmAnnotation(std::int64_t trial_id, const PointLabels& labels) {
  if (busy_) {
    emit failed(trial_id, "the study is busy; the painting was not confirmed");
    return false;
  }
  try {
    study::confirmAnnotation(*store_, trial_id, labels);
    return true;
  } catch (const Error& e) {
    emit failed(trial_id, QString::fromUtf8(e.what()));
    return false;
  }
}

std::vector<study::AnnotationTrialRow> StudyController::annotationTrials() const {
  return study::annotationTrials(*store_);
}

}  // namespace palpate::widgets

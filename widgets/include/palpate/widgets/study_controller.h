#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <QObject>
#include <QString>

#include "palpate/core/saliency.h"
#include "palpate/core/types.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/operator_workflow.h"
#include "palpate/study/session_store.h"
#include "palpate/study/subject_record.h"
#include "palpate/study/trial_backend.h"
#include "palpate/widgets/camera_pose.h"
#include "palpate/widgets/point_layers.h"

class QThread;

namespace palpate::widgets {

struct SubjectEvent;

// What the 3D view shows of a trial once its pipeline has run (operator and subject modes):
// study::OperatorScene with the saliency map as point layers.
struct TrialScene {
  std::int64_t trial_id = 0;
  CloudPtr cloud;      // the capture (base frame)
  CloudGrid grid;      // its depth grid; empty when not organized (the view draws splats)
  PointLayers layers;  // regions, supervoxels, saliency of computeSaliency on the capture
  std::vector<TactilePose> tactile_poses;
  std::shared_ptr<const SaliencyMap> map;  // the layers' source (the inspector shows it)
  SaliencyParams params;                   // from the study's method block
  QString layers_note;    // why the layers are missing ("" when computed)
  GraspPool pool;
  std::vector<int> algorithm_ids;  // hidden from the subject
  int n_a = 0;
  std::vector<int> picks;  // the subject's committed picks (after a resume), in order
  study::SubjectHistory history;  // while picking: their undo / redo history, from the store
};

// What the 3D view shows of an annotation trial (study/annotation_task.h): its scene's points
// (never the algorithm's map) and the strokes committed so far (a resumed trial).
struct AnnotationTrialScene {
  std::int64_t trial_id = 0;
  study::AnnotationTrialRow trial;
  CloudPtr cloud;
  CloudGrid grid;
  std::vector<study::AnnotationStroke> strokes;
};

class SubjectSelection;
// Puts a resumed selection back into `selection` (begun, no picks yet): the picks and the
// undo / redo history the store's events leave (study::subjectHistory), so Undo and Redo work as
// before the restart. Each step goes through SubjectSelection, so it emits events: the caller
// must not commit them. When the history does not lead to `picks` (a store of an older version
// without redo flags or with events this build cannot replay), only the picks are restored and
// the history starts empty. Throws palpate::Error for a grasp id not in the selection's pool.
void restoreSelection(SubjectSelection& selection, const study::SubjectHistory& history,
                      const std::vector<int>& picks);

// A study backend opened for the GUI: makeTrialBackend(name of the study's backend); only when
// that throws (not registered in this build) the "fake" backend, with `note` saying so.
struct OpenedBackend {
  std::unique_ptr<study::TrialBackend> backend;
  std::string requested;  // what the study file asks for
  QString note;           // "" unless it fell back
  QString detail;         // the registry's message when it fell back
};
OpenedBackend openStudyBackend(const study::StudyDefinition& def, const std::string& name = "");

// Camera of the 3D view as a rigid pose for the store's view-change events: origin at the eye,
// z = away from the focal point (VTK's camera looks along -z), y = view up (orthogonalized).
Pose cameraToPose(const CameraPose& camera);

// The GUI's handle on one study: study::OperatorWorkflow (which decides) over the session store
// and the backend, run from Qt. Long work (the pipeline up to the subject, the execution of the
// conditions) runs in a worker thread with progress and cancel; the subject's actions are
// committed on the GUI thread as they happen (nothing else touches the engine then). Not
// re-entrant: one job at a time.
class StudyController : public QObject {
  Q_OBJECT
 public:
  // Takes an open (writable) store and a backend; begins a session (ProtocolEngine).
  StudyController(std::unique_ptr<study::SessionStore> store,
                  std::unique_ptr<study::TrialBackend> backend, QObject* parent = nullptr);
  ~StudyController() override;  // cancels and joins a running job

  study::SessionStore& store() { return *store_; }
  const study::StudyDefinition& definition() const { return workflow_->definition(); }
  study::OperatorWorkflow& workflow() { return *workflow_; }
  std::string backendName() const;
  std::vector<study::TrialRow> trials() const { return store_->trials(); }
  bool busy() const { return busy_; }

  // Worker jobs; each emits progress(), then finished() or failed(). Throws palpate::Error when
  // busy. runPipeline begins (or resumes) the trial for a human subject and advances it to the
  // subject step (capture, pool, selections), then computes the saliency layers of the capture
  // and emits sceneReady. execute advances a confirmed trial through execution and metrics,
  // emitting probed() after every grasp.
  void runPipeline(std::int64_t trial_id);
  void execute(std::int64_t trial_id);
  // Loads the scene of a trial at or after the subject step, with its saliency layers: a worker
  // job that emits sceneReady (the layers take a computeSaliency, too long for the GUI thread).
  void showTrial(std::int64_t trial_id);
  // The same, synchronous (tests and tools).
  TrialScene loadScene(std::int64_t trial_id);
  // Raises the stop flag: the engine stops at the next safe point (between steps and probes);
  // an interrupted execution is paused and resumes where it stood.
  void cancel();
  bool waitIdle(int timeout_ms);  // joins the worker (tests)

  // The subject's action, committed to the store now (select, deselect, undo, redo as the
  // re-applied select / deselect, view change with the camera pose, confirm). Emits failed()
  // with the store's message when it refuses (e.g. confirm with the wrong count).
  void commitSubjectEvent(std::int64_t trial_id, const SubjectEvent& event);
  // The operator took the view from the subject during the selection (left) or handed it back
  // (OperatorWorkflow::recordSubjectModeChange). False, with failed(), when the store refuses or
  // a job owns it.
  bool recordSubjectModeChange(std::int64_t trial_id, bool left, int picks);

  // The annotation task (study_controller_annotation.cpp). beginAnnotation is a worker job:
  // begins (for a human) or resumes the trial, capturing its scene and computing the scene's maps
  // when it is the first trial of its (object, trial), then emits annotationReady. The other two
  // commit on the GUI thread now; false, with failed(), when the store refuses or a job owns it.
  void beginAnnotation(std::int64_t trial_id);
  bool commitAnnotationStroke(std::int64_t trial_id, const study::AnnotationStroke& stroke);
  bool confirmAnnotation(std::int64_t trial_id, const PointLabels& labels);
  std::vector<study::AnnotationTrialRow> annotationTrials() const;

 signals:
  void progress(double fraction, const QString& text);
  void sceneReady(const palpate::widgets::TrialScene& scene);
  void annotationReady(const palpate::widgets::AnnotationTrialScene& scene);
  void probed(const palpate::study::ProbeResult& probe, int done, int total);
  void finished(qint64 trial_id, bool stopped);
  void failed(qint64 trial_id, const QString& message);

 private:
  class Observer;
  void startJob(std::int64_t trial_id, std::function<bool()> job);
  void post(std::function<void()> fn);
  TrialScene sceneOf(std::int64_t trial_id);

  std::unique_ptr<study::SessionStore> store_;
  std::unique_ptr<study::TrialBackend> backend_;
  std::unique_ptr<Observer> observer_;
  std::unique_ptr<study::OperatorWorkflow> workflow_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> busy_{false};
  QThread* thread_ = nullptr;
};

}  // namespace palpate::widgets

Q_DECLARE_METATYPE(palpate::widgets::TrialScene)
Q_DECLARE_METATYPE(palpate::widgets::AnnotationTrialScene)
Q_DECLARE_METATYPE(palpate::study::ProbeResult)

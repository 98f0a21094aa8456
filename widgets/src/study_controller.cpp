#include "palpate/widgets/study_controller.h"

#include <algorithm>

#include <QThread>
#include <QUndoStack>

#include "palpate/core/error.h"
#include "palpate/study/backend_registry.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/subject_selection.h"

namespace palpate::widgets {

OpenedBackend openStudyBackend(const study::StudyDefinition& def, const std::string& name) {
  OpenedBackend out;
  out.requested = name.empty() ? std::string(study::toString(def.backend)) : name;
  try {
    out.backend = study::makeTrialBackend(out.requested, def);
  } catch (const Error& e) {
    // Only while the requested backend is not registered in this build: once it is, this
    // branch is never taken.
    out.backend = study::makeTrialBackend("fake", def);
    out.note = QString(
                   "The study asks for the '%1' backend, which this build does not provide "
                   "yet: running on 'fake' (synthetic data, not the paper's method).")
                   .arg(QString::fromStdString(out.requested));
    out.detail = QString::fromUtf8(e.what());
  }
  return out;
}

Pose cameraToPose(const CameraPose& c) {
  Eigen::Vector3d back = c.position - c.focal_point;
  if (!(back.norm() > 0) || !back.allFinite()) {
    throw Error("camera pose: the eye and the focal point coincide or are not finite");
  }
  back.normalize();
  Eigen::Vector3d x = c.view_up.cross(back);
  if (!(x.norm() > 1e-9)) x = back.unitOrthogonal();
  x.normalize();
  Pose p = Pose::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = back.cross(x);
  p.linear().col(2) = back;
  p.translation() = c.position;
  return p;
}

// Sits between the engine and the real backend and tells the GUI what the engine is doing:
// steps of the pipeline and every probe (with its pressure images) as it completes.
class StudyController::Observer : public study::TrialBackend {
 public:
  Observer(study::TrialBackend& inner, StudyController& owner) : inner_(inner), owner_(owner) {}
  std::string name() const override { return inner_.name(); }
  nlohmann::json provenance() const override { return inner_.provenance(); }
  study::CaptureResult capture(const study::CaptureRequest& r) override {
    step(0.05, "Capturing and segmenting the object…");
    return inner_.capture(r);
  }
  GraspPool computePool(const study::CaptureResult& c, std::uint64_t seed) override {
    step(0.3, "Generating the grasp pool…");
    return inner_.computePool(c, seed);
  }
  study::AlgorithmSelection selectAlgorithm(const study::CaptureResult& c,
                                            const GraspPool& pool) override {
    step(0.55, "Saliency map, tactile poses and the algorithm's selection…");
    return inner_.selectAlgorithm(c, pool);
  }
  study::ProbeResult probe(const study::CaptureResult& c, const Grasp& g,
                           std::uint64_t seed) override {
    study::ProbeResult r = inner_.probe(c, g, seed);
    r.grasp_id = g.id;
    const int done = ++probes_done;
    const int total = probes_total;
    owner_.post([this, r, done, total] {
      emit owner_.probed(r, done, total);
      emit owner_.progress(
          total > 0 ? static_cast<double>(done) / total : 1.0,
          QString("Probed grasp %1 (%2 of %3)").arg(r.grasp_id).arg(done).arg(total));
    });
    return r;
  }
  std::vector<study::MatchMetrics> compare(
      const std::vector<Grasp>& reference, const std::vector<study::ProbeResult>& reference_probes,
      const std::vector<Grasp>& compared,
      const std::vector<study::ProbeResult>& compared_probes) override {
    return inner_.compare(reference, reference_probes, compared, compared_probes);
  }
  void step(double fraction, const QString& text) {
    owner_.post([this, fraction, text] { emit owner_.progress(fraction, text); });
  }

  std::atomic<int> probes_done{0};
  std::atomic<int> probes_total{0};

 private:
  study::TrialBackend& inner_;
  StudyController& owner_;
};

StudyController::StudyController(std::unique_ptr<study::SessionStore> store,
                                 std::unique_ptr<study::TrialBackend> backend, QObject* parent)
    : QObject(parent), store_(std::move(store)), backend_(std::move(backend)) {
  qRegisterMetaType<TrialScene>();
  qRegisterMetaType<AnnotationTrialScene>();
  qRegisterMetaType<study::ProbeResult>();
  PALPATE_CHECK(store_ && backend_, "StudyController needs a store and a backend");
  observer_ = std::make_unique<Observer>(*backend_, *this);
  workflow_ = std::make_unique<study::OperatorWorkflow>(*store_, *observer_,
                                                        study::EngineOptions{"palpate gui"});
}

StudyController::~StudyController() {
  cancel();
  waitIdle(-1);
  delete thread_;
}

std::string StudyController::backendName() const { return backend_->name(); }

void StudyController::post(std::function<void()> fn) {
  QMetaObject::invokeMethod(this, std::move(fn), Qt::QueuedConnection);
}

void StudyController::cancel() { stop_.store(true); }

bool StudyController::waitIdle(int timeout_ms) {
  if (!thread_) return true;
  const bool done = timeout_ms < 0 ? thread_->wait() : thread_->wait(timeout_ms);
  return done;
}

void StudyController::startJob(std::int64_t trial_id, std::function<bool()> job) {
  if (busy_) throw Error("the study is busy with another job; wait for it or cancel it");
  if (thread_) {  // the previous job's thread has ended; reap it
    thread_->wait();
    delete thread_;
    thread_ = nullptr;
  }
  busy_ = true;
  stop_ = false;
  thread_ = QThread::create([this, trial_id, job = std::move(job)] {
    bool stopped = false;
    QString error;
    try {
      stopped = !job();
    } catch (const std::exception& e) {
      error = QString::fromUtf8(e.what());
    }
    post([this, trial_id, stopped, error] {
      busy_ = false;
      if (error.isEmpty()) {
        emit finished(trial_id, stopped);
      } else {
        emit failed(trial_id, error);
      }
    });
  });
  thread_->start();
}

void StudyController::runPipeline(std::int64_t trial_id) {
  startJob(trial_id, [this, trial_id] {
    if (!workflow_->runToSubject(trial_id, &stop_)) return false;
    post([this] { emit progress(0.8, "Saliency layers of the capture for the operator…"); });
    TrialScene scene = sceneOf(trial_id);
    post([this, scene] {
      emit progress(1.0, QString("Ready for the subject: pick %1").arg(scene.n_a));
      emit sceneReady(scene);
    });
    return true;
  });
}

void StudyController::execute(std::int64_t trial_id) {
  const std::vector<int> remaining = workflow_->checkExecutable(trial_id);
  observer_->probes_done = 0;
  observer_->probes_total = static_cast<int>(remaining.size());
  startJob(trial_id, [this, trial_id] { return workflow_->execute(trial_id, &stop_); });
}

TrialScene StudyController::sceneOf(std::int64_t trial_id) {
  study::OperatorScene o = workflow_->scene(trial_id, /*with_layers=*/true);
  TrialScene s;
  s.trial_id = o.trial_id;
  s.cloud = std::move(o.cloud);
  s.grid = std::move(o.grid);
  s.pool = std::move(o.pool);
  s.algorithm_ids = std::move(o.algorithm_ids);
  s.n_a = o.n_a;
  s.picks = std::move(o.picks);
  s.history = std::move(o.history);
  s.params = o.params;
  s.tactile_poses = std::move(o.tactile_poses);
  s.layers_note = QString::fromStdString(o.layers_note);
  if (o.map) {
    s.layers.regions = o.map->regions.labels;
    s.layers.supervoxels = o.map->supervoxels.point_supervoxel;
    s.layers.saliency = o.map->saliency;
    s.map = std::move(o.map);
  }
  return s;
}

void StudyController::showTrial(std::int64_t trial_id) {
  startJob(trial_id, [this, trial_id] {
    post([this] { emit progress(0.1, "Loading the trial…"); });
    TrialScene scene = sceneOf(trial_id);
    post([this, scene] {
      emit progress(1.0, "Trial loaded");
      emit sceneReady(scene);
    });
    return true;
  });
}

TrialScene StudyController::loadScene(std::int64_t trial_id) {
  if (busy_) throw Error("the study is busy; wait for the running job or cancel it");
  return sceneOf(trial_id);
}

void StudyController::commitSubjectEvent(std::int64_t trial_id, const SubjectEvent& e) {
  if (busy_) {
    emit failed(trial_id, "the study is busy; the subject's action was not recorded");
    return;
  }
  try {
    study::SubjectAction a;
    a.kind = e.kind;
    a.grasp_id = e.grasp_id;
    a.picked = e.picked;
    if (e.kind == SubjectEventKind::kViewChange) a.camera = cameraToPose(e.camera);
    workflow_->apply(trial_id, a);
  } catch (const Error& err) {
    emit failed(trial_id, QString::fromUtf8(err.what()));
  }
}

bool StudyController::recordSubjectModeChange(std::int64_t trial_id, bool left, int picks) {
  if (busy_) {
    emit failed(trial_id, "the study is busy; leaving subject mode was not recorded");
    return false;
  }
  try {
    workflow_->recordSubjectModeChange(trial_id, left, picks);
    return true;
  } catch (const Error& err) {
    emit failed(trial_id, QString::fromUtf8(err.what()));
    return false;
  }
}

namespace {
// Whether applying `done` to an empty selection gives exactly `picks` (as a set).
bool leadsTo(const std::vector<study::PickChange>& done, std::vector<int> picks) {
  std::vector<int> state;
  for (const auto& c : done) {
    const auto it = std::find(state.begin(), state.end(), c.grasp_id);
    if (c.picked == (it != state.end())) return false;
    c.picked ? state.push_back(c.grasp_id) : static_cast<void>(state.erase(it));
  }
  std::sort(state.begin(), state.end());
  std::sort(picks.begin(), picks.end());
  return state == picks;
}
}  // namespace

void restoreSelection(SubjectSelection& selection, const study::SubjectHistory& history,
                      const std::vector<int>& picks) {
  GraspListModel* model = selection.model();
  auto rowOf = [model](int id) {
    const int row = model->rowOfId(id);
    if (row < 0) {
      throw Error("resuming the selection: grasp " + std::to_string(id) +
                  " of the stored picks is not in the trial's pool; the store and the pool "
                  "disagree (run `palpate study verify`)");
    }
    return row;
  };
  const int target = selection.target();
  bool ok = leadsTo(history.done, picks);
  // The done changes from an empty selection, then the undone ones applied and undone again:
  // the undo stack ends where the subject stood, with the same redo steps above it.
  for (std::size_t i = 0; ok && i < history.done.size(); ++i) {
    ok = selection.toggle(rowOf(history.done[i].grasp_id));
  }
  std::size_t redone = 0;
  for (; ok && redone < history.undone.size(); ++redone) {
    ok = selection.toggle(rowOf(history.undone[redone].grasp_id));
  }
  for (std::size_t i = 0; ok && i < redone; ++i) ok = selection.undo();
  if (ok) return;
  selection.begin(target);  // the picks alone
  for (int id : picks) selection.toggle(rowOf(id));
  selection.undoStack()->clear();
}

}  // namespace palpate::widgets

// The desktop tool's study mode (paper IV): opens a study's session store and backend, and wires
// the operator panel, the subject's view and the comparison to the StudyController.

#include <filesystem>
#include <iostream>

#include <QAction>
#include <QDockWidget>
#include <QMenu>
#include <QPushButton>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QUndoStack>

#include "gui_annotate.h"
#include "gui_main_window.h"
#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/comparison_panel.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/layer_panel.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/study_navigator.h"
#include "palpate/widgets/study_results.h"
#include "palpate/widgets/subject_selection.h"
#include "palpate/widgets/supervoxel_inspector.h"
#include "resources.h"

namespace palpate::app {

namespace fs = std::filesystem;

namespace {

// Not beside the study file: the bundled sample lives in the source tree.
std::string defaultStoreDir(const std::string& study_file) {
  const QString base = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  return (fs::path(base.toStdString()) / "studies" /
          (fs::path(study_file).stem().string() + ".study"))
      .string();
}
}  // namespace

void MainWindow::openStudy() {
  try {
    const std::string file = options_.study.empty() ? defaultStudyPath() : options_.study;
    const study::StudyDefinition def = study::loadStudyDefinition(file);
    const std::string dir = options_.store.empty() ? defaultStoreDir(file) : options_.store;
    if (!study::SessionStore::exists(dir)) {
      fs::create_directories(fs::path(dir).parent_path());
      study::SessionStore::create(dir, def);
    }
    auto store = std::make_unique<study::SessionStore>(dir);
    if (store->definitionHash() != study::definitionHash(def.source_text)) {
      throw Error("'" + file + "' has changed since the study store '" + dir +
                  "' was created from it; restore the file, or open it with another --store");
    }
    widgets::OpenedBackend backend = widgets::openStudyBackend(def, options_.backend);
    const QString backend_name = QString::fromStdString(backend.backend->name());
    study_ = new widgets::StudyController(std::move(store), std::move(backend.backend), this);
    operator_panel_ = new widgets::OperatorPanel(study_, this);
    operator_dock_ = operatorDock(this, "Study", operator_panel_, Qt::LeftDockWidgetArea);
    tabifyDockWidget(operator_dock_, layer_dock_);
    tabifyDockWidget(operator_dock_, inspector_dock_);
    tabifyDockWidget(operator_dock_, events_dock_);
    if (view_menu_) view_menu_->addAction(operator_dock_->toggleViewAction());
    resizeDocks({operator_dock_}, {430}, Qt::Horizontal);  // the navigator's columns legible
    QTimer::singleShot(0, operator_dock_, &QWidget::raise);  // once the tabs exist

    connect(operator_panel_, &widgets::OperatorPanel::trialChosen, this, [this](qint64 id) {
      if (study_->busy()) return;  // the worker owns the store
      const study::TrialRow t = study_->store().trial(id);
      if (t.step < study::TrialStep::kSubject) return;
      study_->showTrial(id);
    });
    connect(study_, &widgets::StudyController::sceneReady, this, &MainWindow::showTrialScene);
    connect(operator_panel_, &widgets::OperatorPanel::handToSubject, this,
            &MainWindow::handToSubject);
    connect(operator_panel_, &widgets::OperatorPanel::practiceRequested, this,
            &MainWindow::startPractice);
    connect(operator_panel_, &widgets::OperatorPanel::resultsChanged, this,
            &MainWindow::refreshResults);
    connect(study_, &widgets::StudyController::failed, this,
            [this](qint64, const QString& m) { statusBar()->showMessage(m, 8000); });

    QString status =
        QString("Study '%1' (%2) on the %3 backend")
            .arg(QString::fromStdString(def.title), QString::fromStdString(dir), backend_name);
    if (!backend.note.isEmpty()) {
      std::cerr << "palpate: " << backend.note.toStdString() << " (" << backend.detail.toStdString()
                << ")\n";
      status += ". " + backend.note;
      showMessage(backend.note, false);
    } else {
      showMessage({}, false);
    }
    statusBar()->showMessage(status);
    statusBar()->setToolTip(status);
    // Start on the first trial still to do; in a finished study on its last done trial (its
    // probes in the operator panel).
    std::int64_t start = 0, last_done = 0;
    for (const auto& t : study_->trials()) {
      if (t.status == study::TrialStatus::kDone) last_done = t.id;
      if (t.status != study::TrialStatus::kDone && t.status != study::TrialStatus::kSkipped) {
        start = t.id;
        break;
      }
    }
    annotation_->attachStudy(study_);  // its dock when the study has annotation trials
    if (QDockWidget* a = annotation_->operatorDock()) {
      tabifyDockWidget(operator_dock_, a);
      if (view_menu_) view_menu_->addAction(a->toggleViewAction());
      // An annotation-only study starts on its annotation trials.
      if (study_->trials().empty()) QTimer::singleShot(0, a, &QWidget::raise);
    }
    if (start || last_done) operator_panel_->selectTrial(start ? start : last_done);
    refreshResults();
    if (options_.auto_run && !start && annotation_->operatorDock()) {
      // An annotation-only study: its first trial not yet confirmed goes to the subject.
      auto_running_ = true;
      auto done = [this] {
        if (!auto_running_) return;
        auto_running_ = false;
        emit autoRunDone();
      };
      connect(study_, &widgets::StudyController::finished, this, done);
      connect(study_, &widgets::StudyController::failed, this, done);
      annotation_->handToSubject();
    }
    if (options_.auto_run && start) {  // a trial still to do
      auto_running_ = true;
      const bool subject = options_.mode == "subject";
      auto done = [this, subject] {
        if (!auto_running_) return;
        auto_running_ = false;
        if (subject && scene_trial_) handToSubject(scene_trial_);
        emit autoRunDone();
      };
      connect(study_, &widgets::StudyController::finished, this, done);
      connect(study_, &widgets::StudyController::failed, this, done);
      const study::TrialRow t = study_->store().trial(operator_panel_->currentTrial());
      if (t.step == study::TrialStep::kSubject) {
        // Already waiting for the subject (a previous run): show it as it stands.
        if (!study_->busy()) study_->showTrial(t.id);
      } else {
        operator_panel_->runButton()->click();  // as the operator would
      }
    }
    if (!view_->glAvailable()) {
      showMessage("3D view unavailable: " + view_->unavailableReason(), true);
    }
  } catch (const std::exception& e) {
    showMessage(QString("Cannot open the study: %1").arg(e.what()), true);
  }
}

void MainWindow::showTrialScene(const widgets::TrialScene& scene) {
  annotation_->end();
  try {
    scene_trial_ = scene.trial_id;
    practice_ = false;
    view_->setCloud(scene.cloud, scene.layers, scene.grid);
    widgets::ColorLayer layer = widgets::ColorLayer::kRgb;
    if (!options_.color_layer.empty()) layer = widgets::colorLayerFromString(options_.color_layer);
    view_->setColorLayer(view_->hasLayer(layer) ? layer : widgets::ColorLayer::kRgb);
    view_->setTactilePoses(scene.tactile_poses);
    model_->setGrasps(scene.pool.grasps);
    model_->setAlgorithmPickIds(scene.algorithm_ids);
    view_->resetView();  // frame the object and its pool
    inspector_->adoptMap(scene.cloud, scene.map, scene.params);
    const study::TrialRow t = study_->store().trial(scene.trial_id);
    if (t.step == study::TrialStep::kSubject && scene.n_a > 0) {
      selection_->begin(scene.n_a);
      selection_trial_ = scene.trial_id;
      // The picks already committed (a resumed trial) and their undo / redo history go back into
      // the model and the undo stack, not to the store.
      restoring_ = true;
      try {
        widgets::restoreSelection(*selection_, scene.history, scene.picks);
      } catch (...) {
        restoring_ = false;
        throw;
      }
      restoring_ = false;
      view_->setPickingEnabled(true);
    } else {
      selection_trial_ = 0;
      for (int id : scene.picks) model_->setSubjectPicked(model_->rowOfId(id), true);
      view_->setPickingEnabled(false);
    }
    QString text = QString("%1 trial %2: %3 grasps in the pool, n_a = %4")
                       .arg(QString::fromStdString(t.object))
                       .arg(t.trial_index + 1)
                       .arg(scene.pool.grasps.size())
                       .arg(scene.n_a);
    if (!scene.layers_note.isEmpty()) text += ". " + scene.layers_note;
    statusBar()->showMessage(text, 8000);
    layer_panel_->refresh();
    setSubjectMode(subject_mode_);  // re-applies what the subject may see
    if (hand_when_loaded_ == scene.trial_id) {
      hand_when_loaded_ = 0;
      handToSubject(scene.trial_id);
    }
  } catch (const std::exception& e) {
    showMessage(e.what(), true);
  }
}

void MainWindow::handToSubject(qint64 trial_id) {
  if (!study_) return;
  if (scene_trial_ != trial_id || practice_) {
    // Load it first; showTrialScene hands it over when it arrives.
    hand_when_loaded_ = trial_id;
    try {
      study_->showTrial(trial_id);
    } catch (const Error& e) {
      hand_when_loaded_ = 0;
      showMessage(e.what(), true);
    }
    return;
  }
  showMessage({}, false);
  returnToSubject(trial_id);
}

void MainWindow::onSubjectEvent(const widgets::SubjectEvent& e) {
  if (practice_ && e.kind == widgets::SubjectEventKind::kConfirm) {
    showMessage("Practice done. Please hand the screen back to the operator.", false);
    return;
  }
  if (!study_ || restoring_ || scene_trial_ == 0) return;
  study_->commitSubjectEvent(scene_trial_, e);
  if (e.kind == widgets::SubjectEventKind::kConfirm) {
    showMessage("Thank you: your choice is recorded. Please hand the screen back to the operator.",
                false);
    operator_panel_->refresh();
    layer_panel_->refresh();
    hideUnfinishedPicks();  // finished: nothing is hidden from the operator any more
  }
}

void MainWindow::refreshResults() {
  if (!study_ || study_->busy()) return;
  try {
    study::AnalysisOptions ao;
    ao.include_pilot = true;     // the operator sees rehearsal data too; reports filter it
    ao.include_scripted = true;  // and headless (scripted) runs
    const widgets::StudyResults r = widgets::loadStudyResults(study_->store(), "algorithm", ao);
    comparison_->setTable1(r.table1);
    comparison_->setFig7(r.fig7);
    // Opened once, when the first results arrive; after that the operator decides (View menu).
    if (r.records > 0 && !results_shown_) {
      results_shown_ = true;
      if (subject_mode_) {
        operator_docks_[comparison_dock_] = true;
      } else {
        comparison_dock_->setVisible(true);
        // The 3D view keeps most of the height; the operator drags the divider for more.
        resizeDocks({comparison_dock_}, {250}, Qt::Vertical);
      }
    }
  } catch (const Error& e) {
    statusBar()->showMessage(QString("Results: %1").arg(e.what()), 8000);
  }
}

}  // namespace palpate::app

// The desktop tool's two modes and the passage between them (paper IV; docs/operator_view.md
// "Leaving subject mode"): the subject sees the object, the pool and their task panel only; the
// operator's docks come back as they were. Taking the view back while the subject is still
// picking is a protocol deviation: the operator confirms it, the store records it (and its end),
// the subject's unfinished picks are hidden from the operator, and handing the view back returns
// the subject to exactly where they were (picks, undo history, camera).

#include <QAction>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDateTime>
#include <QDockWidget>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QTimer>

#include "gui_annotate.h"
#include "gui_main_window.h"
#include "palpate/core/error.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/layer_panel.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"

namespace palpate::app {

using widgets::ColorLayer;
using widgets::Overlay;

bool MainWindow::selectionRunning() const {
  return study_ && !practice_ && selection_trial_ != 0 && selection_trial_ == scene_trial_ &&
         selection_->target() > 0 && !selection_->confirmed();
}

std::vector<QDockWidget*> MainWindow::operatorDocks() const {
  std::vector<QDockWidget*> out = {layer_dock_, events_dock_, comparison_dock_, inspector_dock_};
  if (operator_dock_) out.push_back(operator_dock_);
  if (annotation_ && annotation_->operatorDock()) out.push_back(annotation_->operatorDock());
  return out;
}

bool MainWindow::setSubjectMode(bool subject) {
  const bool leaving = subject_mode_ && !subject;
  if (leaving && selectionRunning()) {
    if (!confirmLeavingSubject()) return false;
    interrupted_trial_ = scene_trial_;
    interrupted_camera_ = view_->cameraPose();
    recordModeChange(/*left=*/true);
  }
  if (!subject_mode_ && subject) {
    operator_docks_.clear();
    for (QDockWidget* d : operatorDocks()) operator_docks_[d] = d->toggleViewAction()->isChecked();
  }
  subject_mode_ = subject;
  applyMode(subject);
  if (leaving) {
    for (const auto& [d, open] : operator_docks_) d->setVisible(open);
    subject_panel_->setNotice({});  // nothing of the subject's stays up for the operator
  }
  if (operator_panel_) {
    operator_panel_->setSubjectActive(subject);
    if (!subject) operator_panel_->refresh();
    // Back from a practice trial: the operator's trial comes back into the view.
    if (!subject && practice_ && study_ && !study_->busy() && operator_panel_->currentTrial()) {
      practice_ = false;
      try {
        if (study_->store().trial(operator_panel_->currentTrial()).step >=
            study::TrialStep::kSubject) {
          study_->showTrial(operator_panel_->currentTrial());
        }
      } catch (const Error& e) {
        showMessage(e.what(), true);
      }
    }
  }
  layer_panel_->refresh();
  hideUnfinishedPicks();
  return true;
}

void MainWindow::applyMode(bool subject) {
  // The subject sees the object and the pool only (paper IV): no algorithm picks, no layers.
  if (subject) {
    for (QDockWidget* d : operatorDocks()) d->setVisible(false);
    message_->setVisible(false);  // their notices go to the task panel (the view keeps its size)
  }
  // The grasp task's panel, or the annotation task's while the view holds a painting.
  subject_dock_->setVisible(!annotation_->painting());
  if (!annotation_->painting()) subject_dock_->raise();
  annotation_->applyMode(subject);
  menuBar()->setVisible(!subject);
  statusBar()->setVisible(!subject);  // it names the study, the backend and n_a's source
  view_->setOverlayVisible(Overlay::kAlgorithmPicks, !subject);
  view_->setOverlayVisible(Overlay::kTactilePoses, !subject);
  view_->setOverlayVisible(Overlay::kColorBar, !subject);
  if (subject && view_->colorLayer() != ColorLayer::kRgb) view_->setColorLayer(ColorLayer::kRgb);
  setWindowTitle(!subject                  ? "Palpate: operator"
                 : annotation_->painting() ? "Palpate: paint"
                                           : "Palpate: choose grasps");
}

void MainWindow::hideUnfinishedPicks() {
  // In operator mode an unfinished selection of a study trial is the subject's alone: no green
  // picks, no pick list, no event log until they confirm.
  const bool hide = !subject_mode_ && selectionRunning();
  QCheckBox* box = layer_panel_->overlayBox(Overlay::kSubjectPicks);
  view_->setOverlayVisible(Overlay::kSubjectPicks, subject_mode_ || (!hide && box->isChecked()));
  box->setEnabled(box->isEnabled() && !hide);
  if (!subject_mode_) subject_dock_->setVisible(!hide && !annotation_->painting());
  events_->setVisible(!hide);
  events_hidden_->setVisible(hide);
}

bool MainWindow::confirmLeavingSubject() {
  const QString question =
      QString(
          "The subject is still choosing (%1 of %2 picked).\n\nTaking the view back now is a "
          "protocol deviation: it is recorded in the study store with the time and flagged in "
          "the report and the exports. The subject's picks are kept and hidden from you; hand "
          "the view back (Hand to the subject, Ctrl+Shift+S) and they continue where they "
          "stopped.\n\nTake the view back?")
          .arg(selection_->pickedCount())
          .arg(selection_->target());
  if (ask_leave_) return ask_leave_(question);
  return QMessageBox::question(this, "Take the view back from the subject?", question,
                               QMessageBox::Yes | QMessageBox::No,
                               QMessageBox::No) == QMessageBox::Yes;
}

void MainWindow::recordModeChange(bool left) {
  if (!study_ || !selection_trial_) return;
  const int picks = selection_->pickedCount();
  if (!study_->recordSubjectModeChange(selection_trial_, left, picks)) return;
  events_->addItem(QDateTime::currentDateTimeUtc().toString("HH:mm:ss.zzz") + "  " +
                   (left ? "subject mode left during the selection" : "view handed back") +
                   QString("  [%1 picked]").arg(picks));
}

void MainWindow::returnToSubject(qint64 trial_id) {
  if (!setSubjectMode(true)) return;
  // A deviation still open in the store (this run's, or one before a restart) ends here.
  try {
    const auto d = study_->workflow().deviations(trial_id);
    if (!d.empty() && d.back().returned_at.empty()) recordModeChange(/*left=*/false);
  } catch (const Error& e) {
    showMessage(e.what(), true);
  }
  if (interrupted_trial_ == trial_id) {
    // The subject's own camera, once the operator's docks have gone and the view has its size.
    interrupted_trial_ = 0;
    const widgets::CameraPose camera = interrupted_camera_;
    QTimer::singleShot(0, view_, [this, camera] { view_->setCameraPose(camera); });
  } else {
    // The view grows when the operator's docks go: frame the object again once laid out.
    QTimer::singleShot(0, view_, &widgets::CloudView::resetView);
  }
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (subject_mode_ && selectionRunning()) {
    if (!confirmLeavingSubject()) {
      event->ignore();
      return;
    }
    recordModeChange(/*left=*/true);
  }
  QMainWindow::closeEvent(event);
}

}  // namespace palpate::app

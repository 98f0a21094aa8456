// The annotation task's trials in study mode (gui_annotate.h): the operator's list, handing a
// trial to the subject (begun or resumed on the worker), the practice trial.

#include <filesystem>

#include <QDockWidget>
#include <QHeaderView>
#include <QLabel>
#include <QMainWindow>
#include <QPushButton>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>

#include "gui_annotate.h"
#include "gui_main_window.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"
#include "palpate/widgets/annotation_panel.h"
#include "palpate/widgets/annotation_tool.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/study_controller.h"
#include "resources.h"

namespace palpate::app {

namespace {
const char* kPracticeObject = "objects/ycb/053_mini_soccer_ball.ply";
enum Column { kParticipant, kObject, kTrial, kStatus, kColumns };
}  // namespace

void AnnotationSession::attachStudy(widgets::StudyController* study) {
  study_ = study;
  if (!study::hasAnnotationTables(study_->store())) return;
  operator_dock_ =
      app::operatorDock(window_, "Annotation", buildOperatorPanel(), Qt::LeftDockWidgetArea);
  operator_dock_->setVisible(true);  // added to a window already shown: open it explicitly
  connect(study_, &widgets::StudyController::annotationReady, this, &AnnotationSession::showScene);
  connect(study_, &widgets::StudyController::finished, this, [this] { refreshTrials(); });
  connect(study_, &widgets::StudyController::failed, this, [this](qint64, const QString& m) {
    emit message(m, true);
    refreshTrials();
  });
  refreshTrials();
}

QWidget* AnnotationSession::buildOperatorPanel() {
  auto* box = new QWidget(window_);
  box->setObjectName("annotationOperator");
  auto* layout = new QVBoxLayout(box);
  auto* note = new QLabel(
      "Annotation trials: the subject paints where touching would tell them the most. Each "
      "stroke is recorded as it ends; a trial handed over again continues its painting.",
      box);
  note->setWordWrap(true);
  list_ = new QTableWidget(0, kColumns, box);
  list_->setObjectName("annotationTrials");
  list_->setHorizontalHeaderLabels({"Participant", "Object", "Trial", "Status"});
  list_->setSelectionBehavior(QAbstractItemView::SelectRows);
  list_->setSelectionMode(QAbstractItemView::SingleSelection);
  list_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  list_->verticalHeader()->setVisible(false);
  list_->horizontalHeader()->setStretchLastSection(true);
  hand_ = new QPushButton("Hand to the subject", box);
  hand_->setObjectName("annotationHand");
  practice_button_ = new QPushButton("Practice painting (nothing recorded)", box);
  practice_button_->setObjectName("annotationPractice");
  layout->addWidget(note);
  layout->addWidget(list_, 1);
  layout->addWidget(hand_);
  layout->addWidget(practice_button_);
  connect(hand_, &QPushButton::clicked, this, [this] {
    const QList<QTableWidgetItem*> sel = list_->selectedItems();
    handToSubject(sel.isEmpty() ? 0 : sel.front()->data(Qt::UserRole).toLongLong());
  });
  connect(practice_button_, &QPushButton::clicked, this, &AnnotationSession::startPractice);
  return box;
}

void AnnotationSession::refreshTrials() {
  if (!list_ || !study_ || study_->busy()) return;
  std::vector<study::AnnotationTrialRow> rows;
  try {
    rows = study_->annotationTrials();
  } catch (const Error& e) {
    emit message(e.what(), true);
    return;
  }
  const qint64 selected = list_->selectedItems().isEmpty()
                              ? 0
                              : list_->selectedItems().front()->data(Qt::UserRole).toLongLong();
  list_->setRowCount(static_cast<int>(rows.size()));
  int next = -1;
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    const study::AnnotationTrialRow& t = rows[static_cast<std::size_t>(r)];
    const QString who = QString::fromStdString(t.participant) + (t.pilot ? " (pilot)" : "");
    const QString texts[kColumns] = {who, QString::fromStdString(t.object),
                                     QString::number(t.trial_index + 1), study::toString(t.status)};
    for (int c = 0; c < kColumns; ++c) {
      auto* item = new QTableWidgetItem(texts[c]);
      item->setData(Qt::UserRole, static_cast<qlonglong>(t.id));
      list_->setItem(r, c, item);
    }
    if (next < 0 && t.status != study::AnnotationStatus::kDone) next = r;
    if (t.id == selected) next = r;
  }
  if (next >= 0) list_->selectRow(next);
  hand_->setEnabled(next >= 0 && !study_->busy());
}

void AnnotationSession::handToSubject(std::int64_t trial_id) {
  if (!study_) return;
  try {
    if (trial_id == 0) {
      for (const study::AnnotationTrialRow& t : study_->annotationTrials()) {
        if (t.status != study::AnnotationStatus::kDone) {
          trial_id = t.id;
          break;
        }
      }
    }
    if (trial_id == 0) {
      emit message("Every annotation trial is confirmed.", false);
      return;
    }
    hand_->setEnabled(false);
    study_->beginAnnotation(trial_id);  // annotationReady brings the scene
  } catch (const Error& e) {
    emit message(e.what(), true);
  }
}

void AnnotationSession::showScene(const widgets::AnnotationTrialScene& scene) {
  try {
    trial_ = scene.trial_id;
    practice_ = false;
    out_.clear();
    takeView(scene.cloud, scene.grid);
    tool_->begin(scene.strokes);  // a resumed trial's painting, undo and redo as they were
    if (!scene.strokes.empty()) {
      panel_->setNotice("Your painting so far is back; continue where you stopped.");
    }
    emit subjectModeRequested(true);
    // The view grows when the operator's docks go: frame the object once laid out.
    QTimer::singleShot(0, view_, &widgets::CloudView::resetView);
  } catch (const std::exception& e) {
    emit message(e.what(), true);
  }
  refreshTrials();
}

void AnnotationSession::startPractice() {
  try {
    const LoadedCloud loaded =
        loadCloud((std::filesystem::path(samplesDir()) / kPracticeObject).string());
    trial_ = 0;
    practice_ = true;
    out_.clear();
    takeView(loaded.cloud, loaded.grid);
    tool_->begin();
    panel_->setNotice("Practice: paint, erase, undo, then confirm. Nothing is recorded.");
    emit subjectModeRequested(true);
    QTimer::singleShot(0, view_, &widgets::CloudView::resetView);
  } catch (const Error& e) {
    emit message(e.what(), true);
  }
}

}  // namespace palpate::app

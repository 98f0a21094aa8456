// The desktop tool's window over a real study store on the fake backend: it fits a 1280 x 800
// laptop with results and the supervoxel inspector open; taking the view back from the subject
// during a selection is refused without the operator's confirmation, recorded when confirmed,
// hides the unfinished picks, returns the subject to their exact state and is flagged in the
// export; a selection resumed after a restart has its undo / redo history back.

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QDockWidget>
#include <QLabel>
#include <QLayout>
#include <QListWidget>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTest>
#include <QUndoStack>
#include <gtest/gtest.h>

#include "gui_main_window.h"
#include "palpate/study/export.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/subject_record.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/comparison_panel.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/layer_panel.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"
#include "study_test_util.h"
#include "widget_test_util.h"

namespace palpate::app {
namespace {

using palpate::testing::TempDir;
using widgets::StudyController;
using widgets::SubjectSelection;

constexpr int kJobMs = 120000;  // generous: the machine is shared

bool waitJob(StudyController& c, const std::function<void()>& start) {
  QSignalSpy done(&c, &StudyController::finished);
  QSignalSpy failed(&c, &StudyController::failed);
  start();
  const bool ended = QTest::qWaitFor([&] { return !done.isEmpty() || !failed.isEmpty(); }, kJobMs);
  return ended && failed.isEmpty();
}

// A study in `dir` whose first trial is at the subject step (done = false) or finished.
void prepareStudy(const TempDir& dir, bool done) {
  auto c = palpate::testing::makeStudy(dir);
  const std::int64_t trial = c->trials().at(0).id;
  ASSERT_TRUE(waitJob(*c, [&] { c->runPipeline(trial); }));
  if (!done) return;
  const widgets::TrialScene scene = c->loadScene(trial);
  widgets::GraspListModel model;
  SubjectSelection selection(&model);
  model.setGrasps(scene.pool.grasps);
  selection.begin(scene.n_a);
  QObject::connect(&selection, &SubjectSelection::event, c.get(),
                   [&](const widgets::SubjectEvent& e) { c->commitSubjectEvent(trial, e); });
  for (int row = 0; row < scene.n_a; ++row) ASSERT_TRUE(selection.toggle(row));
  ASSERT_TRUE(selection.confirm());
  ASSERT_TRUE(waitJob(*c, [&] { c->execute(trial); }));
}

GuiOptions studyOptions(const TempDir& dir) {
  GuiOptions o;
  o.study = dir / "study.yaml";
  o.store = dir / "store";
  o.backend = "fake";
  o.auto_run = true;  // shows the trial waiting for the subject
  return o;
}

// Opens the window at 1280 x 800 and waits for the first open trial's scene.
void openWindow(MainWindow& w) {
  w.resize(1280, 800);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  QSignalSpy ran(&w, &MainWindow::autoRunDone);
  w.start();
  if (w.autoRunning()) {
    ASSERT_TRUE(ran.wait(kJobMs) || !ran.isEmpty());
  }
  QTest::qWait(50);
}

void handToSubject(MainWindow& w) {
  QSignalSpy ready(w.study(), &StudyController::sceneReady);
  w.operatorPanel()->handButton()->click();
  if (!w.subjectMode()) {
    ASSERT_TRUE(ready.wait(kJobMs));
  }
  QTest::qWait(50);  // the camera is set once laid out
  ASSERT_TRUE(w.subjectMode());
}

// The store's protocol-deviation events of one kind ("subject_mode_left" | "..._returned").
std::vector<std::string> eventKinds(study::SessionStore& store, const std::string& deviation) {
  std::vector<std::string> out;
  for (const char* kind : {"pause", "resume"}) {
    for (const auto& e : store.events(kind)) {
      if (e.payload.value("deviation", "") == deviation) out.push_back(e.kind);
    }
  }
  return out;
}

TEST(MainWindow, FitsA1280x800ScreenWithResultsAndTheInspectorOpen) {
  study::registerSimulationBackends();
  TempDir dir;
  prepareStudy(dir, /*done=*/true);
  if (::testing::Test::HasFatalFailure()) return;
  MainWindow w(studyOptions(dir));
  openWindow(w);
  ASSERT_TRUE(w.comparisonDock()->isVisible()) << "the results open the comparison";
  w.inspectorDock()->toggleViewAction()->trigger();
  ASSERT_TRUE(w.inspectorDock()->toggleViewAction()->isChecked());
  QApplication::processEvents();
  const QSize min = w.minimumSizeHint().expandedTo(w.layout()->minimumSize());
  EXPECT_LE(min.width(), 1280);
  EXPECT_LE(min.height(), 800);
  EXPECT_EQ(w.size(), QSize(1280, 800)) << "the window grew past the screen";
  // Table I lists every condition with the CLI report's label.
  const QTableWidget* t = w.comparison()->table();
  QStringList rows;
  for (int r = 0; r < t->rowCount(); ++r) rows << t->verticalHeaderItem(r)->text();
  EXPECT_TRUE(rows.contains("Position error (m), Ours, trial 1")) << rows.join("; ").toStdString();
  EXPECT_TRUE(rows.contains("Position error (m), Random from pool, trial 1"))
      << rows.join("; ").toStdString();
  // Every dock of the operator's closes (and reopens from the View menu).
  for (QDockWidget* d : w.findChildren<QDockWidget*>()) {
    if (d->objectName().startsWith("Your task")) continue;  // the subject's (grasps, paint)
    EXPECT_TRUE(d->features() & QDockWidget::DockWidgetClosable) << d->objectName().toStdString();
  }
  w.comparisonDock()->toggleViewAction()->trigger();
  EXPECT_FALSE(w.comparisonDock()->isVisible());
}

TEST(MainWindow, LeavingSubjectModeDuringASelectionIsConfirmedRecordedAndFlagged) {
  PALPATE_REQUIRE_DISPLAY();
  study::registerSimulationBackends();
  TempDir dir;
  prepareStudy(dir, /*done=*/false);
  if (::testing::Test::HasFatalFailure()) return;
  MainWindow w(studyOptions(dir));
  openWindow(w);
  handToSubject(w);
  if (::testing::Test::HasFatalFailure()) return;
  SubjectSelection* s = w.selection();
  ASSERT_GE(s->target(), 3);
  const QSize view_size = w.view()->size();
  for (int row : {0, 1, 2}) ASSERT_TRUE(s->toggle(row));
  ASSERT_TRUE(s->undo());  // row 2 unpicked: one step to redo
  EXPECT_EQ(w.view()->size(), view_size) << "the view moved while the subject picked";
  const std::vector<int> picks = s->model()->subjectPickIds();
  widgets::CameraPose subject_camera = w.view()->cameraPose();
  subject_camera.position += Eigen::Vector3d(0.05, -0.02, 0.03);
  w.view()->setCameraPose(subject_camera);
  subject_camera = w.view()->cameraPose();

  // Declined: still the subject's, nothing recorded.
  QStringList asked;
  w.setLeaveConfirmation([&](const QString& q) {
    asked << q;
    return false;
  });
  EXPECT_FALSE(w.setSubjectMode(false));
  EXPECT_TRUE(w.subjectMode());
  ASSERT_EQ(asked.size(), 1);
  EXPECT_TRUE(asked[0].contains(QString("2 of %1 picked").arg(s->target())))
      << asked[0].toStdString();
  EXPECT_TRUE(eventKinds(w.study()->store(), "subject_mode_left").empty());
  EXPECT_FALSE(w.view()->overlayVisible(widgets::Overlay::kAlgorithmPicks));

  // Confirmed: recorded; the operator sees neither the picks nor the pick list nor the events.
  w.setLeaveConfirmation([](const QString&) { return true; });
  EXPECT_TRUE(w.setSubjectMode(false));
  EXPECT_FALSE(w.subjectMode());
  EXPECT_EQ(eventKinds(w.study()->store(), "subject_mode_left").size(), 1u);
  EXPECT_FALSE(w.view()->overlayVisible(widgets::Overlay::kSubjectPicks));
  EXPECT_FALSE(w.subjectPanel()->isVisible());
  EXPECT_FALSE(w.eventLog()->isVisible());
  EXPECT_TRUE(w.view()->overlayVisible(widgets::Overlay::kAlgorithmPicks));
  w.view()->resetView();  // the operator looks around

  // Handed back: exactly where the subject was.
  handToSubject(w);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_EQ(s->model()->subjectPickIds(), picks);
  EXPECT_TRUE(s->undoStack()->canRedo());
  EXPECT_TRUE(s->undoStack()->canUndo());
  EXPECT_TRUE(w.view()->cameraPose().approx(subject_camera));
  EXPECT_TRUE(w.view()->overlayVisible(widgets::Overlay::kSubjectPicks));
  EXPECT_EQ(w.view()->size(), view_size);
  EXPECT_EQ(eventKinds(w.study()->store(), "subject_mode_returned").size(), 1u);

  // Flagged in the export, with both times.
  const std::int64_t trial = w.study()->trials().at(0).id;
  const auto deviations = study::protocolDeviations(w.study()->store(), trial);
  ASSERT_EQ(deviations.size(), 1u);
  EXPECT_EQ(deviations[0].picks_at_leave, 2);
  study::exportStudy(w.study()->store(), dir / "export");
  const study::CsvTable trials = study::readCsv(dir / "export/trials.csv");
  const std::string flag = trials.rows.at(0)[trials.column("protocol_deviation")];
  EXPECT_NE(flag.find(deviations[0].left_at), std::string::npos) << flag;
  EXPECT_NE(flag.find(deviations[0].returned_at), std::string::npos) << flag;
  // A second participant's trial (none here) or a clean trial has no flag: the first row only.
  EXPECT_FALSE(deviations[0].returned_at.empty());
}

TEST(MainWindow, ASelectionResumedAfterARestartUndoesAndRedoesAsBefore) {
  study::registerSimulationBackends();
  TempDir dir;
  prepareStudy(dir, /*done=*/false);
  if (::testing::Test::HasFatalFailure()) return;
  std::vector<int> ids;
  {
    MainWindow w(studyOptions(dir));
    openWindow(w);
    handToSubject(w);
    if (::testing::Test::HasFatalFailure()) return;
    SubjectSelection* s = w.selection();
    for (int row : {0, 1, 2}) ASSERT_TRUE(s->toggle(row));
    ASSERT_TRUE(s->undo());  // the third unpicked
    for (int row : {0, 1, 2}) ids.push_back(s->model()->grasps()[row].id);
  }  // the process goes away (every action is committed already)
  MainWindow w(studyOptions(dir));
  openWindow(w);
  handToSubject(w);
  if (::testing::Test::HasFatalFailure()) return;
  SubjectSelection* s = w.selection();
  EXPECT_EQ(s->model()->subjectPickIds(), (std::vector<int>{ids[0], ids[1]}));
  ASSERT_TRUE(s->undoStack()->canRedo()) << "the redo step did not survive the restart";
  ASSERT_TRUE(s->redo());
  EXPECT_EQ(s->model()->subjectPickIds(), ids);
  ASSERT_TRUE(s->undo());
  ASSERT_TRUE(s->undo());
  ASSERT_TRUE(s->undo());
  EXPECT_TRUE(s->model()->subjectPickIds().empty());
  EXPECT_FALSE(s->undoStack()->canUndo());
  // And the store agrees with every step of it.
  const study::SubjectHistory h =
      study::subjectHistory(w.study()->store(), w.study()->trials().at(0).id);
  EXPECT_TRUE(h.picks.empty());
  EXPECT_EQ(h.undone.size(), 3u);
}

}  // namespace
}  // namespace palpate::app

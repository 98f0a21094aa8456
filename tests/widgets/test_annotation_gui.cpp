// The annotation task in the desktop tool (docs/subject_view.md "Painting"): synthesised mouse
// drags over the view paint a real capture (a RealSense crop) in file mode, whose Confirm writes
// the labels PLY; in a study on the simulated camera every stroke is in the store as it ends, a
// window destroyed without Confirm (the kill) and opened again gives the subject the same painting
// with its undo and redo, and Confirm stores the labels; painting the front of a sphere labels no
// point of its back. Needs an X display (Xvfb).

#include <csignal>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QMouseEvent>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QTableWidget>
#include <QTest>

#include "../study/process_util.h"
#include "gui_annotate.h"
#include "gui_main_window.h"
#include "palpate/core/annotation_files.h"
#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/study_definition.h"
#include "palpate/widgets/annotation_panel.h"
#include "palpate/widgets/annotation_tool.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/study_controller.h"
#include "temp_dir.h"
#include "widget_test_util.h"

namespace palpate::app {
namespace {

using palpate::testing::TempDir;
using widgets::AnnotationTool;

constexpr int kJobMs = 180000;  // generous: the machine is shared

void send(QWidget* w, QEvent::Type type, const QPointF& p, Qt::MouseButton button,
          Qt::MouseButtons buttons) {
  QMouseEvent e(type, p, button, buttons, Qt::NoModifier);
  QApplication::sendEvent(w, &e);
}

// A drag through `path` (widget px of the view's render widget), in steps of `step_px`.
void drag(widgets::CloudView& view, const std::vector<QPointF>& path,
          Qt::MouseButton button = Qt::LeftButton, double step_px = 3.0) {
  QWidget* w = view.renderWidget();
  send(w, QEvent::MouseButtonPress, path.front(), button, button);
  for (std::size_t k = 1; k < path.size(); ++k) {
    const QPointF a = path[k - 1], b = path[k];
    const int steps =
        std::max(1, static_cast<int>(std::hypot(b.x() - a.x(), b.y() - a.y()) / step_px));
    for (int s = 1; s <= steps; ++s) {
      send(w, QEvent::MouseMove, a + (b - a) * (static_cast<double>(s) / steps), Qt::NoButton,
           button);
    }
  }
  send(w, QEvent::MouseButtonRelease, path.back(), button, Qt::NoButton);
  QApplication::processEvents();
}

QPointF centreOf(const widgets::CloudView& view) {
  const QWidget* w = view.renderWidget();
  return QPointF(w->width() / 2.0, w->height() / 2.0);
}

// Distance (px) from p to the polyline `path`.
double pathDistance(const Eigen::Vector2d& p, const std::vector<QPointF>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::Vector2d a(path[k].x(), path[k].y()), b(path[k + 1].x(), path[k + 1].y());
    const double t =
        std::clamp((p - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
    best = std::min(best, (p - (a + t * (b - a))).norm());
  }
  return best;
}

std::size_t count(const PointLabels& labels) {
  return static_cast<std::size_t>(std::count(labels.begin(), labels.end(), 1));
}

void confirmThroughPanel(widgets::AnnotationPanel& panel) {
  ASSERT_TRUE(panel.confirmButton()->isEnabled());
  panel.confirmButton()->click();
  ASSERT_TRUE(panel.reviewing());
  panel.reviewConfirmButton()->click();
  QApplication::processEvents();
}

TEST(AnnotationGui, FileModePaintsARealCaptureAndConfirmWritesItsLabels) {
  PALPATE_REQUIRE_DISPLAY();
  TempDir dir;
  GuiOptions o;
  o.annotate = true;
  o.cloud = std::string(PALPATE_RESOURCES) + "/samples/scenes/realsense/red_mug.pcd";
  o.annotate_out = dir / "labels.ply";
  MainWindow w(o);
  w.resize(1280, 800);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  w.start();
  QTest::qWait(50);
  widgets::CloudView& view = *w.view();
  ASSERT_TRUE(view.glAvailable()) << view.unavailableReason().toStdString();
  AnnotationSession& a = *w.annotation();
  ASSERT_TRUE(a.painting());
  ASSERT_TRUE(a.panelDock()->isVisible());
  AnnotationTool& tool = *a.tool();
  ASSERT_TRUE(tool.active());
  const std::size_t points = view.cloud()->size();
  EXPECT_EQ(tool.labels().size(), points);

  // ] enlarges the brush, the slider follows.
  const double r0 = tool.radius();
  QTest::keyClick(&w, Qt::Key_BracketRight);
  EXPECT_GT(tool.radius(), r0);
  EXPECT_EQ(a.panel()->radiusSlider()->value(), static_cast<int>(std::lround(tool.radius())));
  a.panel()->radiusSlider()->setValue(12);
  EXPECT_DOUBLE_EQ(tool.radius(), 12.0);

  const QPointF c = centreOf(view);
  const std::vector<QPointF> path = {c + QPointF(-60, -10), c + QPointF(60, 10)};
  const widgets::ViewProjection proj = view.projection();
  drag(view, path);
  const PointLabels after = tool.labels();
  ASSERT_GT(count(after), 20u);
  EXPECT_LT(count(after), points / 4);
  // Every painted point lies under the brush's path (within its radius).
  for (std::size_t i = 0; i < after.size(); ++i) {
    if (!after[i]) continue;
    const PointT& p = (*view.cloud())[i];
    Eigen::Vector2d px;
    double depth = 0;
    ASSERT_TRUE(proj.project(Eigen::Vector3d(p.x, p.y, p.z), px, depth));
    EXPECT_LE(pathDistance(px, path), 12.0 + 1e-6) << "point " << i;
  }
  // The painting is drawn: the frame has the paint's orange.
  const QImage frame = view.grabFrame();
  int orange = 0;
  for (int y = 0; y < frame.height(); y += 2) {
    for (int x = 0; x < frame.width(); x += 2) {
      const QColor px = frame.pixelColor(x, y);
      orange += px.red() > 200 && px.green() > 80 && px.green() < 150 && px.blue() < 60;
    }
  }
  EXPECT_GT(orange, 20);

  // Undo takes the stroke off, Redo puts it back.
  EXPECT_TRUE(a.panel()->undoButton()->isEnabled());
  a.panel()->undoButton()->click();
  EXPECT_EQ(count(tool.labels()), 0u);
  a.panel()->redoButton()->click();
  EXPECT_EQ(tool.labels(), after);
  // So do Ctrl+Z and Ctrl+Shift+Z (the grasp task's hidden panel takes neither).
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(count(tool.labels()), 0u);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_EQ(tool.labels(), after);
  // The right button turns the view and paints nothing.
  const widgets::CameraPose before = view.cameraPose();
  drag(view, {c, c + QPointF(80, 30)}, Qt::RightButton);
  EXPECT_FALSE(view.cameraPose().approx(before, 1e-6));
  EXPECT_EQ(tool.labels(), after);

  ASSERT_FALSE(std::filesystem::exists(o.annotate_out));  // nothing before Confirm
  confirmThroughPanel(*a.panel());
  const AnnotationFile f = loadAnnotationFile(o.annotate_out);
  EXPECT_EQ(f.labels, after);
  ASSERT_EQ(f.cloud->size(), points);
  EXPECT_FLOAT_EQ((*f.cloud)[7].x, (*view.cloud())[7].x);

  // Opened again on the same --out, the labelling continues from the file.
  const AnnotationInput again = loadAnnotationInput(o.cloud, o.annotate_out);
  EXPECT_TRUE(again.resumed);
  EXPECT_EQ(again.labels, after);
}

TEST(AnnotationGui, FileModeRefusesAMissingOutAndAForeignLabelsFile) {
  TempDir dir;
  const std::string cloud =
      std::string(PALPATE_RESOURCES) + "/samples/scenes/realsense/red_mug.pcd";
  EXPECT_THROW(loadAnnotationInput(cloud, ""), Error);
  EXPECT_THROW(loadAnnotationInput(dir / "missing.pcd", dir / "l.ply"), Error);
  const std::string foreign = dir / "foreign.ply";
  std::ofstream(foreign) << "not a ply\n";
  try {
    loadAnnotationInput(cloud, foreign);
    FAIL() << "a foreign --out was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("remove it or choose another --out"), std::string::npos);
  }
}

std::string annotationStudy(const std::string& dir, bool pilot = false) {
  const std::string ycb = std::string(PALPATE_RESOURCES) + "/samples/objects/ycb/";
  const std::string yaml = dir + "/study.yaml";
  std::ofstream(yaml) << "palpate_study: 1\n"
                         "title: GUI annotation study\n"
                         "seed: 5\n"
                         "backend: sim\n"
                         "tasks: [annotation]\n"
                         "trials_per_object: 1\n"
                         "conditions: [algorithm, random]\n"
                         "objects:\n"
                         "  - {name: mug, abbreviation: mug, mesh: "
                      << ycb
                      << "025_mug.ply}\n"
                         "participants:\n  - {id: P01"
                      << (pilot ? ", pilot: true" : "") << "}\n";
  return yaml;
}

// The study window's options over annotationStudy's store, on the simulated depth camera.
GuiOptions annotationOptions(const std::string& dir, bool pilot = false) {
  study::registerSimulationBackends();
  GuiOptions o;
  o.study = annotationStudy(dir, pilot);
  o.store = dir + "/store";
  o.backend = "sim";
  return o;
}

// Opens the study window in subject mode and waits until the first annotation trial is painted.
void openAnnotationWindow(MainWindow& w) {
  w.resize(1280, 800);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  QSignalSpy ran(&w, &MainWindow::autoRunDone);
  w.start();
  ASSERT_TRUE(w.autoRunning());
  ASSERT_TRUE(ran.wait(kJobMs) || !ran.isEmpty());
  QTest::qWait(100);  // laid out, the view reset
}

TEST(AnnotationGui, StudyStrokesAreStoredAsTheyEndAndAKilledTrialResumesItsPaintingExactly) {
  PALPATE_REQUIRE_DISPLAY();
  TempDir dir;
  GuiOptions o = annotationOptions(dir.path());
  o.auto_run = true;
  o.mode = "subject";
  PointLabels painted;
  std::size_t strokes = 0;
  {
    MainWindow w(o);
    openAnnotationWindow(w);
    AnnotationSession& a = *w.annotation();
    ASSERT_TRUE(w.subjectMode());
    ASSERT_TRUE(a.painting());
    ASSERT_NE(a.currentTrial(), 0);
    EXPECT_TRUE(a.panelDock()->isVisible());
    EXPECT_FALSE(a.operatorDock()->isVisible());  // nothing of the operator's
    // Usable at 1280 x 800: the window keeps its size and Confirm is on it.
    EXPECT_EQ(w.size(), QSize(1280, 800));
    const QPushButton* confirm = a.panel()->confirmButton();
    EXPECT_TRUE(confirm->isVisible());
    EXPECT_TRUE(w.rect().contains(QRect(confirm->mapTo(&w, QPoint(0, 0)), confirm->size())));
    widgets::CloudView& view = *w.view();
    AnnotationTool& tool = *a.tool();
    EXPECT_EQ(w.view()->cloud()->size(), tool.labels().size());
    const QPointF c = centreOf(view);
    const std::int64_t trial = a.currentTrial();
    study::SessionStore& store = w.study()->store();
    // The scene keeps the simulated camera's depth grid: the subject sees its surface.
    const auto scene = study::annotationScene(store, 0, 0);
    ASSERT_TRUE(scene.has_value());
    EXPECT_EQ(scene->grid.size(), scene->cloud->size());
    EXPECT_TRUE(view.scene()->drawnAsGridSurface());
    drag(view, {c + QPointF(-40, 0), c + QPointF(40, 0)});
    ASSERT_GT(tool.painted(), 0u);
    // The stroke is in the store as soon as the button is released.
    auto stored = study::annotationStrokes(store, trial);
    ASSERT_EQ(stored.size(), 1u);
    EXPECT_EQ(study::replayStrokes(tool.labels().size(), stored), tool.labels());
    EXPECT_EQ(stored[0].brush_px, tool.radius());
    drag(view, {c + QPointF(0, -40), c + QPointF(0, 40)});
    a.panel()->eraseButton()->click();
    ASSERT_TRUE(tool.erase());
    drag(view, {c + QPointF(-10, -10), c + QPointF(10, 10)});
    const PointLabels before_undo = tool.labels();
    a.panel()->undoButton()->click();  // the erase undone
    EXPECT_NE(tool.labels(), before_undo);
    stored = study::annotationStrokes(store, trial);
    ASSERT_EQ(stored.size(), 4u);
    EXPECT_EQ(stored[2].kind, study::StrokeKind::kErase);
    EXPECT_EQ(stored[3].kind, study::StrokeKind::kUndo);
    painted = tool.labels();
    strokes = stored.size();
    EXPECT_EQ(study::replayStrokes(painted.size(), stored), painted);
    EXPECT_TRUE(tool.canRedo());
    // The window goes without Confirm: the kill between strokes.
  }
  {
    MainWindow w(o);
    openAnnotationWindow(w);
    AnnotationSession& a = *w.annotation();
    ASSERT_TRUE(a.painting());
    AnnotationTool& tool = *a.tool();
    EXPECT_EQ(tool.labels(), painted);  // exactly the painting the strokes left
    EXPECT_TRUE(tool.canRedo());        // and the erase still to redo
    EXPECT_TRUE(a.panel()->redoButton()->isEnabled());
    study::SessionStore& store = w.study()->store();
    EXPECT_EQ(study::annotationStrokes(store, a.currentTrial()).size(), strokes);
    const std::int64_t trial = a.currentTrial();
    confirmThroughPanel(*a.panel());
    const auto labels = study::annotationLabels(store, trial);
    ASSERT_TRUE(labels.has_value());
    EXPECT_EQ(*labels, painted);
    EXPECT_TRUE(a.panel()->finished());
    EXPECT_FALSE(a.panel()->confirmButton()->isEnabled());
    const auto rows = study::annotationTrials(store);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].status, study::AnnotationStatus::kDone);
    EXPECT_EQ(rows[0].subject_kind, "human");
  }
}

// A kill with SIGKILL between strokes: this test runs itself as a child (PALPATE_KILL_DRILL set)
// that paints two strokes in the study's trial, writes the labels they left and kills itself, no
// Confirm, no clean shutdown; the parent then opens the store and finds exactly that painting.
TEST(AnnotationGui, AStudyKilledWithSigkillBetweenStrokesResumesItsPaintingExactly) {
  PALPATE_REQUIRE_DISPLAY();
  if (const char* child = std::getenv("PALPATE_KILL_DRILL")) {
    GuiOptions o = annotationOptions(child);
    o.auto_run = true;
    o.mode = "subject";
    MainWindow w(o);
    openAnnotationWindow(w);
    const QPointF c = centreOf(*w.view());
    drag(*w.view(), {c + QPointF(-40, 5), c + QPointF(40, 5)});
    drag(*w.view(), {c + QPointF(5, -40), c + QPointF(5, 40)});
    const PointLabels& l = w.annotation()->tool()->labels();
    std::ofstream(std::string(child) + "/labels.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(l.data()), static_cast<std::streamsize>(l.size()));
    raise(SIGKILL);
  }
  TempDir dir;
  annotationStudy(dir.path());  // the study file the child opens
  setenv("PALPATE_KILL_DRILL", dir.path().c_str(), 1);
  char self[4096] = {};
  ASSERT_GT(readlink("/proc/self/exe", self, sizeof(self) - 1), 0);
  const pid_t pid = palpate::study::testing::spawnProgram(
      self,
      {"--gtest_filter=AnnotationGui."
       "AStudyKilledWithSigkillBetweenStrokesResumesItsPaintingExactly"},
      dir / "child.log");
  unsetenv("PALPATE_KILL_DRILL");
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the child did not die by SIGKILL; its output is in " << (dir / "child.log");
  std::ifstream in(dir / "labels.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const PointLabels painted(bytes.begin(), bytes.end());
  ASSERT_GT(count(painted), 0u);
  GuiOptions o = annotationOptions(dir.path());
  o.auto_run = true;
  o.mode = "subject";
  MainWindow w(o);
  openAnnotationWindow(w);
  ASSERT_TRUE(w.annotation()->painting());
  EXPECT_EQ(w.annotation()->tool()->labels(), painted);
  EXPECT_EQ(study::annotationStrokes(w.study()->store(), w.annotation()->currentTrial()).size(),
            2u);
}

// The practice trial: handed to the subject from the operator's dock, painted and confirmed, with
// nothing in the store; the study's own trial (of a pilot participant, listed as such) is still
// pending.
TEST(AnnotationGui, APracticeTrialPaintsAndConfirmsWithNothingRecorded) {
  PALPATE_REQUIRE_DISPLAY();
  TempDir dir;
  MainWindow w(annotationOptions(dir.path(), /*pilot=*/true));
  w.resize(1280, 800);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  w.start();
  AnnotationSession& a = *w.annotation();
  ASSERT_NE(a.operatorDock(), nullptr);
  EXPECT_TRUE(a.operatorDock()->toggleViewAction()->isChecked());  // open for the operator
  ASSERT_EQ(a.trialList()->rowCount(), 1);
  EXPECT_EQ(a.trialList()->item(0, 0)->text(), "P01 (pilot)");  // the pilot flag, as for grasps
  a.practiceButton()->click();
  QTest::qWait(50);
  ASSERT_TRUE(w.subjectMode());
  ASSERT_TRUE(a.painting());
  EXPECT_TRUE(a.practice());
  const QPointF c = centreOf(*w.view());
  drag(*w.view(), {c + QPointF(-30, 0), c + QPointF(30, 0)});
  EXPECT_GT(a.tool()->painted(), 0u);
  confirmThroughPanel(*a.panel());
  EXPECT_NE(a.panel()->noticeText().indexOf("Practice done"), -1);
  const auto rows = study::annotationTrials(w.study()->store());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].status, study::AnnotationStatus::kPending);
  EXPECT_TRUE(rows[0].pilot);
  EXPECT_TRUE(study::annotationStrokes(w.study()->store(), rows[0].id).empty());
  // The operator takes the view back: their Annotation dock is back as it was.
  EXPECT_FALSE(a.operatorDock()->isVisible());
  ASSERT_TRUE(w.setSubjectMode(false));
  EXPECT_TRUE(QTest::qWaitFor([&] { return a.operatorDock()->isVisible(); }, 2000));
}

// The in-widget depth test: from the top, a brush swept over the whole sphere paints its upper
// half's visible points and never one of the lower half.
TEST(AnnotationGui, PaintingTheFrontOfASphereLabelsNoPointOfItsBack) {
  PALPATE_REQUIRE_DISPLAY();
  widgets::GraspListModel model;
  widgets::CloudView view(&model);
  view.resize(600, 600);
  view.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
  ASSERT_TRUE(view.glAvailable());
  const CloudPtr sphere = palpate::testing::sphereCloud(6000);
  view.setCloud(sphere);
  view.setStandardView(widgets::StandardView::kTop);
  AnnotationTool tool(&view);
  tool.begin();
  tool.setRadius(AnnotationTool::kMaxRadiusPx);
  const QPointF c = centreOf(view);
  for (int dy = -280; dy <= 280; dy += 60) {
    drag(view, {c + QPointF(-290, dy), c + QPointF(290, dy)}, Qt::LeftButton, 20.0);
  }
  std::size_t front = 0, painted_front = 0;
  for (std::size_t i = 0; i < sphere->size(); ++i) {
    const double z = (*sphere)[i].z - 0.05;  // the sphere's centre is at z = 0.05
    if (z < 0) {
      EXPECT_EQ(tool.labels()[i], 0) << "back point " << i << " painted";
    } else if (z > 0.02) {  // clearly facing the camera, not grazing at the rim
      ++front;
      painted_front += tool.labels()[i];
    }
  }
  EXPECT_GT(painted_front, front * 9 / 10);
}

}  // namespace
}  // namespace palpate::app

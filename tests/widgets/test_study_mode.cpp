// Operator mode over a real session store on the fake backend: the pipeline in a worker thread
// with progress, the subject's clicks committed to the store as they happen (in order, Confirm
// disabled at n_a - 1), execution with live pad images and abort, results for the comparison.

#include <set>

#include <gtest/gtest.h>
#include <QApplication>
#include <QMouseEvent>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QTest>
#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/pad_view.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/study_navigator.h"
#include "palpate/widgets/study_results.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"
#include "study_test_util.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::makeStudy;
using palpate::testing::TempDir;
using study::SubjectEventKind;
using study::TrialStatus;
using study::TrialStep;

constexpr int kJobMs = 120000;  // generous: the machine is shared

std::int64_t firstTrial(StudyController& c) { return c.trials().at(0).id; }

// Runs the pipeline and returns the scene it announced.
TrialScene runToSubject(StudyController& c, std::int64_t trial) {
  QSignalSpy ready(&c, &StudyController::sceneReady);
  QSignalSpy done(&c, &StudyController::finished);
  QSignalSpy failed(&c, &StudyController::failed);
  c.runPipeline(trial);
  EXPECT_TRUE(c.busy());
  EXPECT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty() || !failed.isEmpty(); }, kJobMs));
  EXPECT_TRUE(failed.isEmpty()) << (failed.isEmpty() ? ""
                                                     : failed.at(0).at(1).toString().toStdString());
  EXPECT_FALSE(c.busy());
  if (ready.isEmpty()) return {};
  return ready.at(0).at(0).value<TrialScene>();
}

TEST(StudyController, PipelineRunsInAWorkerAndStopsAtTheSubject) {
  TempDir dir;
  auto c = makeStudy(dir);
  const std::int64_t trial = firstTrial(*c);
  QSignalSpy progress(c.get(), &StudyController::progress);
  const TrialScene scene = runToSubject(*c, trial);
  ASSERT_TRUE(scene.cloud);
  EXPECT_EQ(scene.trial_id, trial);
  EXPECT_EQ(scene.pool.grasps.size(), 60u);
  EXPECT_GT(scene.n_a, 0);
  EXPECT_EQ(static_cast<int>(scene.algorithm_ids.size()), scene.n_a);
  EXPECT_TRUE(scene.picks.empty());
  const study::TrialRow t = c->store().trial(trial);
  EXPECT_EQ(t.step, TrialStep::kSubject);
  EXPECT_EQ(t.subject_kind, "human");
  // Progress went forwards and ended at 1.
  ASSERT_GE(progress.size(), 3);
  double last = -1;
  for (const auto& args : progress) {
    EXPECT_GE(args.at(0).toDouble(), last);
    last = args.at(0).toDouble();
  }
  EXPECT_DOUBLE_EQ(last, 1.0);
  // Execution before the subject confirmed is refused.
  EXPECT_THROW(c->execute(trial), Error);
  // Showing the trial again (a worker job) brings back the same scene.
  QSignalSpy again(c.get(), &StudyController::sceneReady);
  QSignalSpy done(c.get(), &StudyController::finished);
  c->showTrial(trial);
  EXPECT_THROW(c->showTrial(trial), Error);  // one job at a time
  ASSERT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty(); }, kJobMs));
  ASSERT_EQ(again.size(), 1);
  const auto shown = again.at(0).at(0).value<TrialScene>();
  EXPECT_EQ(shown.algorithm_ids, scene.algorithm_ids);
  EXPECT_EQ(shown.pool.grasps.size(), scene.pool.grasps.size());
  EXPECT_EQ(shown.layers.saliency, scene.layers.saliency);
}

TEST(StudyController, CancelStopsThePipelineBeforeTheSubject) {
  TempDir dir;
  auto c = makeStudy(dir, /*latency_ms=*/300);
  const std::int64_t trial = firstTrial(*c);
  QSignalSpy done(c.get(), &StudyController::finished);
  c->runPipeline(trial);
  EXPECT_THROW(c->runPipeline(trial), Error);  // busy
  c->cancel();
  ASSERT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty(); }, kJobMs));
  EXPECT_TRUE(done.at(0).at(1).toBool()) << "finished(stopped) expected";
  EXPECT_NE(c->store().trial(trial).step, TrialStep::kSubject);
}

// The subject's whole task by synthetic clicks on glyphs in the 3D view and on the panel's
// buttons; the store must hold exactly these events, in this order.
TEST(StudyMode, SubjectClicksAreCommittedToTheStoreInOrder) {
  PALPATE_REQUIRE_DISPLAY();
  TempDir dir;
  auto c = makeStudy(dir);
  const std::int64_t trial = firstTrial(*c);
  const TrialScene scene = runToSubject(*c, trial);
  ASSERT_TRUE(scene.cloud);
  const int n_a = scene.n_a;
  ASSERT_GE(n_a, 2);

  GraspListModel model;
  SubjectSelection selection(&model);
  CloudView view(&model);
  SubjectPanel panel(&selection);
  view.resize(900, 700);
  view.show();
  panel.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
  ASSERT_TRUE(view.glAvailable()) << view.unavailableReason().toStdString();
  view.setCloud(scene.cloud);
  model.setGrasps(scene.pool.grasps);
  model.setAlgorithmPickIds(scene.algorithm_ids);
  view.setOverlayVisible(Overlay::kAlgorithmPicks, false);  // the subject is blind to them
  selection.begin(n_a);
  QObject::connect(&view, &CloudView::glyphClicked, &selection,
                   [&selection](int row) { selection.toggle(row); });
  QObject::connect(&selection, &SubjectSelection::event, c.get(),
                   [&](const SubjectEvent& e) { c->commitSubjectEvent(trial, e); });
  QObject::connect(&view, &CloudView::viewChanged, &selection, &SubjectSelection::recordViewChange);
  QSignalSpy failures(c.get(), &StudyController::failed);
  view.render();

  // The subject first turns the object (a drag): one view change, with the camera's pose.
  std::vector<std::pair<SubjectEventKind, int>> want;
  {
    QWidget* gl = view.renderWidget();
    const QPointF a(300, 350), b(360, 340);
    QMouseEvent press(QEvent::MouseButtonPress, a, Qt::LeftButton, Qt::LeftButton, {});
    QApplication::sendEvent(gl, &press);
    for (int k = 1; k <= 6; ++k) {
      QMouseEvent move(QEvent::MouseMove, a + (b - a) * (k / 6.0), Qt::NoButton, Qt::LeftButton,
                       {});
      QApplication::sendEvent(gl, &move);
    }
    QMouseEvent release(QEvent::MouseButtonRelease, b, Qt::LeftButton, Qt::NoButton, {});
    QApplication::sendEvent(gl, &release);
    want.push_back({SubjectEventKind::kViewChange, -1});
  }
  const Pose camera = cameraToPose(view.cameraPose());

  // Marks a click picks (only marks are targets, never a grasp's origin between its dots:
  // docs/subject_view.md), where --markers-out lists them; image pixels to widget pixels.
  QWidget* frame_widget = view.renderWidget();
  const double sx = static_cast<double>(view.grabFrame().width()) / frame_widget->width();
  std::vector<std::pair<int, QPoint>> targets;
  for (const auto& t : view.markTargets()) {
    if (static_cast<int>(targets.size()) >= n_a) break;
    if (!t.clickable) continue;
    const QPoint p(static_cast<int>(std::lround(t.pixel.x() / sx)),
                   static_cast<int>(std::lround(t.pixel.y() / sx)));
    if (view.pickAt(p).index == t.row) targets.push_back({t.row, p});
  }
  ASSERT_EQ(static_cast<int>(targets.size()), n_a) << "not enough clickable glyphs in view";

  QWidget* gl = view.renderWidget();
  for (int i = 0; i < n_a; ++i) {
    QTest::mouseClick(gl, Qt::LeftButton, Qt::NoModifier, targets[i].second);
    want.push_back({SubjectEventKind::kSelect, model.grasps()[targets[i].first].id});
    EXPECT_EQ(panel.confirmButton()->isEnabled(), i == n_a - 1) << "after pick " << i + 1;
  }
  // Unpick the second one: n_a - 1 picks, Confirm disabled.
  QTest::mouseClick(gl, Qt::LeftButton, Qt::NoModifier, targets[1].second);
  want.push_back({SubjectEventKind::kDeselect, model.grasps()[targets[1].first].id});
  EXPECT_FALSE(panel.confirmButton()->isEnabled());
  EXPECT_EQ(selection.pickedCount(), n_a - 1);
  // Undo brings it back.
  QTest::mouseClick(panel.undoButton(), Qt::LeftButton);
  // Stored with the grasp whose deselect it reverts.
  want.push_back({SubjectEventKind::kUndo, model.grasps()[targets[1].first].id});
  ASSERT_TRUE(panel.confirmButton()->isEnabled());
  QTest::mouseClick(panel.confirmButton(), Qt::LeftButton);  // the review first
  QTest::mouseClick(panel.reviewConfirmButton(), Qt::LeftButton);
  EXPECT_TRUE(failures.isEmpty()) << (failures.isEmpty()
                                          ? ""
                                          : failures.at(0).at(1).toString().toStdString());

  // Exactly those events, in order (clicks do not move the camera: one view change, the drag).
  EXPECT_EQ(c->store().subjectEvents(trial), want);
  const std::vector<study::EventRow> views = c->store().events("view_change", trial);
  ASSERT_EQ(views.size(), 1u);
  const auto m = views[0].payload.at("base_from_view").get<std::vector<double>>();
  ASSERT_EQ(m.size(), 16u);
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) EXPECT_NEAR(m[4 * r + col], camera.matrix()(r, col), 1e-9);
  }
  const study::TrialRow t = c->store().trial(trial);
  EXPECT_EQ(t.step, TrialStep::kExecute);
  std::vector<int> human;
  for (const auto& s : c->store().selections(trial)) {
    if (s.condition == "human") human = s.grasp_ids;
  }
  // Same grasps (the store's replay puts an undone deselect back in its old place, the model at
  // the end, so compare them as sets).
  std::vector<int> shown = model.subjectPickIds();
  std::sort(shown.begin(), shown.end());
  std::sort(human.begin(), human.end());
  EXPECT_EQ(human, shown);
  EXPECT_EQ(static_cast<int>(human.size()), n_a);
}

// Confirms the subject step without a view (SubjectSelection straight to the store).
void confirmFirstPicks(StudyController& c, std::int64_t trial, const TrialScene& scene) {
  GraspListModel model;
  SubjectSelection selection(&model);
  model.setGrasps(scene.pool.grasps);
  selection.begin(scene.n_a);
  QObject::connect(&selection, &SubjectSelection::event, &c,
                   [&](const SubjectEvent& e) { c.commitSubjectEvent(trial, e); });
  for (int row = 0; row < scene.n_a; ++row) ASSERT_TRUE(selection.toggle(row));
  ASSERT_TRUE(selection.confirm());
  ASSERT_EQ(c.store().trial(trial).step, TrialStep::kExecute);
}

TEST(StudyController, ExecutionShowsEveryProbeAndTheResults) {
  TempDir dir;
  auto c = makeStudy(dir);
  const std::int64_t trial = firstTrial(*c);
  const TrialScene scene = runToSubject(*c, trial);
  ASSERT_TRUE(scene.cloud);
  confirmFirstPicks(*c, trial, scene);
  std::set<int> to_probe;
  for (const auto& s : c->store().selections(trial)) {
    to_probe.insert(s.grasp_ids.begin(), s.grasp_ids.end());
  }
  OperatorPanel panel(c.get());
  panel.selectTrial(trial);
  EXPECT_TRUE(panel.executeButton()->isEnabled());
  EXPECT_FALSE(panel.handButton()->isEnabled());
  QSignalSpy probed(c.get(), &StudyController::probed);
  QSignalSpy done(c.get(), &StudyController::finished);
  QTest::mouseClick(panel.executeButton(), Qt::LeftButton);
  EXPECT_TRUE(panel.abortButton()->isEnabled());
  ASSERT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty(); }, kJobMs));
  EXPECT_FALSE(done.at(0).at(1).toBool());
  EXPECT_EQ(static_cast<std::size_t>(probed.size()), to_probe.size());
  EXPECT_EQ(probed.last().at(1).toInt(), static_cast<int>(to_probe.size()));
  EXPECT_EQ(probed.last().at(2).toInt(), static_cast<int>(to_probe.size()));
  // The pad view shows the last probe's images.
  const auto last = probed.last().at(0).value<study::ProbeResult>();
  EXPECT_TRUE(panel.padView()->pressure(0).isApprox(last.pads[0].pressure_kpa));
  EXPECT_TRUE(panel.padView()->pressure(1).isApprox(last.pads[1].pressure_kpa));
  EXPECT_GT(panel.padView()->pressure(0).maxCoeff() + panel.padView()->pressure(1).maxCoeff(), 0);
  EXPECT_EQ(panel.progressBar()->value(), panel.progressBar()->maximum());
  EXPECT_EQ(c->store().trial(trial).status, TrialStatus::kDone);
  EXPECT_EQ(StudyNavigator::cellText(c->store().trial(trial)), "done");

  study::AnalysisOptions ao;
  ao.include_pilot = true;
  const StudyResults r = loadStudyResults(c->store(), "algorithm", ao);
  EXPECT_EQ(static_cast<int>(r.records), scene.n_a);
  ASSERT_EQ(r.table1.objects, std::vector<std::string>{"mug"});
  EXPECT_TRUE(std::isfinite(r.table1.position_error_m.at(0).at(0)));
  EXPECT_TRUE(std::isfinite(r.fig7.cosine.at(0).mean));
}

TEST(StudyController, AbortPausesExecutionAndItResumesWhereItStood) {
  TempDir dir;
  auto c = makeStudy(dir, /*latency_ms=*/40);
  const std::int64_t trial = firstTrial(*c);
  const TrialScene scene = runToSubject(*c, trial);
  ASSERT_TRUE(scene.cloud);
  confirmFirstPicks(*c, trial, scene);
  QSignalSpy probed(c.get(), &StudyController::probed);
  QSignalSpy done(c.get(), &StudyController::finished);
  c->execute(trial);
  ASSERT_TRUE(QTest::qWaitFor([&] { return !probed.isEmpty(); }, kJobMs));
  c->cancel();
  EXPECT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty(); }, kJobMs));
  ASSERT_EQ(done.size(), 1);
  EXPECT_TRUE(done.at(0).at(1).toBool());
  const study::TrialRow paused = c->store().trial(trial);
  EXPECT_EQ(paused.status, TrialStatus::kPaused);
  EXPECT_EQ(paused.step, TrialStep::kExecute);
  const std::size_t first_part = c->store().probes(trial).size();
  EXPECT_GE(first_part, 1u);
  c->execute(trial);
  ASSERT_TRUE(QTest::qWaitFor([&] { return done.size() == 2; }, kJobMs));
  EXPECT_FALSE(done.last().at(1).toBool());
  EXPECT_EQ(c->store().trial(trial).status, TrialStatus::kDone);
  // No grasp probed twice.
  std::set<int> ids;
  for (const auto& p : c->store().probes(trial)) EXPECT_TRUE(ids.insert(p.grasp_id).second);
}

TEST(StudyBackend, FallsBackToFakeOnlyWhenTheBackendIsNotRegistered) {
  TempDir dir;
  const std::string yaml = dir / "study.yaml";
  std::ofstream(yaml) << palpate::testing::guiStudyYaml();
  const study::StudyDefinition def = study::loadStudyDefinition(yaml);
  study::registerSimulationBackends();  // "fake" is the fallback
  const OpenedBackend missing = openStudyBackend(def, "no_such_backend_here");
  ASSERT_TRUE(missing.backend);
  EXPECT_EQ(missing.backend->name(), "fake");
  EXPECT_TRUE(missing.note.contains("no_such_backend_here"));
  // Once a backend of that name is registered, it is used and nothing is said.
  study::registerTrialBackend("gui_test_backend", [](const study::StudyDefinition&) {
    return std::make_unique<study::FakeTrialBackend>();
  });
  const OpenedBackend present = openStudyBackend(def, "gui_test_backend");
  EXPECT_TRUE(present.note.isEmpty());
  // The study file's own backend ("sim"): a note exactly when it is not registered.
  const auto names = study::trialBackendNames();
  const bool sim = std::find(names.begin(), names.end(), "sim") != names.end();
  const OpenedBackend own = openStudyBackend(def);
  EXPECT_EQ(own.requested, "sim");
  EXPECT_EQ(own.note.isEmpty(), sim);
}

TEST(StudyBackend, CameraPoseIsARightHandedFrameLookingAlongMinusZ) {
  CameraPose cam;
  cam.position = Eigen::Vector3d(0.3, -0.4, 0.5);
  cam.focal_point = Eigen::Vector3d(0, 0, 0.05);
  cam.view_up = Eigen::Vector3d::UnitZ();
  const Pose p = cameraToPose(cam);
  EXPECT_TRUE((p.linear().transpose() * p.linear()).isIdentity(1e-12));
  EXPECT_NEAR(p.linear().determinant(), 1.0, 1e-12);
  const Eigen::Vector3d look = (cam.focal_point - cam.position).normalized();
  EXPECT_TRUE((-p.linear().col(2)).isApprox(look, 1e-12));
  EXPECT_GT(p.linear().col(1).z(), 0.0);  // up stays up
  EXPECT_TRUE(p.translation().isApprox(cam.position));
  cam.focal_point = cam.position;
  EXPECT_THROW(cameraToPose(cam), Error);
}

TEST(PadView, ShowsTenByEighteenImagesAndRefusesOtherShapes) {
  PadView pads;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(10, 18), b = a;
  a(3, 4) = 20.0;
  pads.setPressure(a, b, "grasp 7");
  EXPECT_EQ(pads.caption(), "grasp 7");
  EXPECT_DOUBLE_EQ(pads.pressure(0)(3, 4), 20.0);
  EXPECT_THROW(pads.setPressure(Eigen::MatrixXd::Zero(18, 10), b), Error);
  Eigen::MatrixXd nan = b;
  nan(0, 0) = std::nan("");
  EXPECT_THROW(pads.setPressure(a, nan), Error);
  pads.resize(400, 160);
  const QImage shot = pads.grab().toImage();
  EXPECT_GT(palpate::testing::distinctColours(shot), 3u);
}

}  // namespace
}  // namespace palpate::widgets

// The subject's task at the scale of a real pool (docs/subject_view.md): 100 picks by screen
// position on a 500-grasp pool, some in dense clusters through Tab and Space, an unpick, undo
// (Z), redo, a last pick and Confirm; the session store holds exactly those events in order, and
// every click on a visible marker picks that marker. Needs an X display (Xvfb).

#include <algorithm>
#include <fstream>
#include <iostream>

#include <gtest/gtest.h>
#include <QApplication>
#include <QHBoxLayout>
#include <QMouseEvent>
#include <QPushButton>
#include <QTest>

#include "palpate/core/cloud_io.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/protocol.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/study_controller.h"  // cameraToPose
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"
#include "study_test_util.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::TempDir;
using Stored = study::SubjectEventKind;  // the store's kinds (no redo, no confirm)

constexpr int kPool = 500;
constexpr int kNa = 100;

// A trial at the subject step with a 500-grasp pool on a sphere and an algorithm set of 100: the
// store's own steps, so the test does not depend on a backend's pool size.
struct Trial {
  TempDir dir;
  std::unique_ptr<study::SessionStore> store;
  std::unique_ptr<study::FakeTrialBackend> backend;
  std::unique_ptr<study::ProtocolEngine> engine;
  std::int64_t id = 0;
  CloudPtr cloud;
  GraspPool pool;

  Trial() {
    const std::string yaml = dir / "study.yaml";
    std::ofstream(yaml) << palpate::testing::guiStudyYaml();
    const study::StudyDefinition def = study::loadStudyDefinition(yaml);
    study::SessionStore::create(dir / "store", def);
    store = std::make_unique<study::SessionStore>(dir / "store");
    backend =
        std::make_unique<study::FakeTrialBackend>(study::fakeBackendParams(def.backend_params));
    engine = std::make_unique<study::ProtocolEngine>(*store, *backend);
    id = store->trials().at(0).id;
    cloud = palpate::testing::sphereCloud(8000);
    pool = syntheticGlyphPool(*cloud, kPool, 5);
    store->startTrial(id, "human", "test");
    const std::string tmp = dir / "capture.pcd";
    saveCloud(tmp, *cloud);
    const auto capture = store->commitCapture(id, tmp, cloud->size(), Pose::Identity(), "test");
    const std::int64_t pool_id = store->commitPool(id, capture.cloud_id, pool);
    study::StoredSelection algorithm, random;
    algorithm.condition = "algorithm";
    random.condition = "random";
    for (int i = 0; i < kNa; ++i) {
      algorithm.grasp_ids.push_back(pool.grasps[static_cast<std::size_t>(3 * i)].id);
      random.grasp_ids.push_back(pool.grasps[static_cast<std::size_t>(3 * i + 1)].id);
    }
    store->commitSelections(id, pool_id, {algorithm, random});
  }

  // What the GUI's study controller does with each event (redo re-applies the action).
  void commit(const SubjectEvent& e) {
    switch (e.kind) {
      case SubjectEventKind::kSelect:
        engine->select(id, e.grasp_id);
        break;
      case SubjectEventKind::kDeselect:
        engine->deselect(id, e.grasp_id);
        break;
      case SubjectEventKind::kUndo:
        engine->undo(id);
        break;
      case SubjectEventKind::kRedo:
        e.picked ? engine->select(id, e.grasp_id) : engine->deselect(id, e.grasp_id);
        break;
      case SubjectEventKind::kViewChange:
        engine->viewChange(id, cameraToPose(e.camera));
        break;
      case SubjectEventKind::kConfirm:
        engine->confirm(id);
        break;
    }
  }
};

void drag(QWidget* w, const QPointF& a, const QPointF& b) {
  QMouseEvent press(QEvent::MouseButtonPress, a, Qt::LeftButton, Qt::LeftButton, {});
  QApplication::sendEvent(w, &press);
  for (int k = 1; k <= 8; ++k) {
    QMouseEvent move(QEvent::MouseMove, a + (b - a) * (k / 8.0), Qt::NoButton, Qt::LeftButton, {});
    QApplication::sendEvent(w, &move);
  }
  QMouseEvent release(QEvent::MouseButtonRelease, b, Qt::LeftButton, Qt::NoButton, {});
  QApplication::sendEvent(w, &release);
}

void moveTo(QWidget* w, const QPointF& p) {
  QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, Qt::NoButton, {});
  QApplication::sendEvent(w, &move);
}

QPoint rounded(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

TEST(SubjectTask, HundredPicksOnA500PoolWithClustersUndoRedoAndConfirmReachTheStoreInOrder) {
  PALPATE_REQUIRE_DISPLAY();
  Trial trial;
  GraspListModel model;
  SubjectSelection selection(&model);
  // The view and the panel in one window, as in the GUI (the panel's Z shortcut is the window's).
  QWidget window;
  auto* layout = new QHBoxLayout(&window);
  auto* view_widget = new CloudView(&model, &window);
  auto* panel_widget = new SubjectPanel(&selection, &window);
  layout->addWidget(view_widget, 1);
  layout->addWidget(panel_widget);
  CloudView& view = *view_widget;
  SubjectPanel& panel = *panel_widget;
  QObject::connect(&view, &CloudView::glyphClicked, &selection, &SubjectSelection::toggle);
  QObject::connect(&view, &CloudView::viewChanged, &selection, &SubjectSelection::recordViewChange);
  std::vector<std::string> failures;
  QObject::connect(&selection, &SubjectSelection::event, [&](const SubjectEvent& e) {
    try {
      trial.commit(e);
    } catch (const std::exception& ex) {
      failures.push_back(ex.what());
    }
  });
  window.resize(1250, 700);
  window.show();
  QApplication::setActiveWindow(&window);
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  ASSERT_TRUE(view.glAvailable()) << view.unavailableReason().toStdString();
  view.setCloud(trial.cloud);
  model.setGrasps(trial.pool.grasps);
  for (const auto& s : trial.store->selections(trial.id)) {
    if (s.condition == "algorithm") model.setAlgorithmPickIds(s.grasp_ids);
  }
  view.setOverlayVisible(Overlay::kAlgorithmPicks, false);  // the subject is blind to them
  selection.begin(kNa);
  QWidget* gl = view.renderWidget();
  view.render();

  std::vector<std::pair<Stored, int>> want;
  auto id = [&](int row) { return model.grasps()[static_cast<std::size_t>(row)].id; };
  int clicks = 0, cluster_picks = 0;

  // Clicks on markers that win their pixel by a margin; the view is turned when they run out.
  auto pickByClicks = [&](int count) {
    int turns = 0;
    while (count > 0 && turns < 12) {
      std::vector<int> rows;
      const auto anchors = view.visibleAnchors();
      for (int r = 0; r < model.rowCount(); ++r) {
        if (anchors[static_cast<std::size_t>(r)].hasNaN() || model.subjectPicked(r)) continue;
        rows.push_back(r);
      }
      int picked_here = 0;
      for (int r : rows) {
        if (count == 0) break;
        const QPoint p = rounded(view.visibleAnchors()[static_cast<std::size_t>(r)]);
        const auto c = view.candidatesAt(p);
        if (c.empty() || c[0].index != r ||
            (c.size() > 1 && c[1].distance_px < c[0].distance_px + 1.0)) {
          continue;  // shared with another marker: Tab's job, below
        }
        moveTo(gl, p);
        QTest::mouseClick(gl, Qt::LeftButton, Qt::NoModifier, p);
        ++clicks;
        // Every click on a visible marker picks that marker.
        ASSERT_TRUE(model.subjectPicked(r)) << "click " << clicks << " on row " << r;
        want.push_back({Stored::kSelect, id(r)});
        --count;
        ++picked_here;
      }
      if (count > 0) {
        // Turn the object to bring new markers into view (one view change).
        drag(gl, QPointF(300, 350), QPointF(420, 330));
        want.push_back({Stored::kViewChange, -1});
        ++turns;
      }
    }
    ASSERT_EQ(count, 0) << "ran out of clickable markers";
  };

  // Dense clusters: Tab to the k-th marker under the cursor, Space picks it.
  auto pickInCluster = [&]() {
    const auto anchors = view.visibleAnchors();
    QPoint spot;
    std::vector<PickResult> best;
    for (std::size_t r = 0; r < anchors.size(); ++r) {
      if (anchors[r].hasNaN()) continue;
      const QPoint p = rounded(anchors[r]);
      auto c = view.candidatesAt(p);
      std::size_t unpicked = 0;
      for (const auto& x : c) unpicked += !model.subjectPicked(x.index);
      if (c.size() >= 3 && unpicked == c.size() && c.size() > best.size()) {
        best = c;
        spot = p;
      }
    }
    ASSERT_GE(best.size(), 3u) << "no cluster of 3 unpicked markers in view";
    moveTo(gl, QPointF(spot));
    ASSERT_EQ(model.hoveredRow(), best[0].index);
    const std::size_t k = best.size() - 1;  // the farthest of the cluster: not the click's choice
    for (std::size_t t = 0; t < k; ++t) QTest::keyClick(gl, Qt::Key_Tab);
    ASSERT_EQ(model.hoveredRow(), best[k].index);
    QTest::keyClick(gl, Qt::Key_Space);
    ASSERT_TRUE(model.subjectPicked(best[k].index));
    want.push_back({Stored::kSelect, id(best[k].index)});
    ++cluster_picks;
  };

  for (int round = 0; round < 4; ++round) {
    pickByClicks(22);
    pickInCluster();
    if (HasFatalFailure()) return;
  }
  pickByClicks(kNa - 4 * 23);
  if (HasFatalFailure()) return;
  ASSERT_EQ(selection.pickedCount(), kNa);
  EXPECT_TRUE(panel.confirmButton()->isEnabled());
  EXPECT_EQ(cluster_picks, 4);

  // Unpick the last picked (its outline is drawn now; a click on its marker unpicks it).
  const int last = model.subjectPickRows().back();
  const auto anchor = view.visibleAnchors()[static_cast<std::size_t>(last)];
  ASSERT_FALSE(anchor.hasNaN());
  const QPoint p = rounded(anchor);
  if (view.pickAt(p).index == last) {
    moveTo(gl, p);
    QTest::mouseClick(gl, Qt::LeftButton, Qt::NoModifier, p);
  } else {
    // A cluster pick: Tab back to it.
    moveTo(gl, p);
    const auto c = view.candidatesAt(p);
    const auto it =
        std::find_if(c.begin(), c.end(), [&](const PickResult& r) { return r.index == last; });
    ASSERT_NE(it, c.end());
    for (auto k = c.begin(); k != it; ++k) QTest::keyClick(gl, Qt::Key_Tab);
    QTest::keyClick(gl, Qt::Key_Space);
  }
  ASSERT_FALSE(model.subjectPicked(last));
  want.push_back({Stored::kDeselect, id(last)});
  EXPECT_FALSE(panel.confirmButton()->isEnabled());
  // Z undoes (the unpick), the Redo button redoes it (the store records the action again).
  QTest::keyClick(gl, Qt::Key_Z);
  ASSERT_TRUE(model.subjectPicked(last));
  want.push_back({Stored::kUndo, id(last)});  // with the grasp it re-picks
  QTest::mouseClick(panel.redoButton(), Qt::LeftButton);
  ASSERT_FALSE(model.subjectPicked(last));
  want.push_back({Stored::kDeselect, id(last)});
  pickByClicks(1);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(panel.confirmButton()->isEnabled());
  QTest::mouseClick(panel.confirmButton(), Qt::LeftButton);  // the review, then its Confirm
  QTest::mouseClick(panel.reviewConfirmButton(), Qt::LeftButton);

  EXPECT_TRUE(failures.empty()) << failures.front();
  EXPECT_EQ(trial.store->subjectEvents(trial.id), want);
  std::vector<int> human;
  for (const auto& s : trial.store->selections(trial.id)) {
    if (s.condition == "human") human = s.grasp_ids;
  }
  std::vector<int> shown = model.subjectPickIds();
  std::sort(shown.begin(), shown.end());
  std::sort(human.begin(), human.end());
  EXPECT_EQ(human, shown);
  EXPECT_EQ(static_cast<int>(human.size()), kNa);
  EXPECT_EQ(trial.store->trial(trial.id).step, study::TrialStep::kExecute);
  std::cout << "subject task: " << clicks << " clicks, " << cluster_picks
            << " cluster picks by Tab, " << want.size() << " events in the store\n";
}

}  // namespace
}  // namespace palpate::widgets

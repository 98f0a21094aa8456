// The subject's task: pick exactly n_a, undo / redo, confirm; every action is an event, in order.
// The first tests drive SubjectSelection directly (no GL); the last one is the whole flow by
// synthetic clicks on glyphs in the 3D view and on the panel's buttons (needs Xvfb).

#include <gtest/gtest.h>
#include <QApplication>
#include <QPushButton>
#include <QTest>
#include <QUndoStack>

#include "palpate/core/error.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using K = SubjectEventKind;

struct Recorded {
  K kind;
  int grasp_id;
  bool picked;
  std::vector<int> picks;
};

struct Recorder {
  std::vector<Recorded> events;
  std::vector<SubjectEvent> raw;
  explicit Recorder(SubjectSelection& s) {
    QObject::connect(&s, &SubjectSelection::event, [this](const SubjectEvent& e) {
      events.push_back({e.kind, e.grasp_id, e.picked, e.picks});
      raw.push_back(e);
    });
  }
};

bool operator==(const Recorded& a, const Recorded& b) {
  return a.kind == b.kind && a.grasp_id == b.grasp_id && a.picked == b.picked && a.picks == b.picks;
}
std::ostream& operator<<(std::ostream& os, const Recorded& r) {
  os << toString(r.kind) << " " << r.grasp_id << (r.picked ? " picked [" : " unpicked [");
  for (int id : r.picks) os << id << " ";
  return os << "]";
}

std::vector<Grasp> pool(int n) {
  std::vector<Grasp> out;
  for (int i = 0; i < n; ++i) {
    Grasp g;
    g.id = 10 + i;
    g.width = 0.03;
    g.frame.translation() = Eigen::Vector3d(0.02 * i, 0, 0);
    out.push_back(g);
  }
  return out;
}

TEST(SubjectSelection, EventsAreExactlyTheActionsInOrder) {
  GraspListModel model;
  model.setGrasps(pool(8));
  SubjectSelection s(&model);
  Recorder rec(s);
  s.begin(3);
  EXPECT_TRUE(s.toggle(0));
  EXPECT_TRUE(s.toggle(5));
  EXPECT_FALSE(s.canConfirm());
  EXPECT_TRUE(s.toggle(2));
  EXPECT_TRUE(s.canConfirm());
  EXPECT_TRUE(s.toggle(5));  // unpick
  EXPECT_FALSE(s.canConfirm());
  EXPECT_TRUE(s.undo());  // 5 picked again
  EXPECT_TRUE(s.undo());  // 2 unpicked
  EXPECT_TRUE(s.redo());  // 2 picked
  EXPECT_TRUE(s.confirm());
  const std::vector<Recorded> want = {
      {K::kSelect, 10, true, {10}},         {K::kSelect, 15, true, {10, 15}},
      {K::kSelect, 12, true, {10, 15, 12}}, {K::kDeselect, 15, false, {10, 12}},
      {K::kUndo, 15, true, {10, 12, 15}},   {K::kUndo, 12, false, {10, 15}},
      {K::kRedo, 12, true, {10, 15, 12}},   {K::kConfirm, -1, false, {10, 15, 12}},
  };
  EXPECT_EQ(rec.events, want);
}

TEST(SubjectSelection, RefusesAPickBeyondNaAndConfirmAtNaMinusOne) {
  GraspListModel model;
  model.setGrasps(pool(5));
  SubjectSelection s(&model);
  Recorder rec(s);
  QStringList refusals;
  QObject::connect(&s, &SubjectSelection::refused,
                   [&refusals](const QString& r) { refusals << r; });
  s.begin(2);
  s.toggle(0);
  EXPECT_FALSE(s.confirm());  // 1 of 2
  s.toggle(1);
  EXPECT_FALSE(s.toggle(3));  // would be 3 of 2
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{10, 11}));
  EXPECT_EQ(rec.events.size(), 2u);  // refusals are not events
  EXPECT_EQ(refusals.size(), 2);
  EXPECT_TRUE(s.confirm());
  EXPECT_FALSE(s.toggle(0));  // locked after confirm
  EXPECT_FALSE(s.undo());
  s.recordViewChange(CameraPose{});  // not recorded after confirm
  EXPECT_EQ(rec.events.size(), 3u);
}

TEST(SubjectSelection, BeginRejectsImpossibleTargets) {
  GraspListModel model;
  model.setGrasps(pool(3));
  SubjectSelection s(&model);
  EXPECT_THROW(s.begin(0), Error);
  EXPECT_THROW(s.begin(4), Error);
  EXPECT_FALSE(s.toggle(0));  // not begun
}

TEST(SubjectSelection, ViewChangesCarryTheCameraAndLaterEventsKeepIt) {
  GraspListModel model;
  model.setGrasps(pool(3));
  SubjectSelection s(&model);
  Recorder rec(s);
  s.begin(1);
  CameraPose cam;
  cam.position = Eigen::Vector3d(1, 2, 3);
  s.recordViewChange(cam);
  s.toggle(1);
  ASSERT_EQ(rec.raw.size(), 2u);
  EXPECT_EQ(rec.raw[0].kind, K::kViewChange);
  EXPECT_TRUE(rec.raw[0].camera.approx(cam));
  EXPECT_TRUE(rec.raw[1].camera.approx(cam));
}

TEST(SubjectPanel, ConfirmIsEnabledOnlyWithExactlyNaPicks) {
  GraspListModel model;
  model.setGrasps(pool(6));
  SubjectSelection s(&model);
  SubjectPanel panel(&s);
  s.begin(3);
  EXPECT_EQ(panel.countText(), "Picked 0 of 3");
  s.toggle(0);
  s.toggle(1);
  EXPECT_FALSE(panel.confirmButton()->isEnabled());
  s.toggle(2);
  EXPECT_TRUE(panel.confirmButton()->isEnabled());
  EXPECT_EQ(panel.countText(), "Picked 3 of 3");
  EXPECT_TRUE(panel.undoButton()->isEnabled());
  EXPECT_FALSE(panel.redoButton()->isEnabled());
}

// The whole flow through the GUI: clicks on the glyphs' projected centres, the panel's buttons.
TEST(SubjectFlow, SyntheticClicksProduceExactlyTheseEventsInOrder) {
  PALPATE_REQUIRE_DISPLAY();
  GraspListModel model;
  SubjectSelection selection(&model);
  CloudView view(&model);
  SubjectPanel panel(&selection);
  QObject::connect(&view, &CloudView::glyphClicked, &selection, &SubjectSelection::toggle);
  QObject::connect(&view, &CloudView::viewChanged, &selection, &SubjectSelection::recordViewChange);
  Recorder rec(selection);
  view.resize(640, 480);
  view.show();
  panel.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
  ASSERT_TRUE(view.glAvailable()) << view.unavailableReason().toStdString();
  const CloudPtr cloud = palpate::testing::sphereCloud(3000);
  view.setCloud(cloud);
  model.setGrasps(syntheticGlyphPool(*cloud, 40, 11).grasps);
  view.setOverlayVisible(Overlay::kAlgorithmPicks, false);  // subject mode
  const int n_a = 3;
  selection.begin(n_a);

  view.render();
  const auto anchors = view.visibleAnchors();
  auto pixel = [&](int row) {
    const Eigen::Vector2d& c = anchors[static_cast<std::size_t>(row)];
    return QPoint(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
  };
  auto clickGlyph = [&](int row) {
    QTest::mouseClick(view.renderWidget(), Qt::LeftButton, Qt::NoModifier, pixel(row));
  };
  // Rows whose visible marker wins its integer pixel by a margin, so clicks are unambiguous.
  std::vector<int> rows;
  for (int r = 0; r < model.rowCount() && rows.size() < 3; ++r) {
    if (anchors[static_cast<std::size_t>(r)].hasNaN()) continue;
    const auto c = view.candidatesAt(pixel(r));
    if (!c.empty() && c[0].index == r && (c.size() == 1 || c[1].distance_px > c[0].distance_px + 2.0)) {
      rows.push_back(r);
    }
  }
  ASSERT_EQ(rows.size(), 3u);
  const int a = model.grasps()[rows[0]].id, b = model.grasps()[rows[1]].id,
            c = model.grasps()[rows[2]].id;

  clickGlyph(rows[0]);
  clickGlyph(rows[1]);
  EXPECT_FALSE(panel.confirmButton()->isEnabled());  // n_a - 1 picks
  clickGlyph(rows[2]);
  EXPECT_TRUE(panel.confirmButton()->isEnabled());
  clickGlyph(rows[2]);  // unpick
  EXPECT_FALSE(panel.confirmButton()->isEnabled());
  QTest::mouseClick(panel.undoButton(), Qt::LeftButton);
  EXPECT_TRUE(panel.confirmButton()->isEnabled());
  QTest::mouseClick(panel.confirmButton(), Qt::LeftButton);  // opens the review
  EXPECT_TRUE(panel.reviewing());
  QTest::mouseClick(panel.reviewConfirmButton(), Qt::LeftButton);
  EXPECT_FALSE(panel.confirmButton()->isEnabled());

  const std::vector<Recorded> want = {
      {K::kSelect, a, true, {a}},       {K::kSelect, b, true, {a, b}},
      {K::kSelect, c, true, {a, b, c}}, {K::kDeselect, c, false, {a, b}},
      {K::kUndo, c, true, {a, b, c}},   {K::kConfirm, -1, false, {a, b, c}},
  };
  EXPECT_EQ(rec.events, want);
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{a, b, c}));
}

}  // namespace
}  // namespace palpate::widgets

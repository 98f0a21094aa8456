// The subject's task panel (pick list with Remove and hover, the review before Confirm, Reset
// view, fixed size), the selection's restore after a restart, and the operator's results at a
// laptop's size: pad images with a colour scale, Table I of every condition, Fig. 7's labels.

#include <qcustomplot.h>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTest>
#include <QUndoStack>
#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/widgets/comparison_plots.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/pad_view.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/study_results.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"

namespace palpate::widgets {
namespace {

using K = SubjectEventKind;

std::vector<Grasp> pool(int n) {
  std::vector<Grasp> out;
  for (int i = 0; i < n; ++i) {
    Grasp g;
    g.id = 100 + i;
    g.width = 0.03;
    g.frame.translation() = Eigen::Vector3d(0.02 * i, 0, 0);
    out.push_back(g);
  }
  return out;
}

struct Task {
  GraspListModel model;
  SubjectSelection selection{&model};
  SubjectPanel panel{&selection};
  std::vector<SubjectEvent> events;
  explicit Task(int n_a, int pool_size = 8) {
    model.setGrasps(pool(pool_size));
    selection.begin(n_a);
    QObject::connect(&selection, &SubjectSelection::event,
                     [this](const SubjectEvent& e) { events.push_back(e); });
  }
  int confirms() const {
    return static_cast<int>(std::count_if(events.begin(), events.end(), [](const SubjectEvent& e) {
      return e.kind == K::kConfirm;
    }));
  }
};

TEST(SubjectPanel, ConfirmOpensAReviewAndOnlyItsConfirmCommits) {
  Task t(3);
  for (int row : {0, 4, 2}) t.selection.toggle(row);
  ASSERT_TRUE(t.panel.confirmButton()->isEnabled());
  QTest::mouseClick(t.panel.confirmButton(), Qt::LeftButton);
  EXPECT_TRUE(t.panel.reviewing());
  EXPECT_TRUE(t.panel.reviewText().contains("You chose 3 grasps")) << t.panel.reviewText().toStdString();
  EXPECT_EQ(t.confirms(), 0);
  EXPECT_FALSE(t.panel.undoButton()->isEnabled());  // the review is about these picks
  // Back: picking again, nothing committed.
  QTest::mouseClick(t.panel.reviewBackButton(), Qt::LeftButton);
  EXPECT_FALSE(t.panel.reviewing());
  EXPECT_EQ(t.confirms(), 0);
  EXPECT_FALSE(t.selection.confirmed());
  // A pick changed during the review (a click in the view) ends it: Confirm needs n_a again.
  QTest::mouseClick(t.panel.confirmButton(), Qt::LeftButton);
  ASSERT_TRUE(t.panel.reviewing());
  t.selection.toggle(4);
  EXPECT_FALSE(t.panel.reviewing());
  EXPECT_FALSE(t.panel.confirmButton()->isEnabled());
  t.selection.toggle(5);
  QTest::mouseClick(t.panel.confirmButton(), Qt::LeftButton);
  QTest::mouseClick(t.panel.reviewConfirmButton(), Qt::LeftButton);
  EXPECT_EQ(t.confirms(), 1);
  EXPECT_TRUE(t.selection.confirmed());
  EXPECT_FALSE(t.panel.reviewing());
  EXPECT_EQ(t.events.back().picks, (std::vector<int>{100, 102, 105}));
}

TEST(SubjectPanel, PickListRemovesAPickAndHighlightsTheRowUnderThePointer) {
  Task t(4);
  QSignalSpy hovered(&t.panel, &SubjectPanel::graspHovered);
  for (int row : {3, 1, 6}) t.selection.toggle(row);
  EXPECT_EQ(t.panel.listedGrasps(), (std::vector<int>{103, 101, 106}));
  ASSERT_NE(t.panel.removeButton(101), nullptr);
  EXPECT_EQ(t.panel.removeButton(102), nullptr);  // not picked

  QTest::mouseClick(t.panel.removeButton(101), Qt::LeftButton);
  ASSERT_FALSE(t.events.empty());
  EXPECT_EQ(t.events.back().kind, K::kDeselect);
  EXPECT_EQ(t.events.back().grasp_id, 101);
  EXPECT_EQ(t.panel.listedGrasps(), (std::vector<int>{103, 106}));
  EXPECT_EQ(t.panel.countText(), "Picked 2 of 4");
  // Removing is an unpick like any other: Undo brings it back.
  QTest::mouseClick(t.panel.undoButton(), Qt::LeftButton);
  EXPECT_EQ(t.panel.listedGrasps(), (std::vector<int>{103, 106, 101}));

  QEvent enter(QEvent::Enter), leave(QEvent::Leave);
  QApplication::sendEvent(t.panel.pickRow(106), &enter);
  ASSERT_FALSE(hovered.isEmpty());
  EXPECT_EQ(hovered.last().at(0).toInt(), 106);
  QApplication::sendEvent(t.panel.pickRow(106), &leave);
  EXPECT_EQ(hovered.last().at(0).toInt(), -1);
  // After the confirm the list stays, its Remove buttons do not.
  t.selection.toggle(0);
  ASSERT_TRUE(t.selection.confirm());
  EXPECT_FALSE(t.panel.removeButton(103)->isEnabled());
}

TEST(SubjectPanel, ResetViewAsksTheViewAndTextNeverChangesThePanelsSize) {
  Task t(2);
  QSignalSpy reset(&t.panel, &SubjectPanel::resetViewRequested);
  QTest::mouseClick(t.panel.resetViewButton(), Qt::LeftButton);
  EXPECT_EQ(reset.size(), 1);
  t.panel.show();
  QApplication::processEvents();
  const QSize before = t.panel.size();
  const QSize hint = t.panel.minimumSizeHint();
  t.selection.toggle(0);
  t.selection.toggle(1);
  t.selection.toggle(2);  // refused: a message
  t.panel.setNotice("Thank you: your choice is recorded. Please hand the screen back to the "
                    "operator, who will take it from here.");
  QApplication::processEvents();
  EXPECT_EQ(t.panel.size(), before);
  EXPECT_EQ(t.panel.minimumSizeHint(), hint);
}

TEST(RestoreSelection, PicksAndTheUndoRedoHistoryComeBack) {
  GraspListModel model;
  model.setGrasps(pool(6));
  SubjectSelection s(&model);
  s.begin(3);
  study::SubjectHistory h;
  h.done = {{100, true}, {101, true}, {100, false}};
  h.undone = {{102, true}, {103, true}};
  h.picks = {101};
  restoreSelection(s, h, h.picks);
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{101}));
  EXPECT_EQ(s.undoStack()->index(), 3);
  EXPECT_EQ(s.undoStack()->count(), 5);
  ASSERT_TRUE(s.redo());
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{101, 102}));
  ASSERT_TRUE(s.undo());
  ASSERT_TRUE(s.undo());  // the unpick of 100 undone
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{101, 100}));
  // A history that does not lead to the picks: the picks alone, no history.
  s.begin(3);
  h.picks = {104};
  restoreSelection(s, h, h.picks);
  EXPECT_EQ(model.subjectPickIds(), (std::vector<int>{104}));
  EXPECT_FALSE(s.undoStack()->canUndo());
  s.begin(3);
  EXPECT_THROW(restoreSelection(s, {}, {999}), Error);
}

TEST(PadView, ImagesStayAtLeast110x60AndTheScaleIsInPsiAndKpa) {
  PadView pads;
  pads.resize(pads.minimumSize());
  pads.setPressure(Eigen::MatrixXd::Constant(10, 18, 12.0), Eigen::MatrixXd::Zero(10, 18),
                   "Grasp 17 (human, algorithm): a caption long enough to wrap onto a second line");
  for (int pad = 0; pad < 2; ++pad) {
    EXPECT_GE(pads.imageRect(pad).width(), 110) << pad;
    EXPECT_GE(pads.imageRect(pad).height(), 60) << pad;
    EXPECT_TRUE(QRectF(pads.rect()).contains(pads.imageRect(pad))) << pad;
  }
  EXPECT_FALSE(pads.imageRect(0).intersects(pads.imageRect(1)));
  const QRectF scale = pads.scaleRect();
  EXPECT_GT(scale.top(), pads.imageRect(0).bottom());
  EXPECT_LT(scale.bottom() + pads.fontMetrics().lineSpacing(), pads.height() + 1);
  // The scale's colours: the bar runs from the heat map's low end to its high end.
  const QImage shot = pads.grab().toImage();
  const QColor low = shot.pixelColor(static_cast<int>(scale.left()) + 2,
                                     static_cast<int>(scale.center().y()));
  const QColor high = shot.pixelColor(static_cast<int>(scale.right()) - 2,
                                      static_cast<int>(scale.center().y()));
  EXPECT_GT(low.blue(), low.red());
  EXPECT_GT(high.red(), high.blue());
}

TEST(Table1, EveryConditionIsListedWithTheReportsLabel) {
  study::TableOne t;
  t.objects = {{"mug", "mug"}, {"apple", "ap"}};
  t.trials = 2;
  t.conditions = {"algorithm", "random", "top_ranked"};
  study::TableOneCell c;
  c.grasps = 3;
  c.object = "apple";
  c.trial = 2;
  c.condition = "random";
  c.position_error_m = 0.02;
  t.cells.push_back(c);
  const Table1Data d = table1AllConditions(t);
  EXPECT_EQ(d.conditions,
            (std::vector<std::string>{"Ours", "Random from pool", "Top-ranked from pool"}));
  EXPECT_EQ(d.trials(), 2);
  QTableWidget table;
  fillTable1(&table, d);
  EXPECT_EQ(table.rowCount(), 12);  // 2 metrics x 3 conditions x 2 trials
  EXPECT_EQ(table.verticalHeaderItem(0)->text(), "Position error (m), Ours, trial 1");
  EXPECT_EQ(table.verticalHeaderItem(3)->text(), "Position error (m), Random from pool, trial 2");
  EXPECT_EQ(table.item(3, 1)->text(), "0.0200");
  EXPECT_EQ(table.verticalHeaderItem(11)->text(),
            "Orientation error (phi, rad), Top-ranked from pool, trial 2");
  Table1Data ragged = d;
  ragged.position_error_m.pop_back();
  ragged.orientation_error_phi.pop_back();
  EXPECT_THROW(validateTable1(ragged), Error);
}

TEST(Fig7, ManyObjectNamesAreSlantedAndTheAxisLabelsAreShort) {
  Fig7Data d;
  d.cosine = {{0.7, 0.1}};
  d.objects = {"mc", "cbox", "tsc", "mb", "tfc", "ap", "box", "kb", "le", "ob", "pc"};
  d.human_entropy = {std::vector<MeanSe>(d.objects.size(), {2.0, 0.1})};
  d.algorithm_entropy = d.human_entropy;
  QCustomPlot narrow;
  narrow.setMinimumWidth(320);
  narrow.resize(320, 240);
  plotEntropy(&narrow, d, 0);
  EXPECT_NE(narrow.xAxis->tickLabelRotation(), 0.0);
  EXPECT_EQ(narrow.yAxis->label(), "Entropy (bits)");
  d.objects = {"mug", "ap"};
  d.human_entropy = {std::vector<MeanSe>(2, {2.0, 0.1})};
  d.algorithm_entropy = d.human_entropy;
  plotEntropy(&narrow, d, 0);
  EXPECT_EQ(narrow.xAxis->tickLabelRotation(), 0.0);
  // The y label fits the plot's height (it used to be clipped).
  const QFontMetrics fm(narrow.yAxis->labelFont());
  EXPECT_LT(fm.horizontalAdvance(narrow.yAxis->label()), 240 - 80);
}

}  // namespace
}  // namespace palpate::widgets

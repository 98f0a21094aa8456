// The operator's probe inspector over a real session store on the fake backend: a finished
// trial's executed grasps by condition, a clicked row's pads, contact taxels and caption against
// the store and the metric rows, another trial without probes, and the live list while the
// conditions execute.

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <QApplication>
#include <QGroupBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QTest>
#include <QTreeWidget>

#include "palpate/core/error.h"
#include "palpate/study/analysis.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/pad_view.h"
#include "palpate/widgets/probe_inspector.h"
#include "palpate/widgets/study_controller.h"
#include "study_test_util.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::makeStudy;
using palpate::testing::TempDir;

constexpr int kJobMs = 120000;  // generous: the machine is shared

bool sameImage(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.array() == b.array() || (a.array().isNaN() && b.array().isNaN())).all();
}

// Runs a trial up to the subject and confirms the first n_a pool grasps (the workflow directly,
// on this thread: nothing else runs).
void confirmFirstPicks(StudyController& c, std::int64_t trial) {
  ASSERT_TRUE(c.workflow().runToSubject(trial));
  const study::OperatorScene s = c.workflow().scene(trial, false);
  for (int i = 0; i < s.n_a; ++i) {
    study::SubjectAction a;
    a.kind = study::SubjectEventKind::kSelect;
    a.grasp_id = s.pool.grasps.at(i).id;
    c.workflow().apply(trial, a);
  }
  study::SubjectAction confirm;
  confirm.kind = study::SubjectEventKind::kConfirm;
  c.workflow().apply(trial, confirm);
}

std::vector<int> selectionOf(StudyController& c, std::int64_t trial, const std::string& name) {
  for (const auto& s : c.store().selections(trial)) {
    if (s.condition == name) return s.grasp_ids;
  }
  return {};
}

QTreeWidgetItem* groupItem(QTreeWidget* tree, const QString& label) {
  for (int i = 0; i < tree->topLevelItemCount(); ++i) {
    if (tree->topLevelItem(i)->text(0).startsWith(label + ":")) return tree->topLevelItem(i);
  }
  return nullptr;
}

TEST(ProbeInspector, FinishedTrialShowsItsProbesByConditionAndAClickedOne) {
  TempDir dir;
  auto c = makeStudy(dir, 0.0, /*objects=*/2);
  const std::int64_t trial = c->trials().at(0).id;
  const std::int64_t other = c->trials().at(1).id;
  confirmFirstPicks(*c, trial);
  ASSERT_TRUE(c->workflow().execute(trial));
  ASSERT_EQ(c->store().trial(trial).status, study::TrialStatus::kDone);

  // The controller's probed() signals of that execution are still queued: they reach the panel
  // after it has read the finished trial, which must keep the store's rows.
  OperatorPanel panel(c.get());
  panel.resize(520, 900);
  panel.show();
  panel.selectTrial(trial);
  QApplication::processEvents();
  auto* box = panel.findChild<QGroupBox*>("padsBox");
  ASSERT_NE(box, nullptr);
  EXPECT_FALSE(box->title().contains("last probe"));
  QTreeWidget* tree = panel.probeInspector()->tree();

  // One group per set, in order: the participant's picks, then the study's conditions.
  ASSERT_EQ(tree->topLevelItemCount(), 3);
  const std::vector<std::pair<QString, std::string>> groups = {
      {"Human", "human"}, {"Ours", "algorithm"}, {"Random from pool", "random"}};
  std::map<int, study::ProbeResult> stored;
  for (const auto& p : c->store().probes(trial)) stored[p.grasp_id] = p;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    QTreeWidgetItem* item = tree->topLevelItem(static_cast<int>(g));
    EXPECT_TRUE(item->text(0).startsWith(groups[g].first + ":")) << item->text(0).toStdString();
    const std::vector<int> set = selectionOf(*c, trial, groups[g].second);
    ASSERT_FALSE(set.empty());
    // Every grasp of a finished trial's set was executed: one row each, in the set's order.
    ASSERT_EQ(item->childCount(), static_cast<int>(set.size())) << groups[g].second;
    for (int i = 0; i < item->childCount(); ++i) {
      EXPECT_EQ(item->child(i)->text(0).toInt(), set[i]);
      EXPECT_TRUE(stored.count(set[i]));
      EXPECT_EQ(item->child(i)->text(1), stored[set[i]].ok ? "ok" : item->child(i)->text(1));
    }
  }

  // Click the last random-control row (not the one shown first).
  QTreeWidgetItem* random = groupItem(tree, "Random from pool");
  ASSERT_NE(random, nullptr);
  QTreeWidgetItem* row = random->child(random->childCount() - 1);
  const int id = row->text(0).toInt();
  tree->scrollToItem(row);
  QApplication::processEvents();
  const QRect rect = tree->visualItemRect(row);
  ASSERT_TRUE(rect.isValid());
  QSignalSpy shown(panel.probeInspector(), &ProbeInspector::probeShown);
  QTest::mouseClick(tree->viewport(), Qt::LeftButton, {}, rect.center());
  ASSERT_EQ(shown.size(), 1);
  EXPECT_EQ(shown.at(0).at(0).toInt(), id);
  EXPECT_EQ(panel.probeInspector()->shownGrasp(), id);

  // The pad view shows that probe: its images, its contact taxels, a caption with the grasp, the
  // entropy and the matched pair's id and cosine from the metric rows.
  const study::ProbeResult& p = stored.at(id);
  PadView* pads = panel.padView();
  const PadGeometry geometry;
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(sameImage(pads->pressure(k), p.pads[k].pressure_kpa)) << "pad " << k;
    std::set<std::pair<int, int>> want;
    for (const auto& point : p.pads[k].contact_points) {
      const auto t = PadView::taxelOf(point, geometry);
      ASSERT_GE(t[0], 0);
      // The taxel's centre is where the contact point sits in the pad's plane.
      const Eigen::Vector2d centre = geometry.taxelCentre(t[0], t[1]);
      EXPECT_LT((centre - point.head<2>()).norm(), 0.5 * geometry.pitchX());
      want.insert({t[0], t[1]});
    }
    EXPECT_EQ(static_cast<std::size_t>(pads->contacts(k).count()), want.size());
    for (const auto& [r, col] : want) EXPECT_TRUE(pads->contacts(k)(r, col));
  }
  const QString caption = pads->caption();
  EXPECT_TRUE(caption.contains(QString("Grasp %1 ").arg(id))) << caption.toStdString();
  study::AnalysisOptions ao;
  ao.include_pilot = ao.include_scripted = true;
  const auto records = study::loadMetricRecords(c->store());
  const auto m = std::find_if(records.begin(), records.end(), [&](const study::MetricRecord& r) {
    return r.condition == "random" && r.grasp_id == id;
  });
  ASSERT_NE(m, records.end());
  if (std::isfinite(m->entropy_bits)) {
    EXPECT_TRUE(caption.contains(QString("entropy %1 bits").arg(m->entropy_bits, 0, 'f', 3)))
        << caption.toStdString();
    EXPECT_EQ(row->text(2), QString::number(m->entropy_bits, 'f', 2));
  } else {
    EXPECT_TRUE(caption.contains("entropy missing: " + QString::fromStdString(m->missing_reason)))
        << caption.toStdString();
  }
  const QString pair = QString("participant grasp %1, cosine ").arg(m->human_grasp_id);
  if (std::isfinite(m->cosine_similarity)) {
    EXPECT_TRUE(caption.contains(pair + QString::number(m->cosine_similarity, 'f', 3)))
        << caption.toStdString();
    EXPECT_EQ(row->text(3), QString::number(m->cosine_similarity, 'f', 3));
  } else {
    EXPECT_TRUE(caption.contains(pair + "missing: " + QString::fromStdString(m->missing_reason)))
        << caption.toStdString();
  }

  // Another trial, not run: says so plainly.
  panel.selectTrial(other);
  QApplication::processEvents();
  EXPECT_TRUE(panel.probeInspector()->probes().empty());
  EXPECT_EQ(pads->caption(), "No probes executed yet for this trial");
  ASSERT_EQ(tree->topLevelItemCount(), 1);
  EXPECT_EQ(tree->topLevelItem(0)->text(0), "No probes executed yet for this trial");
  // And back: the list again.
  panel.selectTrial(trial);
  EXPECT_EQ(tree->topLevelItemCount(), 3);
  EXPECT_EQ(panel.probeInspector()->probes().probes, stored.size());
}

// While the conditions execute, every probe is added to the list as it arrives and shown; when
// the trial is done the list is the store's.
TEST(ProbeInspector, ProbesAppearLiveWhileTheConditionsExecute) {
  TempDir dir;
  auto c = makeStudy(dir);
  const std::int64_t trial = c->trials().at(0).id;
  confirmFirstPicks(*c, trial);
  OperatorPanel panel(c.get());
  panel.selectTrial(trial);
  ProbeInspector* inspector = panel.probeInspector();
  EXPECT_TRUE(inspector->probes().empty());
  EXPECT_EQ(panel.padView()->caption(), "No probes executed yet for this trial");
  std::vector<std::size_t> listed;
  std::vector<bool> shown_is_probe;
  // Connected after the panel's own slot: it has run when this one runs.
  QObject::connect(
      c.get(), &StudyController::probed, &panel, [&](const study::ProbeResult& r, int, int) {
        listed.push_back(inspector->probes().probes);
        shown_is_probe.push_back(inspector->shownGrasp() == r.grasp_id &&
                                 sameImage(panel.padView()->pressure(0), r.pads[0].pressure_kpa));
      });
  QSignalSpy done(c.get(), &StudyController::finished);
  QTest::mouseClick(panel.executeButton(), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return !done.isEmpty(); }, kJobMs));
  const std::size_t n = c->store().probes(trial).size();
  ASSERT_EQ(listed.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(listed[i], i + 1) << "after probe " << i + 1;
    EXPECT_TRUE(shown_is_probe[i]) << "probe " << i + 1;
  }
  // Done: reloaded from the store, with the metrics' pairs.
  EXPECT_TRUE(inspector->probes().metrics);
  EXPECT_EQ(inspector->probes().probes, n);
  for (const auto& g : inspector->probes().groups) {
    EXPECT_EQ(g.rows.size(), g.grasp_ids.size()) << g.condition;
    if (g.condition == "human") continue;
    for (const auto& r : g.rows) EXPECT_EQ(r.pairs.size(), 1u) << g.condition << " " << r.grasp_id;
  }
}

TEST(PadView, ShowsAStoredProbeWithNoReadingTaxelsAndItsContacts) {
  PadView pads;
  ProbeObservation p;
  p.grasp_id = 4;
  const PadGeometry g;
  p.pads[0].pressure_kpa(2, 5) = 12.0;
  p.pads[0].pressure_kpa(0, 0) = std::nan("");  // a dead taxel: allowed in a stored probe
  const Eigen::Vector2d c = g.taxelCentre(2, 5);
  p.pads[0].contact_points.emplace_back(c.x(), c.y(), -0.001);
  p.pads[1].contact_points.emplace_back(1.0, 0.0, 0.0);  // off the pad: not marked
  pads.setProbe(p, "grasp 4");
  EXPECT_EQ(pads.caption(), "grasp 4");
  EXPECT_EQ(pads.contacts(0).count(), 1);
  EXPECT_TRUE(pads.contacts(0)(2, 5));
  EXPECT_EQ(pads.contacts(1).count(), 0);
  EXPECT_TRUE(std::isnan(pads.pressure(0)(0, 0)));
  pads.resize(400, 180);
  const QImage shot = pads.grab().toImage();
  EXPECT_GT(palpate::testing::distinctColours(shot), 3u);
  p.pads[1].pressure_kpa = Eigen::MatrixXd::Zero(18, 10);
  EXPECT_THROW(pads.setProbe(p), Error);
  pads.clear("No probes executed yet for this trial");
  EXPECT_EQ(pads.contacts(0).count(), 0);
}

}  // namespace
}  // namespace palpate::widgets

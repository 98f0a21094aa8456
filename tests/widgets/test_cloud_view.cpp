// The interactive 3D view: it renders, its projection is VTK's, a click on a glyph's projected
// centre picks that glyph among 500, hover highlights. Needs an X display (Xvfb).

#include <algorithm>
#include <iostream>

#include <gtest/gtest.h>
#include <QApplication>
#include <QSignalSpy>
#include <QTest>

#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/gl_support.h"
#include "palpate/widgets/grasp_list_model.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::sphereCloud;

struct ShownView {
  GraspListModel model;
  std::unique_ptr<CloudView> view;
  explicit ShownView(std::size_t grasps, int w = 800, int h = 600) {
    view = std::make_unique<CloudView>(&model);
    view->resize(w, h);
    view->show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(view.get()));
    const CloudPtr cloud = sphereCloud(4000);
    view->setCloud(cloud);
    if (grasps > 0) model.setGrasps(syntheticGlyphPool(*cloud, grasps, 7).grasps);
    view->setStandardView(StandardView::kIsometric);
    QApplication::processEvents();
  }
};

TEST(CloudView, RendersTheCloudNotABlankFrame) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(0);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  const QImage frame = s.view->grabFrame();
  ASSERT_FALSE(frame.isNull());
  EXPECT_EQ(frame.width(), s.view->renderWidget()->width());
  // The background is one colour; the sphere's colour gradient adds hundreds.
  EXPECT_GT(palpate::testing::distinctColours(frame), 100u);
}

// The interactive view's depth cue: a sphere of one colour is drawn in many shades (lit through
// its normals by the headlight: brightest where it faces the camera), and in one without it.
TEST(CloudView, ShadesTheSurfaceThroughItsNormals) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(0);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  EXPECT_TRUE(s.view->scene()->surfaceShading());
  // The points' shading (a surface, the default style, is always lit).
  s.view->setObjectStyle(ObjectStyle::kPoints);
  for (const bool own_normals : {true, false}) {
    const CloudPtr cloud = sphereCloud(6000);
    for (PointT& p : *cloud) {
      p.r = p.g = p.b = 200;
      if (!own_normals) p.normal_x = p.normal_y = p.normal_z = 0.0f;  // estimated instead
    }
    s.view->setCloud(cloud);
    s.view->setStandardView(StandardView::kFront);
    const QImage shaded = s.view->grabFrame();
    const QRgb centre = shaded.pixel(shaded.width() / 2, shaded.height() / 2);
    EXPECT_GT(palpate::testing::distinctColours(shaded), 20u) << own_normals;
    // Facing the camera, the centre is lit about fully; the rim facing sideways much less.
    EXPECT_GE(qGray(centre), 170) << own_normals;
    s.view->scene()->setSurfaceShading(false);
    s.view->render();
    const QImage flat = s.view->grabFrame();
    EXPECT_LE(palpate::testing::distinctColours(flat), 3u) << own_normals;
    EXPECT_EQ(qGray(flat.pixel(flat.width() / 2, flat.height() / 2)), 200) << own_normals;
    s.view->scene()->setSurfaceShading(true);
  }
}

// On a CPU rasterizer (Xvfb's Mesa llvmpipe here) the view's frame is drawn without
// multisampling, which made each frame of the subject view four times slower (bench_picking).
TEST(CloudView, DrawsWithoutMultisamplingOnACpuRasterizer) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(0);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  const GlSupport gl = probeOpenGl();
  EXPECT_FALSE(gl.renderer.isEmpty());
  if (gl.software) {
    EXPECT_EQ(s.view->frameSamples(), 0) << gl.renderer.toStdString();
  } else {
    EXPECT_GT(s.view->frameSamples(), 0) << gl.renderer.toStdString();
  }
  const QImage frame = s.view->grabFrame();
  EXPECT_GT(palpate::testing::distinctColours(frame), 100u);
}

}  // namespace
}  // namespace palpate::widgets

namespace palpate::widgets {
namespace {

// Sends a press + release at an exact (sub-pixel) position, as a real click at that spot.
void clickAt(QWidget* w, const QPointF& p) {
  QMouseEvent press(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(w, &press);
  QMouseEvent release(QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(w, &release);
}

void moveTo(QWidget* w, const QPointF& p, Qt::MouseButtons buttons = Qt::NoButton) {
  QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, buttons, Qt::NoModifier);
  QApplication::sendEvent(w, &move);
}

std::size_t countColour(const QImage& img, QRgb want, int tol) {
  std::size_t n = 0;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const QRgb c = img.pixel(x, y);
      if (std::abs(qRed(c) - qRed(want)) <= tol && std::abs(qGreen(c) - qGreen(want)) <= tol &&
          std::abs(qBlue(c) - qBlue(want)) <= tol) {
        ++n;
      }
    }
  }
  return n;
}

TEST(CloudView, ProjectionAgreesWithVtkWorldToDisplay) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(50);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  s.view->render();
  const ViewProjection proj = s.view->projection();
  EXPECT_EQ(proj.width, s.view->renderWidget()->width());
  for (const GlyphShape& g : s.view->scene()->glyphShapes()) {
    Eigen::Vector2d px;
    double depth = 0;
    ASSERT_TRUE(proj.project(g.handle, px, depth));
    const Eigen::Vector2d vtk = s.view->scene()->vtkWorldToDisplay(g.handle);
    EXPECT_NEAR(px.x(), vtk.x(), 1e-6);
    EXPECT_NEAR(px.y(), proj.height - vtk.y(), 1e-6);  // VTK's display origin is bottom-left
  }
}

// Rows whose marker has a visible part that picks that row alone (no other marker within 1 px).
std::vector<std::pair<int, Eigen::Vector2d>> clearAnchors(const CloudView& view) {
  std::vector<std::pair<int, Eigen::Vector2d>> out;
  const auto anchors = view.visibleAnchors();
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    if (anchors[i].hasNaN()) continue;
    const auto c = view.candidatesAt(QPointF(anchors[i].x(), anchors[i].y()));
    if (!c.empty() && c[0].index == static_cast<int>(i) &&
        (c.size() == 1 || c[1].distance_px > 1.0)) {
      out.push_back({static_cast<int>(i), anchors[i]});
    }
  }
  return out;
}

TEST(CloudView, AClickOnEachVisibleMarkerPicksItOrTabReachesItAmong500) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(500, 480, 360);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  ASSERT_EQ(s.model.rowCount(), 500);
  s.view->render();
  QWidget* w = s.view->renderWidget();
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  const auto anchors = s.view->visibleAnchors();
  int visible = 0, wrong = 0, shared = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d& c = anchors[static_cast<std::size_t>(i)];
    if (c.hasNaN()) continue;
    // The view is framed on the object, so a marker sticking out may be outside the widget.
    if (!(c.x() >= 0 && c.y() >= 0 && c.x() < w->width() && c.y() < w->height())) continue;
    ++visible;
    const auto cand = s.view->candidatesAt(QPointF(c.x(), c.y()));
    const auto self =
        std::find_if(cand.begin(), cand.end(), [i](const PickResult& r) { return r.index == i; });
    ASSERT_NE(self, cand.end()) << "marker " << i << " is not a candidate where it is drawn";
    clicked.clear();
    clickAt(w, QPointF(c.x(), c.y()));
    ASSERT_EQ(clicked.count(), 1) << "glyph " << i;
    const int got = clicked.at(0).at(0).toInt();
    // The click takes the first candidate: markers with a visible contact come first, so a
    // far-side marker seen only by its stem yields to a front one within reach (Tab reaches it).
    if (got != cand[0].index) ++wrong;
    if (cand[0].index != i) {
      ++shared;
    } else if (cand.size() > 1 && cand[1].distance_px <= self->distance_px) {
      ++shared;  // another marker crosses the same pixel
    }
  }
  // A sphere hides about half of a pool spread over it; the rest is in view and clickable.
  EXPECT_GT(visible, 200);
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(shared, visible / 2);
}

TEST(CloudView, TabCyclesTheMarkersUnderTheCursorAndSpacePicksTheHighlightedOne) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(500, 480, 360);
  s.view->render();
  QWidget* w = s.view->renderWidget();
  // The spot with the most candidates (a dense cluster).
  const auto anchors = s.view->visibleAnchors();
  QPointF spot;
  std::vector<PickResult> best;
  for (const auto& a : anchors) {
    if (a.hasNaN()) continue;
    const auto c = s.view->candidatesAt(QPointF(a.x(), a.y()));
    if (c.size() > best.size()) {
      best = c;
      spot = QPointF(a.x(), a.y());
    }
  }
  ASSERT_GE(best.size(), 3u) << "no cluster of 3 markers in this view";
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  QSignalSpy cycled(s.view.get(), &CloudView::cycleChanged);
  moveTo(w, spot);
  const int m = static_cast<int>(best.size());
  EXPECT_EQ(s.model.hoveredRow(), best[0].index);
  EXPECT_EQ(s.view->cycleText(), QString("1 of %1").arg(m));
  ASSERT_GE(cycled.count(), 1);
  EXPECT_EQ(cycled.last().at(2).toString(), QString("1 of %1").arg(m));
  w->setFocus();
  for (int k = 1; k < m; ++k) {
    QTest::keyClick(w, Qt::Key_Tab);
    EXPECT_EQ(s.model.hoveredRow(), best[static_cast<std::size_t>(k)].index) << "Tab " << k;
    EXPECT_EQ(s.view->cycleText(), QString("%1 of %2").arg(k + 1).arg(m));
  }
  // At the last mark Tab stays there (no silent wrap to the first), and so does Shift+Tab at the
  // first.
  QTest::keyClick(w, Qt::Key_Tab);
  EXPECT_EQ(s.model.hoveredRow(), best.back().index);
  EXPECT_EQ(s.view->cycleText(), QString("%1 of %1").arg(m));
  QTest::keyClick(w, Qt::Key_Tab, Qt::ShiftModifier);
  const int second_last = best[static_cast<std::size_t>(m - 2)].index;
  EXPECT_EQ(s.model.hoveredRow(), second_last);
  QTest::keyClick(w, Qt::Key_Space);
  ASSERT_EQ(clicked.count(), 1);
  EXPECT_EQ(clicked.at(0).at(0).toInt(), second_last);
  // A click at the same spot also takes the highlighted marker, not the nearest.
  clickAt(w, spot);
  ASSERT_EQ(clicked.count(), 2);
  EXPECT_EQ(clicked.at(1).at(0).toInt(), second_last);
  for (int k = 0; k < m + 2; ++k) QTest::keyClick(w, Qt::Key_Tab, Qt::ShiftModifier);
  EXPECT_EQ(s.model.hoveredRow(), best[0].index);
  EXPECT_EQ(s.view->cycleText(), QString("1 of %1").arg(m));
  // Moving the mouse ends the cycle: the nearest again.
  QTest::keyClick(w, Qt::Key_Tab);
  moveTo(w, spot + QPointF(0.25, 0));
  moveTo(w, spot);
  clickAt(w, spot);
  ASSERT_EQ(clicked.count(), 3);
  EXPECT_EQ(clicked.at(2).at(0).toInt(), best[0].index);
}

TEST(CloudView, MarkersBehindTheObjectAreDimmedAndNeverPickedThroughIt) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(500, 480, 360);
  s.view->render();
  const auto& dimmed = s.view->scene()->dimmedGlyphs();
  ASSERT_EQ(dimmed.size(), 500u);
  const DepthOccluder* occ = s.view->occluder();
  ASSERT_NE(occ, nullptr);
  int n_dim = 0;
  for (std::size_t i = 0; i < 500; ++i) {
    const GlyphShape& g = s.view->scene()->glyphShapes()[i];
    const bool hidden = !occ->visible(g.contacts[0]) && !occ->visible(g.contacts[1]);
    EXPECT_EQ(dimmed[i] != 0, hidden) << i;
    n_dim += dimmed[i];
  }
  // About half of a pool spread over a sphere faces away from any camera.
  EXPECT_GT(n_dim, 150);
  EXPECT_LT(n_dim, 350);
  // A click on the projected origin of a grasp on the far side picks a marker in front whenever
  // one is within reach.
  ASSERT_GT(occ->coverage(), 0.0);
  const ViewProjection proj = s.view->projection();
  int tried = 0;
  for (std::size_t i = 0; i < 500; ++i) {
    const GlyphShape& g = s.view->scene()->glyphShapes()[i];
    Eigen::Vector2d px;
    double depth = 0;
    if (!dimmed[i] || !proj.project(g.handle, px, depth)) continue;
    const auto cand = s.view->candidatesAt(QPointF(px.x(), px.y()));
    const bool front = std::any_of(cand.begin(), cand.end(), [&](const PickResult& r) {
      return !dimmed[static_cast<std::size_t>(r.index)];
    });
    if (!front) continue;
    ++tried;
    const PickResult r = s.view->pickAt(QPointF(px.x(), px.y()));
    ASSERT_GE(r.index, 0);
    EXPECT_FALSE(dimmed[static_cast<std::size_t>(r.index)]) << "behind-the-object marker " << i;
  }
  EXPECT_GT(tried, 50);
}

TEST(CloudView, HoverRebuildsOnlyTheHighlight) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(500, 480, 360);
  const auto clear = clearAnchors(*s.view);
  ASSERT_GE(clear.size(), 10u);
  const int markers = s.view->scene()->markerRebuilds();
  const int picks = s.view->scene()->pickMarkRebuilds();
  for (std::size_t k = 0; k < 10; ++k) {
    moveTo(s.view->renderWidget(), QPointF(clear[k].second.x(), clear[k].second.y()));
    EXPECT_EQ(s.model.hoveredRow(), clear[k].first);
  }
  EXPECT_EQ(s.view->scene()->markerRebuilds(), markers);
  EXPECT_EQ(s.view->scene()->pickMarkRebuilds(), picks);
  s.model.setSubjectPicked(clear[0].first, true);  // a pick rebuilds the pick marks only
  EXPECT_EQ(s.view->scene()->markerRebuilds(), markers);
  EXPECT_EQ(s.view->scene()->pickMarkRebuilds(), picks + 1);
}

TEST(CloudView, IntegerPixelClicksPickTheMarkerWhereItIsClear) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(500, 480, 360);
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  QWidget* w = s.view->renderWidget();
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  int tried = 0;
  for (const auto& [row, a] : clearAnchors(*s.view)) {
    const QPoint p(static_cast<int>(std::lround(a.x())), static_cast<int>(std::lround(a.y())));
    const auto c = s.view->candidatesAt(p);
    // Rounding moves a click by up to 0.71 px: only where the marker still wins by a margin.
    if (c.empty() || c[0].index != row ||
        (c.size() > 1 && c[1].distance_px - c[0].distance_px < 1.0)) {
      continue;
    }
    ++tried;
    clicked.clear();
    QTest::mouseClick(w, Qt::LeftButton, Qt::NoModifier, p);
    ASSERT_EQ(clicked.count(), 1);
    EXPECT_EQ(clicked.at(0).at(0).toInt(), row);
  }
  EXPECT_GE(tried, 100);
}

TEST(CloudView, ClickFarFromEveryGlyphPicksNothing) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(20);
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  clickAt(s.view->renderWidget(), QPointF(3, 3));  // a corner: background only
  EXPECT_EQ(clicked.count(), 0);
}

TEST(CloudView, HoverHighlightsTheGlyphUnderTheMouseInYellow) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(30);
  QWidget* w = s.view->renderWidget();
  const auto clear = clearAnchors(*s.view);
  ASSERT_FALSE(clear.empty());
  const Eigen::Vector2d c = clear[0].second;
  const QRgb yellow = qRgb(255, 217, 0);
  EXPECT_EQ(countColour(s.view->grabFrame(), yellow, 30), 0u);
  moveTo(w, QPointF(c.x(), c.y()));
  EXPECT_EQ(s.model.hoveredRow(), clear[0].first);
  EXPECT_GT(countColour(s.view->grabFrame(), yellow, 30), 20u);
  moveTo(w, QPointF(2, 2));
  EXPECT_EQ(s.model.hoveredRow(), -1);
  EXPECT_EQ(countColour(s.view->grabFrame(), yellow, 30), 0u);
}

TEST(CloudView, PicksAreGreenAlgorithmBlueAndHiddenInSubjectMode) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(30);
  const QRgb green = qRgb(26, 217, 51), blue = qRgb(38, 89, 255);
  const auto clear = clearAnchors(*s.view);  // grasps in front, so their marks show
  ASSERT_GE(clear.size(), 2u);
  s.model.setSubjectPicked(clear[0].first, true);
  s.model.setAlgorithmPickIds({s.model.grasps()[clear[1].first].id});
  QImage frame = s.view->grabFrame();
  EXPECT_GT(countColour(frame, green, 25), 20u);
  EXPECT_GT(countColour(frame, blue, 25), 20u);
  s.view->setOverlayVisible(Overlay::kAlgorithmPicks, false);
  frame = s.view->grabFrame();
  EXPECT_GT(countColour(frame, green, 25), 20u);
  EXPECT_EQ(countColour(frame, blue, 25), 0u);
}

TEST(CloudView, DraggingRotatesTheCameraAndEmitsOneViewChange) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(10);
  QWidget* w = s.view->renderWidget();
  QSignalSpy changed(s.view.get(), &CloudView::viewChanged);
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  const CameraPose before = s.view->cameraPose();
  const QPointF a(50, 300), b(250, 320);
  QMouseEvent press(QEvent::MouseButtonPress, a, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(w, &press);
  for (int k = 1; k <= 10; ++k) moveTo(w, a + (b - a) * (k / 10.0), Qt::LeftButton);
  QMouseEvent release(QEvent::MouseButtonRelease, b, Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(w, &release);
  EXPECT_FALSE(s.view->cameraPose().approx(before, 1e-6));
  ASSERT_EQ(changed.count(), 1);
  EXPECT_TRUE(changed.at(0).at(0).value<CameraPose>().approx(s.view->cameraPose(), 1e-12));
  EXPECT_EQ(clicked.count(), 0);  // a drag is not a click
}

TEST(CloudView, StandardViewsLookAlongTheBaseAxes) {
  PALPATE_REQUIRE_DISPLAY();
  ShownView s(0);
  s.view->setStandardView(StandardView::kTop);
  CameraPose p = s.view->cameraPose();
  Eigen::Vector3d dir = (p.position - p.focal_point).normalized();
  EXPECT_NEAR(dir.z(), 1.0, 1e-9);
  s.view->setStandardView(StandardView::kFront);
  p = s.view->cameraPose();
  dir = (p.position - p.focal_point).normalized();
  EXPECT_NEAR(dir.y(), -1.0, 1e-9);
  EXPECT_NEAR(p.view_up.z(), 1.0, 1e-9);
}

}  // namespace
}  // namespace palpate::widgets

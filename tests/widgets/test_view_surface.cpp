// What the subject sees in the live view (docs/subject_view.md): the object as a surface with no
// gaps and no skin across depth jumps, compact pick marks numbered in pick order, a hover that
// tells picked from unpicked, marks listed for automated clicks that pick exactly their grasp,
// and a camera that pivots on the object and never moves while the subject picks. Needs an X
// display (Xvfb).

#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <QApplication>
#include <QMouseEvent>
#include <QSignalSpy>
#include <QTest>

#include "palpate/core/error.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/subject_selection.h"
#include "palpate/widgets/view_metrics.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::sphereCloud;

// A bump seen by a camera above it: an organized rows x cols grid (x, y in a 10 cm square,
// z a smooth dome up to 3 cm), with NaN cells where `hole` says; columns >= `step_col` are
// lifted by `step` (m): a depth jump the surface must not bridge.
CloudPtr organizedBump(int rows, int cols, int step_col = 1 << 30, double step = 0.0) {
  auto cloud =
      std::make_shared<Cloud>(static_cast<std::uint32_t>(cols), static_cast<std::uint32_t>(rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      PointT& p = cloud->at(static_cast<std::size_t>(r) * cols + c);
      const double x = 0.1 * c / (cols - 1) - 0.05, y = 0.1 * r / (rows - 1) - 0.05;
      p.x = static_cast<float>(x);
      p.y = static_cast<float>(y);
      p.z = static_cast<float>(0.03 * std::exp(-(x * x + y * y) / 0.001) +
                               (c >= step_col ? step : 0));
      p.r = 200;
      p.g = static_cast<std::uint8_t>(80 + r % 100);
      p.b = 60;
      p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
    }
  }
  cloud->is_dense = true;
  return cloud;
}

struct Shown {
  GraspListModel model;
  SubjectSelection selection{&model};
  std::unique_ptr<CloudView> view;
  explicit Shown(int w = 640, int h = 480) {
    view = std::make_unique<CloudView>(&model);
    QObject::connect(view.get(), &CloudView::glyphClicked, &selection, &SubjectSelection::toggle);
    view->resize(w, h);
    view->show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(view.get()));
  }
  RenderedImage frame() {
    const QImage f = view->grabFrame().convertToFormat(QImage::Format_RGB888);
    RenderedImage out;
    out.width = f.width();
    out.height = f.height();
    out.rgb.resize(static_cast<std::size_t>(f.width()) * f.height() * 3);
    for (int y = 0; y < f.height(); ++y) {
      std::copy(f.constScanLine(y), f.constScanLine(y) + 3 * f.width(),
                out.rgb.begin() + static_cast<std::ptrdiff_t>(3) * f.width() * y);
    }
    return out;
  }
};

TEST(ViewSurface, AnOrganizedCaptureIsASurfaceWithoutGapsAndPointsShowThem) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  ASSERT_TRUE(s.view->glAvailable()) << s.view->unavailableReason().toStdString();
  // A sparse grid (60 x 60 samples over the view): as 2 px points it shows the background.
  s.view->setCloud(organizedBump(60, 60));
  s.view->setStandardView(StandardView::kTop);
  ASSERT_TRUE(s.view->scene()->drawnAsGridSurface());
  const GapMeasure surface = measureGaps(s.frame());
  s.view->setObjectStyle(ObjectStyle::kPoints);
  s.view->scene()->setPointSize(2.0);  // small squares: the gaps between them show
  EXPECT_FALSE(s.view->scene()->drawnAsGridSurface());
  const GapMeasure points = measureGaps(s.frame());
  std::cout << "gaps: surface " << 100 * surface.share() << "%, points " << 100 * points.share()
            << "% of " << surface.outline_px << " px\n";
  EXPECT_GT(surface.outline_px, 50000u);
  EXPECT_LE(surface.share(), 0.02);
  EXPECT_GT(points.share(), 0.05);  // the measure sees gaps where there are some
}

TEST(ViewSurface, NoSkinAcrossADepthJump) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  // 40 x 40 grid: 2 x 39 x 39 triangles when whole; a 5 cm step between columns 19 and 20
  // removes the 2 x 39 triangles across it, and a 1 mm step (a surface) removes none.
  s.view->setCloud(organizedBump(40, 40));
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 39);
  s.view->setCloud(organizedBump(40, 40, 20, 0.05));
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 38);
  s.view->setCloud(organizedBump(40, 40, 20, 0.001));
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 39);
  // The same points with their grid cells given explicitly (a segmented object from a capture):
  // unorganized cloud, same triangles.
  const CloudPtr grid_cloud = organizedBump(40, 40, 20, 0.05);
  auto flat = std::make_shared<Cloud>(*grid_cloud);
  flat->width = static_cast<std::uint32_t>(flat->size());
  flat->height = 1;
  CloudGrid cells;
  for (std::size_t i = 0; i < flat->size(); ++i) {
    cells.row.push_back(static_cast<std::int32_t>(i / 40));
    cells.col.push_back(static_cast<std::int32_t>(i % 40));
  }
  s.view->setCloud(flat, {}, cells);
  EXPECT_TRUE(s.view->scene()->drawnAsGridSurface());
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 38);
  cells.row.pop_back();
  EXPECT_THROW(s.view->setCloud(flat, {}, cells), Error);
}

// Missing samples: `holes` (row, col) set to NaN.
CloudPtr withHoles(CloudPtr cloud, const std::vector<std::pair<int, int>>& holes) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& [r, c] : holes) {
    PointT& p = cloud->at(static_cast<std::size_t>(r) * cloud->width + c);
    p.x = p.y = p.z = nan;
  }
  cloud->is_dense = false;
  return cloud;
}

TEST(ViewMetrics, GapsCountBackgroundInsideTheClosedOutlineAndMarkWhereItIs) {
  // A 100 x 100 px object on the background with a 4 px wide, 80 px long slit through its
  // middle: the 12 px closing takes the slit into the outline, and only its pixels are gaps.
  RenderedImage img;
  img.width = 300;
  img.height = 200;
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  auto set = [&](int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    std::uint8_t* p = img.rgb.data() + 3 * (static_cast<std::size_t>(y) * img.width + x);
    p[0] = r, p[1] = g, p[2] = b;
  };
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const bool object = x >= 50 && x < 150 && y >= 50 && y < 150;
      const bool slit = x >= 98 && x < 102 && y >= 60 && y < 140;
      if (object && !slit) {
        set(x, y, 200, 100, 50);
      } else {
        set(x, y, 41, 43, 51);
      }
    }
  }
  const GapMeasure m = measureGaps(img);
  EXPECT_EQ(m.outline_px, 100u * 100u);
  EXPECT_EQ(m.gap_px, 4u * 80u);
  ASSERT_EQ(m.gaps.size(), static_cast<std::size_t>(img.width) * img.height);
  std::size_t marked = 0;
  for (char g : m.gaps) marked += g != 0;
  EXPECT_EQ(marked, m.gap_px);
  EXPECT_TRUE(m.gaps[100 * img.width + 99]);   // in the slit
  EXPECT_FALSE(m.gaps[100 * img.width + 60]);  // on the object
  EXPECT_FALSE(m.gaps[10 * img.width + 10]);   // outside
}

TEST(ViewSurface, SmallHolesAreFilledForDisplayButNotAcrossADepthJump) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  // Two missing samples side by side in a smooth surface: both filled, every triangle drawn.
  s.view->setCloud(withHoles(organizedBump(40, 40), {{10, 19}, {10, 20}}));
  EXPECT_EQ(s.view->scene()->surfaceFilledCells(), 2u);
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 39);
  // The same two at a 5 cm step (columns >= 20 lifted): only the vertical pair agrees for
  // either, so neither is filled; the four blocks beside them lose one triangle each.
  s.view->setCloud(withHoles(organizedBump(40, 40, 20, 0.05), {{10, 19}, {10, 20}}));
  EXPECT_EQ(s.view->scene()->surfaceFilledCells(), 0u);
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 38 - 4);
  // A missing sample on the grid's border: only the pair along the border agrees, so it is not
  // filled (the outline is not grown); its two blocks lose a triangle each.
  s.view->setCloud(withHoles(organizedBump(40, 40), {{10, 0}}));
  EXPECT_EQ(s.view->scene()->surfaceFilledCells(), 0u);
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 2u * 39 * 39 - 2);
  // A 7 x 7 hole is wider than the filling reaches (3 samples each way): its middle stays open.
  std::vector<std::pair<int, int>> big;
  for (int r = 15; r < 22; ++r) {
    for (int c = 15; c < 22; ++c) big.emplace_back(r, c);
  }
  s.view->setCloud(withHoles(organizedBump(40, 40), big));
  EXPECT_LT(s.view->scene()->surfaceFilledCells(), big.size());
  EXPECT_LT(s.view->scene()->surfaceTriangles(), 2u * 39 * 39);
  // The data are not changed: the view's cloud keeps its NaN samples.
  EXPECT_FALSE(std::isfinite((*s.view->cloud())[15 * 40 + 18].x));
}

TEST(ViewSurface, AGridSurfaceIsFirstSeenFromItsCaptureSideAndCentred) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  // Organized as an image (row down = +y, column right = +x) of a camera at -z looking at +z.
  s.view->setCloud(organizedBump(40, 40));
  const CameraPose p = s.view->cameraPose();
  EXPECT_NEAR((p.position - p.focal_point).normalized().z(), -1.0, 1e-6);
  // A quarter of a sphere shell (z > 0.05, y < 0), as splats seen isometrically: its box's
  // centre is not the middle of what is seen; the framing centres the projected extent.
  auto quarter = std::make_shared<Cloud>();
  for (const PointT& q : *sphereCloud(4000)) {
    if (q.z > 0.05f && q.y < 0.0f) quarter->push_back(q);
  }
  s.view->setCloud(quarter);
  const QWidget* w = s.view->renderWidget();
  const ViewProjection view = s.view->projection();
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (const PointT& q : *quarter) {
    Eigen::Vector2d px;
    double depth = 0;
    ASSERT_TRUE(view.project(q.getVector3fMap().cast<double>(), px, depth));
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], px[k]), hi[k] = std::max(hi[k], px[k]);
  }
  EXPECT_NEAR(0.5 * (lo[0] + hi[0]), 0.5 * w->width(), 0.02 * w->width());
  EXPECT_NEAR(0.5 * (lo[1] + hi[1]), 0.5 * w->height(), 0.02 * w->height());
}

TEST(ViewSurface, AnUnorganizedCloudIsSplatsWithoutGaps) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  s.view->setCloud(sphereCloud(4000));
  EXPECT_TRUE(s.view->scene()->drawnAsSplats());
  const GapMeasure splats = measureGaps(s.frame());
  std::cout << "splat gaps " << 100 * splats.share() << "%\n";
  EXPECT_GT(splats.outline_px, 50000u);
  EXPECT_LE(splats.share(), 0.02);
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 4u * 4000);  // hexagons: 4 triangles each
  // A dense cloud: one triangle a splat (the frame rate), still without gaps.
  s.view->setCloud(sphereCloud(12000));
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 12000u);
  const GapMeasure dense = measureGaps(s.frame());
  std::cout << "dense splat gaps " << 100 * dense.share() << "%\n";
  EXPECT_LE(dense.share(), 0.02);
}

TEST(ViewSurface, TheObjectIsFramedClearOfTheColourBar) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  // A wide object (a sphere stretched 3 times along x): the view's width limits the framing.
  auto wide = std::make_shared<Cloud>(*sphereCloud(3000));
  for (PointT& q : *wide) q.x *= 3.0f;
  auto rightEdge = [&] {
    const ViewProjection view = s.view->projection();
    double right = 0.0;
    for (const PointT& q : *wide) {
      Eigen::Vector2d px;
      double depth = 0;
      if (view.project(q.getVector3fMap().cast<double>(), px, depth))
        right = std::max(right, px.x());
    }
    return right / view.width;
  };
  PointLayers layers;
  layers.saliency.assign(wide->size(), 0.5f);
  s.view->setCloud(wide, layers);
  s.view->setStandardView(StandardView::kFront);
  const double without = rightEdge();  // RGB: no colour bar
  // The operator's saliency layer shows the bar (from 0.88 of the width): the untouched camera
  // is framed again, clear of it; back to RGB, framed as before.
  s.view->setColorLayer(ColorLayer::kSaliency);
  const double with = rightEdge();
  EXPECT_GT(without, 0.9);
  EXPECT_LT(with, 0.87);
  s.view->setColorLayer(ColorLayer::kRgb);
  EXPECT_NEAR(rightEdge(), without, 1e-6);
  // A camera the user moved is left where it is.
  CameraPose moved = s.view->cameraPose();
  moved.position += Eigen::Vector3d(0.01, 0, 0);
  s.view->setCameraPose(moved);
  s.view->setColorLayer(ColorLayer::kSaliency);
  EXPECT_TRUE(s.view->cameraPose().approx(moved, 1e-12));
}

TEST(ViewSurface, ASimulatedSubjectClicksEveryListedMarkOfADensePoolAndGetsEachOne) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s(640, 480);
  const CloudPtr cloud = sphereCloud(6000);
  s.view->setCloud(cloud);
  s.model.setGrasps(syntheticGlyphPool(*cloud, 500, 11).grasps);
  s.selection.begin(500);
  s.view->render();
  const CameraPose camera = s.view->cameraPose();
  const auto targets = s.view->markTargets();
  int clickable = 0;
  for (const auto& t : targets) clickable += t.clickable;
  std::cout << targets.size() << " visible marks, " << clickable << " clickable\n";
  EXPECT_GT(targets.size(), 200u);
  // On 500 grasps over this small view (2026-12-23: 273 of 322) a few marks are covered by
  // nearer ones everywhere: Tab reaches those.
  EXPECT_GE(clickable, static_cast<int>(0.8 * targets.size()));
  QWidget* w = s.view->renderWidget();
  const double sx = static_cast<double>(s.view->grabFrame().width()) / w->width();
  QSignalSpy clicked(s.view.get(), &CloudView::glyphClicked);
  int picked = 0;
  for (const auto& t : targets) {
    if (!t.clickable) continue;
    const QPoint p(static_cast<int>(std::lround(t.pixel.x() / sx)),
                   static_cast<int>(std::lround(t.pixel.y() / sx)));
    clicked.clear();
    QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(w, &move);  // the hand goes there, then clicks
    QTest::mouseClick(w, Qt::LeftButton, Qt::NoModifier, p);
    ASSERT_EQ(clicked.count(), 1) << "grasp " << t.grasp_id;
    EXPECT_EQ(clicked.at(0).at(0).toInt(), t.row) << "grasp " << t.grasp_id;
    ++picked;
    // Each click picks its grasp and unpicks nothing.
    ASSERT_EQ(static_cast<int>(s.model.subjectPickRows().size()), picked);
    EXPECT_TRUE(s.model.subjectPicked(t.row));
  }
  // Picking never moved the camera.
  EXPECT_TRUE(s.view->cameraPose().approx(camera, 1e-12));
}

TEST(ViewSurface, PicksAreNumberedInPickOrderAndHoverTellsPickedFromUnpicked) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  const CloudPtr cloud = sphereCloud(4000);
  s.view->setCloud(cloud);
  s.model.setGrasps(syntheticGlyphPool(*cloud, 40, 5).grasps);
  s.view->render();
  std::vector<int> front;
  for (const auto& t : s.view->markTargets()) {
    if (t.clickable && !s.view->scene()->dimmedGlyphs()[static_cast<std::size_t>(t.row)]) {
      front.push_back(t.row);
    }
  }
  ASSERT_GE(front.size(), 4u);
  for (int k : {2, 0, 1}) s.model.setSubjectPicked(front[static_cast<std::size_t>(k)], true);
  s.view->render();
  const auto numbers = s.view->scene()->shownPickNumbers();
  ASSERT_EQ(numbers.size(), 3u);
  EXPECT_EQ(numbers[0], std::make_pair(1, front[2]));
  EXPECT_EQ(numbers[1], std::make_pair(2, front[0]));
  EXPECT_EQ(numbers[2], std::make_pair(3, front[1]));
  // No gripper outline for a pick: only the hovered grasp has one, yellow when unpicked and
  // orange when picked (a click removes it).
  auto countNear = [](const QImage& img, QRgb want) {
    std::size_t n = 0;
    for (int y = 0; y < img.height(); ++y) {
      for (int x = 0; x < img.width(); ++x) {
        const QRgb c = img.pixel(x, y);
        n += std::abs(qRed(c) - qRed(want)) <= 20 && std::abs(qGreen(c) - qGreen(want)) <= 20 &&
             std::abs(qBlue(c) - qBlue(want)) <= 20;
      }
    }
    return n;
  };
  const QRgb yellow = qRgb(255, 217, 0), orange = qRgb(255, 110, 40);
  s.view->setHighlightedGrasp(s.model.grasps()[static_cast<std::size_t>(front[3])].id);
  EXPECT_EQ(s.model.hoveredRow(), front[3]);
  QImage f = s.view->grabFrame();
  EXPECT_GT(countNear(f, yellow), 30u);
  EXPECT_EQ(countNear(f, orange), 0u);
  s.view->setHighlightedGrasp(s.model.grasps()[static_cast<std::size_t>(front[0])].id);
  EXPECT_EQ(s.model.hoveredRow(), front[0]);
  f = s.view->grabFrame();
  EXPECT_GT(countNear(f, orange), 30u);
  EXPECT_EQ(countNear(f, yellow), 0u);
  s.view->setHighlightedGrasp(-1);
  EXPECT_EQ(s.model.hoveredRow(), -1);
  f = s.view->grabFrame();
  EXPECT_EQ(countNear(f, orange) + countNear(f, yellow), 0u);
}

TEST(ViewSurface, ResetViewFramesTheObjectAroundItsCentre) {
  PALPATE_REQUIRE_DISPLAY();
  Shown s;
  const CloudPtr cloud = sphereCloud(3000, 0.05, Eigen::Vector3d(0.2, -0.1, 0.05));
  s.view->setCloud(cloud);
  CameraPose p = s.view->cameraPose();
  const Eigen::Vector3d centre(0.2, -0.1, 0.05);
  EXPECT_LT((p.focal_point - centre).norm(), 1e-3);
  p.focal_point += Eigen::Vector3d(0.3, 0, 0);  // panned away
  p.position += Eigen::Vector3d(0.3, 0, 0);
  s.view->setCameraPose(p);
  s.view->resetView();
  EXPECT_LT((s.view->cameraPose().focal_point - centre).norm(), 1e-3);
}

}  // namespace
}  // namespace palpate::widgets

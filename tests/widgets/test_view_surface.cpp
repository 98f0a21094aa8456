// What the subject sees in the live view (docs/subject_view.md): the object as a surface with no
// gaps and no skin across depth jumps, compact pick marks numbered in pick order, a hover that
// tells picked from unpicked, marks listed for automated clicks that pick exactly their grasp,
// and a camera that pivots on the object and never moves while the subject picks. Needs an X
// display (Xvfb).

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <optional>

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
  // The gap measure as `view_metrics gaps` takes it: two frames on black and on white, and the
  // view's grid samples (none for splats: then all the background inside the outline counts).
  GapMeasure gaps() {
    view->setBackground(QColor(0, 0, 0));
    const RenderedImage black = frame();
    view->setBackground(QColor(255, 255, 255));
    const RenderedImage white = frame();
    std::vector<ScreenSample> samples;
    for (const CloudView::SampleTarget& t : view->sampleTargets()) {
      ScreenSample q;
      q.row = t.row, q.col = t.col, q.x = t.pixel.x(), q.y = t.pixel.y();
      for (int k = 0; k < 3; ++k) q.pos[k] = t.xyz[k];
      samples.push_back(q);
    }
    return measureGaps(black, white, samples);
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
  const GapMeasure surface = s.gaps();
  s.view->setObjectStyle(ObjectStyle::kPoints);
  s.view->scene()->setPointSize(2.0);  // small squares: the gaps between them show
  EXPECT_FALSE(s.view->scene()->drawnAsGridSurface());
  const GapMeasure points = s.gaps();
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

// Two renders of one synthetic view, on the view's dark background and on white: `object(x, y)`
// gives an object pixel's colour (the same in both) or nothing for background.
template <typename Object>
std::pair<RenderedImage, RenderedImage> twoRenders(int w, int h, Object object) {
  RenderedImage dark, white;
  for (RenderedImage* img : {&dark, &white}) {
    img->width = w;
    img->height = h;
    img->rgb.resize(static_cast<std::size_t>(w) * h * 3);
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::optional<std::array<std::uint8_t, 3>> c = object(x, y);
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * w + x);
      for (int k = 0; k < 3; ++k) {
        dark.rgb[i + k] = c ? (*c)[k] : std::array<std::uint8_t, 3>{41, 43, 51}[k];
        white.rgb[i + k] = c ? (*c)[k] : 255;
      }
    }
  }
  return {dark, white};
}

// Grid samples every `step` px over [x0, x1) x [y0, y1) where `keep(x, y)`, 1 mm a px in 3D
// (z = depth(x, y)).
template <typename Keep, typename Depth>
std::vector<ScreenSample> screenGrid(int x0, int x1, int y0, int y1, int step, Keep keep,
                                     Depth depth) {
  std::vector<ScreenSample> out;
  for (int y = y0; y < y1; y += step) {
    for (int x = x0; x < x1; x += step) {
      if (!keep(x, y)) continue;
      ScreenSample s;
      s.row = (y - y0) / step, s.col = (x - x0) / step, s.x = x, s.y = y;
      s.pos[0] = 0.001 * x, s.pos[1] = 0.001 * y, s.pos[2] = depth(x, y);
      out.push_back(s);
    }
  }
  return out;
}

using Colour = std::optional<std::array<std::uint8_t, 3>>;
constexpr std::array<std::uint8_t, 3> kOrange = {200, 100, 50};
constexpr std::array<std::uint8_t, 3> kBackgroundDark = {41, 43, 51};  // the view's own

TEST(ViewMetrics, AGapBetweenSamplesCountsAndADarkObjectPixelDoesNot) {
  // A 100 x 100 px object with a 4 px wide, 80 px long slit through its middle, and a 20 x 20
  // px patch the colour of the view's background (a shaded lid): the closing takes the slit into
  // the outline; only the slit's pixels are gaps (a measure by closeness to the background's
  // colour counted the patch too).
  const auto [dark, white] = twoRenders(300, 200, [](int x, int y) -> Colour {
    const bool object = x >= 50 && x < 150 && y >= 50 && y < 150;
    const bool slit = x >= 98 && x < 102 && y >= 60 && y < 140;
    const bool lid = x >= 60 && x < 80 && y >= 60 && y < 80;
    if (!object || slit) return std::nullopt;
    return lid ? kBackgroundDark : kOrange;
  });
  const auto all = [](int, int) { return true; };
  const std::vector<ScreenSample> samples =
      screenGrid(50, 150, 50, 150, 4, all, [](int, int) { return 0.0; });
  for (const GapMeasure& m : {measureGaps(dark, white), measureGaps(dark, white, samples)}) {
    EXPECT_EQ(m.outline_px, 100u * 100u);
    EXPECT_EQ(m.background_px, 4u * 80u);
    EXPECT_EQ(m.gap_px, 4u * 80u);
    ASSERT_EQ(m.gaps.size(), 300u * 200u);
    std::size_t marked = 0;
    for (char g : m.gaps) marked += g == 1;
    EXPECT_EQ(marked, m.gap_px);
    EXPECT_EQ(m.gaps[100 * 300 + 99], 1);  // in the slit
    EXPECT_EQ(m.gaps[70 * 300 + 70], 0);   // the dark patch
    EXPECT_EQ(m.gaps[10 * 300 + 10], 0);   // outside
  }
  // The same two images twice, or two of a different size: no background to tell; an error.
  EXPECT_THROW(measureGaps(dark, dark), Error);
  RenderedImage small = white;
  small.width = 150;
  small.rgb.resize(150u * 200u * 3);
  EXPECT_THROW(measureGaps(dark, small), Error);
}

// A 90 deg notch cut into the top of a square, its edges along the image's axes or along its
// diagonals: the pixels of the notch that the closing takes into the outline.
std::size_t notchFill(bool diagonal) {
  const auto [dark, white] = twoRenders(200, 200, [diagonal](int x, int y) -> Colour {
    if (x < 40 || x >= 160 || y < 40 || y >= 160) return std::nullopt;
    const double u = x + 0.5 - 100.0, v = y + 0.5 - 40.0;  // from the notch's mouth
    const bool notch = diagonal ? std::abs(u) < 50.0 - v : (u > -20.0 && u < 20.0 && v < 40.0);
    if (notch) return std::nullopt;
    return kOrange;
  });
  return measureGaps(dark, white).background_px;
}

TEST(ViewMetrics, TheOutlineIsClosedByADiscTheSameWhateverACornersDirection) {
  // A disc of radius r leaves about r^2 (1 - pi / 4) ~ 31 px at a 90 deg corner (30 to 46 on
  // the pixel grid), at any direction; a 25 x 25 px square filled nothing at a corner along the
  // axes and a 12 px deep triangle (about 144 px) at one along the diagonals.
  const std::size_t axes = notchFill(false), diagonal = notchFill(true);
  std::cout << "corner fill: axes " << axes << " px, diagonal " << diagonal << " px\n";
  EXPECT_LE(axes, 2u * 50u);  // two 90 deg corners at the notch's bottom
  EXPECT_GE(axes, 2u * 20u);
  EXPECT_LE(diagonal, 50u);  // one 90 deg corner at the bottom of the V
  EXPECT_GE(diagonal, 20u);
  // A convex shape is its own closing, also near the image's border (outside counts as empty).
  std::vector<char> mask(50 * 50, 0);
  for (int y = 10; y < 40; ++y) {
    for (int x = 10; x < 45; ++x) mask[y * 50 + x] = 1;
  }
  EXPECT_EQ(closeByDisc(mask, 50, 50, 12), mask);
  EXPECT_THROW(closeByDisc(mask, 50, 50, 0), Error);
}

TEST(ViewMetrics, TheObjectsOwnOpeningsAreNotGapsBetweenSamples) {
  // A ring (a hole of 7 px radius, no sample within 9 px of its centre) and, to its right, a
  // part 5 cm nearer the camera (a handle in front of the body: grid neighbours 12 pitches apart
  // in 3D) with a 3 px opening before it: both are inside the closed outline, and neither lies
  // between neighbouring samples.
  const auto [dark, white] = twoRenders(300, 200, [](int x, int y) -> Colour {
    if (x < 50 || x >= 170 || y < 50 || y >= 150) return std::nullopt;
    if (std::hypot(x + 0.5 - 90.0, y + 0.5 - 100.0) < 7.0) return std::nullopt;  // the hole
    if (x >= 143 && x < 146) return std::nullopt;  // the opening before the near part
    return kOrange;
  });
  const auto ring = [](int x, int y) { return std::hypot(x - 90.0, y - 100.0) >= 9.0; };
  const std::vector<ScreenSample> samples =
      screenGrid(50, 170, 50, 150, 4, ring, [](int x, int) { return x >= 146 ? -0.05 : 0.0; });
  const GapMeasure m = measureGaps(dark, white, samples);
  EXPECT_GT(m.background_px, 400u);  // the hole (~154 px) and the opening (300 px) are inside
  EXPECT_EQ(m.gap_px, 0u);
  EXPECT_EQ(m.gaps[100 * 300 + 90], 2);   // the ring's hole: background, not a gap
  EXPECT_EQ(m.gaps[100 * 300 + 144], 2);  // the opening
  // The same samples without the depth step: the opening is between neighbouring samples, a
  // slit in the drawn surface; the ring's hole is still not.
  const GapMeasure flat =
      measureGaps(dark, white, screenGrid(50, 170, 50, 150, 4, ring, [](int, int) { return 0.0; }));
  // Rows 51 to 145: between the first and the last sample row, less the mouth's top row, where
  // the disc reaches into the opening from outside.
  EXPECT_EQ(flat.gap_px, 3u * 95u);
  EXPECT_EQ(flat.gaps[100 * 300 + 144], 1);
  EXPECT_EQ(flat.gaps[100 * 300 + 90], 2);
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
  const GapMeasure splats = s.gaps();
  std::cout << "splat gaps " << 100 * splats.share() << "%\n";
  EXPECT_GT(splats.outline_px, 50000u);
  EXPECT_LE(splats.share(), 0.02);
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 4u * 4000);  // hexagons: 4 triangles each
  // A dense cloud: one triangle a splat (the frame rate), still without gaps.
  s.view->setCloud(sphereCloud(12000));
  EXPECT_EQ(s.view->scene()->surfaceTriangles(), 12000u);
  const GapMeasure dense = s.gaps();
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

// Screen-space nearest-glyph picking, without any GL: known projections and constructed glyphs.

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/widgets/screen_picker.h"

namespace palpate::widgets {
namespace {

// An orthographic view: world x, y in [-1, 1] fill a 200 x 100 px widget; z maps to depth
// (larger z is farther, in NDC and in eye depth alike).
ViewProjection orthoView() {
  ViewProjection v;
  v.width = 200;
  v.height = 100;
  v.world_to_ndc = Eigen::Matrix4d::Identity();
  v.world_to_ndc(2, 2) = 0.5;  // z in [-2, 2] -> depth [-1, 1]
  v.world_to_eye = Eigen::Matrix4d::Identity();
  v.world_to_eye(2, 2) = -1.0;  // eye depth = z
  return v;
}

// A mark at (x, y, z): contact dots 0.1 apart along x (10 px), the stem 0.1 along +y (5 px up)
// from the handle.
GlyphShape marker(double x, double y, double z = 0.0) {
  GlyphShape g;
  g.handle = Eigen::Vector3d(x, y, z);
  g.stem_base = g.handle;
  g.contacts[0] = g.handle - Eigen::Vector3d(0.05, 0, 0);
  g.contacts[1] = g.handle + Eigen::Vector3d(0.05, 0, 0);
  g.stem_end = g.handle + Eigen::Vector3d(0, 0.1, 0);
  return g;
}

// A flat cloud at z = 0 covering x, y in [x0, x1] x [-1, 1] (an occluding wall).
Cloud wall(double x0, double x1) {
  Cloud c;
  for (double x = x0; x <= x1 + 1e-9; x += 0.01) {
    for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.02) {
      PointT p;
      p.x = static_cast<float>(x);
      p.y = static_cast<float>(y);
      p.z = 0.0f;
      c.push_back(p);
    }
  }
  return c;
}

TEST(ViewProjection, MapsNdcToTopLeftPixels) {
  const ViewProjection v = orthoView();
  Eigen::Vector2d px;
  double depth = 0;
  ASSERT_TRUE(v.project({-1, 1, 0}, px, depth));
  EXPECT_DOUBLE_EQ(px.x(), 0.0);
  EXPECT_DOUBLE_EQ(px.y(), 0.0);
  ASSERT_TRUE(v.project({1, -1, 0}, px, depth));
  EXPECT_DOUBLE_EQ(px.x(), 200.0);
  EXPECT_DOUBLE_EQ(px.y(), 100.0);
  ASSERT_TRUE(v.project({0, 0, 1}, px, depth));
  EXPECT_DOUBLE_EQ(depth, 0.5);
  EXPECT_FALSE(v.project({0, 0, 3}, px, depth));  // beyond the far plane
}

TEST(ViewProjection, PointsBehindAPerspectiveCameraAreRejected) {
  ViewProjection v;
  v.width = v.height = 100;
  // w = -z (camera looking down -z), as OpenGL's perspective matrices.
  v.world_to_ndc << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, -0.2, 0, 0, -1, 0;
  Eigen::Vector2d px;
  double depth = 0;
  EXPECT_TRUE(v.project({0, 0, -0.5}, px, depth));
  EXPECT_FALSE(v.project({0, 0, 0.5}, px, depth));
}

TEST(ScreenPicker, NearestMarkerWinsAndFarClicksPickNothing) {
  ScreenPicker picker;
  // Handles at x = 100, 120 and 50 px (rows at y = 50, 50, 25 px).
  picker.setGlyphs({marker(0, 0), marker(0.2, 0), marker(-0.5, 0.5)});
  const ViewProjection v = orthoView();
  EXPECT_EQ(picker.pick(v, {100, 50}).index, 0);
  EXPECT_EQ(picker.pick(v, {121, 50}).index, 1);
  EXPECT_EQ(picker.pick(v, {105, 50}).index, 0);  // on 0's right contact dot, 10 px from 1's
  EXPECT_NEAR(picker.pick(v, {105, 50}).distance_px, 0.0, 1e-9);
  EXPECT_EQ(picker.pick(v, {100, 46}).index, 0);  // on 0's stem (5 px up)
  EXPECT_EQ(picker.pick(v, {50, 25}).index, 2);
  EXPECT_EQ(picker.pick(v, {180, 90}).index, -1);  // > 8 px from every marker
  PickParams tight;
  tight.radius_px = 3;
  EXPECT_EQ(picker.pick(v, {100, 55}, tight).index, -1);  // 5 px below the stem's base
  EXPECT_EQ(picker.pick(v, {100, 55}).index, 0);
}

TEST(ScreenPicker, CandidatesAreEveryMarkerInReachNearestFirst) {
  ScreenPicker picker;
  // Three markers 2 px apart in y around one spot, a fourth far away.
  picker.setGlyphs({marker(0, 0.04), marker(0, 0), marker(0, -0.04), marker(0.8, 0.8)});
  // Right contact dots at (105, 48), (105, 50) and (105, 52) px; stems at x = 100. The click is
  // sqrt(2) px from the first two dots (a tie at the same depth: the lower index first) and
  // sqrt(10) px from the third.
  const auto c = picker.candidates(orthoView(), {104, 49});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].index, 0);
  EXPECT_EQ(c[1].index, 1);
  EXPECT_EQ(c[2].index, 2);
  EXPECT_NEAR(c[0].distance_px, std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c[1].distance_px, std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c[2].distance_px, std::sqrt(10.0), 1e-9);
}

TEST(ScreenPicker, TiesGoToTheNearerMarker) {
  ScreenPicker picker;
  picker.setGlyphs({marker(0, 0, 1.0), marker(0, 0, -1.0)});  // same pixels, second nearer
  EXPECT_EQ(picker.pick(orthoView(), {100, 50}).index, 1);
}

TEST(ScreenPicker, AMarkerBehindTheObjectIsNeverPickedThroughIt) {
  const ViewProjection v = orthoView();
  // A wall at z = 0 over x in [-0.3, 0.3] (px 70-130); one marker behind it at the click, one in
  // front of it 6 px above (its stem's base at (100, 44) px, the stem going up from there).
  const Cloud object = wall(-0.3, 0.3);
  const DepthOccluder occ(object, v, 2.0, 0.01);
  EXPECT_FALSE(occ.visible({0, 0, 0.5}));
  EXPECT_TRUE(occ.visible({0, 0, -0.5}));
  EXPECT_TRUE(occ.visible({0, 0, 0.005}));  // on the surface, within the tolerance
  EXPECT_TRUE(occ.visible({0.6, 0, 0.5}));  // beside the wall
  ScreenPicker picker;
  picker.setGlyphs({marker(0, 0, 0.5), marker(0, 0.12, -0.5)});
  EXPECT_EQ(picker.pick(v, {100, 50}).index, 0);  // without the occluder: the nearest
  const PickResult r = picker.pick(v, {100, 50}, {}, &occ);
  EXPECT_EQ(r.index, 1);  // the visible one, 6 px away
  EXPECT_NEAR(r.distance_px, 6.0, 1e-9);
  // Alone behind the wall, nothing is picked there; its parts beside the wall still count.
  picker.setGlyphs({marker(0, 0, 0.5)});
  EXPECT_EQ(picker.pick(v, {100, 50}, {}, &occ).index, -1);
  const auto anchors = picker.visibleAnchors(v, &occ);
  EXPECT_TRUE(anchors[0].hasNaN());
  picker.setGlyphs({marker(0.35, 0, 0.5)});  // its left contact behind the wall's edge
  EXPECT_EQ(picker.pick(v, {136, 50}, {}, &occ).index, 0);
  EXPECT_EQ(picker.pick(v, {120, 50}, {}, &occ).index, -1);  // its hidden part only
}

// Only the mark is a click target: not the gripper outline, not the space between the dots.
TEST(ScreenPicker, OutlinesAndTheSpaceBetweenTheDotsAreNoTarget) {
  GlyphShape a = marker(0.5, 0.5);
  a.segments = {{-0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}};  // an outline through (100, 50)
  ScreenPicker picker;
  picker.setGlyphs({a});
  const ViewProjection v = orthoView();
  EXPECT_EQ(picker.pick(v, {80, 50}).index, -1);
  EXPECT_EQ(picker.pick(v, {150, 25}).index, 0);  // its stem's base
  GlyphShape wide = marker(0, 0);
  wide.contacts[0] = Eigen::Vector3d(-0.4, 0, 0);  // dots at 60 and 140 px
  wide.contacts[1] = Eigen::Vector3d(0.4, 0, 0);
  picker.setGlyphs({wide});
  EXPECT_EQ(picker.pick(v, {80, 50}).index, -1);     // 20 px from a dot and from the stem
  EXPECT_EQ(picker.pick(v, {62, 50}).index, 0);      // beside the left dot
  EXPECT_EQ(picker.visiblePoints(0, v).size(), 9u);  // 7 stem samples, 2 dots
}

TEST(ScreenPicker, AnchorClicksPickEachOf500DenseMarkers) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  std::vector<GlyphShape> glyphs;
  for (int i = 0; i < 500; ++i) glyphs.push_back(marker(u(rng), u(rng), u(rng)));
  ScreenPicker picker;
  picker.setGlyphs(glyphs);
  const ViewProjection v = orthoView();
  const auto anchors = picker.visibleAnchors(v);
  int unique = 0;
  for (int i = 0; i < 500; ++i) {
    const auto c = picker.candidates(v, anchors[static_cast<std::size_t>(i)]);
    // Every click on a marker has that marker among the candidates (Tab reaches it) at distance
    // 0; it wins unless another marker crosses the same pixel.
    ASSERT_FALSE(c.empty());
    const auto self =
        std::find_if(c.begin(), c.end(), [i](const PickResult& r) { return r.index == i; });
    ASSERT_NE(self, c.end()) << i;
    EXPECT_NEAR(self->distance_px, 0.0, 1e-9);
    if (c.size() == 1 || c[1].distance_px > 0.0) {
      EXPECT_EQ(c[0].index, i);
      ++unique;
    }
  }
  EXPECT_GT(unique, 450);
}

TEST(ScreenPicker, RefusesAnEmptyView) {
  ScreenPicker picker;
  ViewProjection v;
  v.width = 0;
  EXPECT_THROW(picker.pick(v, {0, 0}), Error);
}

TEST(GripperGlyph, FingersSitAtTheOpeningAndTheTipsAheadOfTheOrigin) {
  Grasp g;
  g.width = 0.04;
  g.frame = graspFrame({0.1, 0.2, 0.3}, Eigen::Vector3d::UnitZ() * -1, Eigen::Vector3d::UnitX());
  const GripperOutline o;
  const GlyphShape s = gripperGlyph(g, o);
  EXPECT_TRUE(s.handle.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  ASSERT_EQ(s.segments.size(), 16u);
  // First segment: left finger's pad face, from the tip (30 mm along the approach, -z) back.
  EXPECT_TRUE(s.segments[0].isApprox(Eigen::Vector3d(0.1 - 0.02, 0.2, 0.3 - o.tip_offset)));
  EXPECT_TRUE(s.segments[1].isApprox(
      Eigen::Vector3d(0.1 - 0.02, 0.2, 0.3 - o.tip_offset + o.finger_depth)));
  // Right finger's pad face at +width/2 along the closing axis.
  EXPECT_NEAR(s.segments[6].x(), 0.1 + 0.02, 1e-12);
  // The marker: the pad contacts at +-width/2 along the closing axis, the stem back along the
  // approach (up, +z here).
  EXPECT_TRUE(s.contacts[0].isApprox(Eigen::Vector3d(0.08, 0.2, 0.3)));
  EXPECT_TRUE(s.contacts[1].isApprox(Eigen::Vector3d(0.12, 0.2, 0.3)));
  EXPECT_TRUE(s.stem_end.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3 + o.marker_stem)));
  EXPECT_TRUE(s.stem_base.isApprox(s.handle));
  EXPECT_TRUE(s.approach.isApprox(-Eigen::Vector3d::UnitZ()));
}

// A 4 cm cube of points around a top grasp (approach -z, closing x, 4 cm open): the dots go to
// the outermost points along the closing axis, 1.5 mm outside them; the stem starts on the top
// face, where the approach axis enters the object, and rises marker_stem.
TEST(GripperGlyph, SnapPutsTheDotsOnThePadSidesAndTheStemOnTheFaceTheHandComesOver) {
  Cloud cube;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) {
      for (int k = -10; k <= 10; ++k) {
        if (std::max({std::abs(i), std::abs(j), std::abs(k)}) != 10) continue;  // the faces
        PointT p;
        p.x = 0.002f * i;
        p.y = 0.002f * j;
        p.z = 0.002f * k;
        cube.push_back(p);
      }
    }
  }
  Grasp g;
  g.width = 0.04;
  g.frame = graspFrame({0, 0, 0}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  const GripperOutline o;
  GlyphShape s = gripperGlyph(g, o);
  std::vector<int> all(cube.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  snapContacts(s, g, cube, all, o);
  EXPECT_NEAR(s.contacts[0].x(), -0.0215, 1e-6);
  EXPECT_NEAR(s.contacts[1].x(), 0.0215, 1e-6);
  EXPECT_TRUE(s.stem_base.isApprox(Eigen::Vector3d(0, 0, 0.02), 1e-6));
  EXPECT_TRUE(s.stem_end.isApprox(Eigen::Vector3d(0, 0, 0.02 + o.marker_stem), 1e-6));
}

}  // namespace
}  // namespace palpate::widgets

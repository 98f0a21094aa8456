// Screen-space nearest-glyph picking, without any GL: known projections and constructed glyphs.

#include <algorithm>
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

// A marker at (x, y, z): contacts 0.1 apart along x (10 px), the stem 0.1 along +y (5 px up).
GlyphShape marker(double x, double y, double z = 0.0) {
  GlyphShape g;
  g.handle = Eigen::Vector3d(x, y, z);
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
  EXPECT_EQ(picker.pick(v, {104, 50}).index, 0);  // on 0's contact line, 11 px from 1's
  EXPECT_NEAR(picker.pick(v, {104, 50}).distance_px, 0.0, 1e-9);
  EXPECT_EQ(picker.pick(v, {100, 46}).index, 0);  // on 0's stem (5 px up)
  EXPECT_EQ(picker.pick(v, {50, 25}).index, 2);
  EXPECT_EQ(picker.pick(v, {180, 90}).index, -1);  // > 8 px from every marker
  PickParams tight;
  tight.radius_px = 3;
  EXPECT_EQ(picker.pick(v, {100, 55}, tight).index, -1);  // 5 px below the contact line
  EXPECT_EQ(picker.pick(v, {100, 55}).index, 0);
}

TEST(ScreenPicker, CandidatesAreEveryMarkerInReachNearestFirst) {
  ScreenPicker picker;
  // Three markers 2 px apart in y around one spot, a fourth far away.
  picker.setGlyphs({marker(0, 0.04), marker(0, 0), marker(0, -0.04), marker(0.8, 0.8)});
  // Contact lines at y = 48, 50 and 52 px (x 95-105); stems at x = 100. The click is 1 px from
  // the first two lines (a tie at the same depth: the lower index first) and 3 px from the third.
  const auto c = picker.candidates(orthoView(), {104, 49});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].index, 0);
  EXPECT_EQ(c[1].index, 1);
  EXPECT_EQ(c[2].index, 2);
  EXPECT_NEAR(c[0].distance_px, 1.0, 1e-9);
  EXPECT_NEAR(c[1].distance_px, 1.0, 1e-9);
  EXPECT_NEAR(c[2].distance_px, 3.0, 1e-9);
}

TEST(ScreenPicker, TiesGoToTheNearerMarker) {
  ScreenPicker picker;
  picker.setGlyphs({marker(0, 0, 1.0), marker(0, 0, -1.0)});  // same pixels, second nearer
  EXPECT_EQ(picker.pick(orthoView(), {100, 50}).index, 1);
}

TEST(ScreenPicker, AMarkerBehindTheObjectIsNeverPickedThroughIt) {
  const ViewProjection v = orthoView();
  // A wall at z = 0 over x in [-0.3, 0.3] (px 70-130); one marker behind it at the click, one in
  // front of it 6 px above (its contact line at y = 44 px, its stem going up from there).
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

TEST(ScreenPicker, OnlyOutlinedGlyphsArePickedByTheirOutline) {
  GlyphShape a = marker(0.5, 0.5);
  a.segments = {{-0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}};  // an outline through (100, 50)
  ScreenPicker picker;
  picker.setGlyphs({a});
  const ViewProjection v = orthoView();
  EXPECT_EQ(picker.pick(v, {80, 50}).index, -1);
  picker.setOutlined({1});
  EXPECT_EQ(picker.pick(v, {80, 50}).index, 0);
  picker.setOutlined({});
  EXPECT_EQ(picker.pick(v, {80, 50}).index, -1);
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
  EXPECT_TRUE(s.approach.isApprox(-Eigen::Vector3d::UnitZ()));
}

}  // namespace
}  // namespace palpate::widgets

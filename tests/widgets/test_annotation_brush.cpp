// The annotation brush without any GL (widgets/annotation_brush.h): known projections of a
// sphere, so that what the brush may paint is known exactly; and the painting's undo, redo and
// restore from committed strokes.

#include <cmath>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/widgets/annotation_brush.h"
#include "saliency_shapes.h"

namespace palpate::widgets {
namespace {

using study::AnnotationStroke;
using study::StrokeKind;

// Orthographic: world x, y in [-0.1, 0.1] m fill 400 x 400 px (2000 px/m); the camera looks
// along +z, so larger z is farther (NDC and eye depth alike) and the sphere's front is z < 0.
ViewProjection sphereView() {
  ViewProjection v;
  v.width = v.height = 400;
  v.world_to_ndc = Eigen::Matrix4d::Identity();
  v.world_to_ndc(0, 0) = v.world_to_ndc(1, 1) = 10.0;
  v.world_to_ndc(2, 2) = 0.5;
  v.world_to_eye = Eigen::Matrix4d::Identity();
  v.world_to_eye(2, 2) = -1.0;  // eye depth = z
  return v;
}

Cloud withoutNormals(Cloud c) {
  for (auto& p : c.points) p.normal_x = p.normal_y = p.normal_z = std::nanf("");
  return c;
}

TEST(AnnotationBrush, PaintingTheFrontOfASpherePaintsNoPointOfItsBack) {
  // 4000 points on r = 50 mm: spacing about 2.8 mm = 5.6 px; splats of 4 px, 3 mm tolerance.
  const ViewProjection view = sphereView();
  for (const bool normals : {true, false}) {
    const Cloud sphere =
        normals ? test::shapeSphere(0.05, 4000) : withoutNormals(test::shapeSphere(0.05, 4000));
    const DepthOccluder occluder(sphere, view, 4.0, 0.003);
    // A brush covering the whole disc (radius 110 px > the sphere's 100 px).
    const std::vector<int> painted =
        pointsUnderBrush(sphere, view, occluder, Eigen::Vector2d(200, 200), 110.0);
    std::size_t front = 0, front_painted = 0;
    for (int i : painted) {
      // With normals, no point of the back half (z > 0, facing away) is painted. Without them
      // the depth test alone decides: a point is painted only within the 3 mm tolerance of the
      // surface drawn at its pixel, which at the rim (where the front's depth is about 0) lets
      // through points up to 3 mm behind the silhouette, never farther.
      EXPECT_LT(sphere[i].z, normals ? 0.0f : 0.003f)
          << "point " << i << (normals ? " (normals)" : " (no normals)");
    }
    for (std::size_t i = 0; i < sphere.size(); ++i) {
      // The front cap that faces the camera squarely (|z| > 0.8 r): all of it paints. (Nearer
      // the rim the surface's slope exceeds 0.75, and a 4 px splat of constant depth, 2 mm wide,
      // can stand more than the 3 mm tolerance in front of its neighbour: the occluder's own
      // approximation, docs/subject_view.md.)
      if (sphere[i].z < -0.04f) {
        ++front;
        front_painted += std::binary_search(painted.begin(), painted.end(), static_cast<int>(i));
      }
    }
    EXPECT_EQ(front_painted, front) << (normals ? "normals" : "no normals");
    EXPECT_GT(front, 300u);
  }
}

TEST(AnnotationBrush, TheDiscIsInScreenPixels) {
  const ViewProjection view = sphereView();
  const Cloud sphere = test::shapeSphere(0.05, 4000);
  const DepthOccluder occluder(sphere, view, 4.0, 0.003);
  // 20 px at 2000 px/m = 10 mm around the front pole (0, 0, -0.05), which projects to (200, 200).
  const std::vector<int> painted =
      pointsUnderBrush(sphere, view, occluder, Eigen::Vector2d(200, 200), 20.0);
  ASSERT_FALSE(painted.empty());
  for (std::size_t i = 0; i < sphere.size(); ++i) {
    const double r_px = 2000.0 * std::hypot(sphere[i].x, sphere[i].y);
    const bool in = std::binary_search(painted.begin(), painted.end(), static_cast<int>(i));
    if (sphere[i].z < 0 && r_px < 19.9) {
      EXPECT_TRUE(in) << i;
    }
    if (r_px > 20.1) {
      EXPECT_FALSE(in) << i;
    }
  }
  EXPECT_THROW(pointsUnderBrush(sphere, view, occluder, Eigen::Vector2d(0, 0), 0.0), Error);
}

TEST(AnnotationBrush, StrokesUndoRedoAndRestore) {
  AnnotationBrush brush(10);
  AnnotationStroke s;
  EXPECT_FALSE(brush.endStroke(5, Pose::Identity(), s));  // nothing changed: nothing to commit
  EXPECT_EQ(brush.apply({1, 2, 3}), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(brush.apply({3, 4}), (std::vector<int>{4}));  // 3 is painted already
  std::vector<AnnotationStroke> committed;
  ASSERT_TRUE(brush.endStroke(5, Pose::Identity(), s));
  EXPECT_EQ(s.kind, StrokeKind::kPaint);
  EXPECT_EQ(s.points, (std::vector<int>{1, 2, 3, 4}));
  committed.push_back(s);
  brush.setErase(true);
  brush.apply({0, 2});  // 0 is not painted: only 2 changes
  ASSERT_TRUE(brush.endStroke(8, Pose::Identity(), s));
  EXPECT_EQ(s.kind, StrokeKind::kErase);
  EXPECT_EQ(s.points, (std::vector<int>{2}));
  committed.push_back(s);
  EXPECT_EQ(brush.painted(), 3u);
  ASSERT_TRUE(brush.undo(Pose::Identity(), s));  // the erase undone: 2 painted again
  EXPECT_EQ(s.kind, StrokeKind::kUndo);
  EXPECT_EQ(s.value, 1);
  committed.push_back(s);
  EXPECT_EQ(brush.painted(), 4u);
  ASSERT_TRUE(brush.undo(Pose::Identity(), s));  // the paint undone: nothing painted
  committed.push_back(s);
  EXPECT_EQ(brush.painted(), 0u);
  EXPECT_FALSE(brush.undo(Pose::Identity(), s));
  ASSERT_TRUE(brush.redo(Pose::Identity(), s));  // the paint again
  EXPECT_EQ(s.kind, StrokeKind::kRedo);
  committed.push_back(s);
  EXPECT_EQ(brush.labels(), study::replayStrokes(10, committed));

  // A resumed trial: the same labels and the same undo / redo stacks.
  AnnotationBrush resumed(10);
  resumed.restore(committed);
  EXPECT_EQ(resumed.labels(), brush.labels());
  AnnotationStroke a, b;
  ASSERT_TRUE(resumed.redo(Pose::Identity(), a));
  ASSERT_TRUE(brush.redo(Pose::Identity(), b));
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(resumed.labels(), brush.labels());
  EXPECT_EQ(resumed.painted(), 3u);  // the erase redone
}

}  // namespace
}  // namespace palpate::widgets

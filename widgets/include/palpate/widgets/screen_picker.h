#pragma once

#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate::widgets {

// Dimensions of the gripper outline drawn for a grasp (m), in the grasp frame of
// docs/subject_view.md (x approach, y closing, z hand axis; origin midway between the pad
// centres). Defaults are the Hand-E with tactile pads: fingertips 30 mm ahead of the origin, the
// palm face 60 mm behind the tips.
struct GripperOutline {
  double tip_offset = 0.030;        // origin to fingertips along +x, > 0
  double finger_depth = 0.060;      // fingertip to palm face along -x, > 0
  double finger_thickness = 0.012;  // finger extent along y outside the pad face, >= 0
  double stem_length = 0.040;       // wrist line behind the palm along -x, >= 0
  double marker_stem = 0.008;       // the mark's stem, back along -x from where it starts, >= 0
  double pad_length = 0.055;        // tactile pad along x, centred on the origin, > 0
  double pad_width = 0.030;         // tactile pad along z, centred on the origin, > 0
};

// What the view and the picker know of one grasp, in world coordinates (m). Its mark (the only
// part that can be clicked) is the two pad contact points as dots and a short stem from where
// the approach axis meets the object's surface back along the approach (where the hand comes
// in); the full outline is drawn only for the hovered grasp.
struct GlyphShape {
  Eigen::Vector3d handle = Eigen::Vector3d::Zero();  // the grasp origin (between the pads)
  Eigen::Vector3d contacts[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d stem_base = Eigen::Vector3d::Zero();  // the stem's start (handle until snapped)
  Eigen::Vector3d stem_end = Eigen::Vector3d::Zero();   // stem_base - marker_stem * approach
  Eigen::Vector3d approach = Eigen::Vector3d::UnitX();  // unit, towards the object
  std::vector<Eigen::Vector3d> segments;                // the gripper outline (points 2k, 2k+1)
};

// The outline of a parallel-jaw gripper at a grasp: both fingers (inner faces at y = +-width/2,
// from the tips back to the palm), the palm bar joining them, and the stem towards the wrist;
// and the light marker: contacts at +-width/2 along the closing axis (the pads' faces), the stem.
GlyphShape gripperGlyph(const Grasp& grasp, const GripperOutline& outline = {});

// Moves a glyph's contacts onto the object: of the cloud points between the pads (within the
// pads' extent along x and z, and at most 5 mm outside the opening along y), the one with the
// smallest y becomes contact 0 and the one with the largest y contact 1 (each moved 1.5 mm
// outwards along the closing axis, so a surface drawn through the point leaves its dot whole),
// so the mark shows where the pads touch. The stem starts where the approach axis enters the
// object: of the points within 4 mm of the axis, the one farthest back along the approach (smallest
// x), so the stem stands on the surface the hand comes in over. `near` are the indices of the cloud
// points to consider (e.g. a radius search around the grasp origin). What finds no point stays put.
void snapContacts(GlyphShape& glyph, const Grasp& grasp, const Cloud& cloud,
                  const std::vector<int>& near, const GripperOutline& outline = {});

// Distance from p to the segment [a, b] (a point when a == b), in the units of the arguments.
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b);

// World -> widget pixels for one view: the camera's composite projection (world -> normalized
// device coordinates, as vtkCamera::GetCompositeProjectionTransformMatrix), the view transform
// (world -> eye, for depths in metres) and the widget size in logical pixels. Widget pixels have
// their origin at the top-left (Qt), y down.
struct ViewProjection {
  Eigen::Matrix4d world_to_ndc = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d world_to_eye = Eigen::Matrix4d::Identity();
  int width = 1;   // px, > 0
  int height = 1;  // px, > 0

  // Widget position (px) and NDC depth in [-1, 1] (smaller is nearer); false when the point is
  // behind the camera or outside the near/far range.
  bool project(const Eigen::Vector3d& world, Eigen::Vector2d& pixel, double& depth) const;
  // Distance in front of the camera along its view direction (m; eye-space -z).
  double eyeDepth(const Eigen::Vector3d& world) const;
};

// The object's visible surface as one view sees it: the cloud's points splatted into a coarse
// buffer of eye depths (the nearest per cell), so that a marker point can be tested against the
// object (docs/subject_view.md). A point is hidden when it lies more than
// `tolerance_m` behind the surface drawn at its pixel. Default-constructed, it hides nothing.
class DepthOccluder {
 public:
  DepthOccluder() = default;
  // splat_radius_px: the drawn point radius (px, > 0); cell_px: buffer cell size (px, >= 1);
  // tolerance_m >= 0. Non-finite points are skipped.
  DepthOccluder(const Cloud& cloud, const ViewProjection& view, double splat_radius_px,
                double tolerance_m, int cell_px = 2);
  bool visible(const Eigen::Vector3d& world) const;
  bool visibleAt(const Eigen::Vector2d& pixel, double eye_depth) const;
  bool empty() const { return depth_.empty(); }
  // The share of the buffer's cells the object covers, for tests.
  double coverage() const;

 private:
  ViewProjection view_;
  int cell_ = 2, cols_ = 0, rows_ = 0;
  double tolerance_ = 0.0;
  std::vector<float> depth_;  // +inf where the object is not drawn
};

struct PickParams {
  double radius_px = 8.0;  // a click farther than this from every visible marker picks nothing, > 0
};

struct PickResult {
  int index = -1;            // into the glyph list; -1 = nothing near the click
  double distance_px = 0.0;  // from the click to the glyph's nearest visible part
  double depth = 0.0;        // NDC depth of that part (smaller is nearer)
};

// The cloud point a click at `click` (widget px) lands on: of the finite points projecting within
// `radius_px`, the nearest to the camera (the visible surface); -1 when none. Linear in points.
int nearestProjectedPoint(const Cloud& cloud, const ViewProjection& view,
                          const Eigen::Vector2d& click, double radius_px = 6.0);

// Nearest-mark search in screen space (docs/subject_view.md): each glyph's mark (the stem,
// sampled, and the two contact dots; never the outline) is projected with the view's matrix and
// tested against the occluder, and the click's distance to the visible pieces is measured. Hidden
// parts never count, so a marker behind the object is never picked through it. Ties go to the
// nearer part (depth), then the lower index. Exact up to the sampling (a few px) and linear in the
// number of glyphs.
class ScreenPicker {
 public:
  void setGlyphs(std::vector<GlyphShape> glyphs);
  const std::vector<GlyphShape>& glyphs() const { return glyphs_; }
  // Every glyph with a visible part within params.radius_px of the click, nearest first (the
  // order Tab cycles through). Throws palpate::Error for an empty view.
  std::vector<PickResult> candidates(const ViewProjection& view, const Eigen::Vector2d& click,
                                     const PickParams& params = {},
                                     const DepthOccluder* occluder = nullptr) const;
  PickResult pick(const ViewProjection& view, const Eigen::Vector2d& click,
                  const PickParams& params = {}, const DepthOccluder* occluder = nullptr) const;

  // For each glyph a pixel on a visible part of its mark (the visible sample nearest the stem's
  // end, else a contact dot), NaN when no part is visible or in front of the camera.
  std::vector<Eigen::Vector2d> visibleAnchors(const ViewProjection& view,
                                              const DepthOccluder* occluder = nullptr) const;
  // Every visible sample of glyph i's mark (widget px): the stem from its outer end, then the
  // contact dots. Throws palpate::Error for an index outside the glyphs.
  std::vector<Eigen::Vector2d> visiblePoints(std::size_t i, const ViewProjection& view,
                                             const DepthOccluder* occluder = nullptr) const;

 private:
  struct Sample {
    Eigen::Vector2d px;
    double depth = 0.0;
    bool visible = false;
  };
  // The glyph's pickable polylines, sampled and projected (runs of samples; a run ends a piece).
  void sampleGlyph(std::size_t i, const ViewProjection& view, const DepthOccluder* occluder,
                   std::vector<std::vector<Sample>>& runs) const;

  std::vector<GlyphShape> glyphs_;
};

}  // namespace palpate::widgets

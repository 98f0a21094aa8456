#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/types.h"
#include "palpate/widgets/camera_pose.h"
#include "palpate/widgets/point_layers.h"
#include "palpate/widgets/screen_picker.h"

class vtkRenderer;

namespace palpate::widgets {

// Per-glyph state bits, as the GraspListModel says (Fig. 6 colours).
enum GlyphStateBits : std::uint8_t {
  kGlyphPool = 0,
  kGlyphSubject = 1,    // green
  kGlyphAlgorithm = 2,  // blue
  kGlyphHovered = 4,    // yellow, drawn widest
};

// Everything a 3D view of one object shows; used by CloudView (interactive) and renderOffscreen
// (screenshots), so both draw the same thing.
struct SceneContent {
  CloudConstPtr cloud;  // required for a view with a cloud; may be null (glyphs only)
  CloudGrid grid;       // the cloud's depth grid (empty: the cloud's own organization, if any)
  PointLayers layers;
  std::vector<TactilePose> tactile_poses;
  std::vector<Grasp> grasps;          // the pool
  std::vector<int> subject_pick_ids;  // in pick order (the marks' numbers)
  std::vector<int> algorithm_pick_ids;
  GripperOutline outline;
};

// The VTK side of a 3D view: owns the actors of every layer on one renderer (3D Slicer's
// displayable manager). Only this class and CloudView touch VTK actors. Non-finite points are not
// drawn. Not thread-safe; use it from the thread that renders.
class CloudScene {
 public:
  explicit CloudScene(vtkRenderer* renderer);
  ~CloudScene();
  CloudScene(const CloudScene&) = delete;
  CloudScene& operator=(const CloudScene&) = delete;

  // Replaces the cloud and its layers. `grid` gives each point's depth-grid cell (e.g. a
  // capture's CaptureResult::grid); empty = the cloud's own organization when it is organized.
  // Throws palpate::Error (validateLayers, validateGrid), and when no point is finite. The colour
  // layer falls back to RGB when the current one is absent.
  void setCloud(CloudConstPtr cloud, const PointLayers& layers = {}, const CloudGrid& grid = {});
  // kSurface by default. Rebuilds what is drawn of the current cloud.
  void setObjectStyle(ObjectStyle style);
  ObjectStyle objectStyle() const;
  // What the current cloud is drawn as (kSurface: one of the two; kPoints: neither).
  bool drawnAsGridSurface() const;
  bool drawnAsSplats() const;
  std::size_t surfaceTriangles() const;  // of the surface drawn now (0 for points)
  // Missing grid samples the drawn surface fills (display only; 0 for splats and points).
  std::size_t surfaceFilledCells() const;
  // Throws palpate::Error when the layer's array was not given.
  void setColorLayer(ColorLayer layer);
  ColorLayer colorLayer() const;
  bool hasLayer(ColorLayer layer) const;
  // Point size (px) of kPoints and of grid samples in no triangle. 0 (the default) = automatic: the
  // cloud's median point spacing as it projects at the camera's focal distance, so neighbouring
  // points touch and the surface reads as a surface (docs/subject_view.md). Throws palpate::Error
  // for a negative size.
  void setPointSize(double pixels);
  double pointSize() const;     // as drawn in the last frame (px)
  double pointSpacing() const;  // the cloud's median nearest-neighbour distance (m), 0 = none
  // Eye-dome lighting (vtkEDLShading): depth-based shading, so the unlit RGB points show their
  // shape. On by default.
  void setDepthShading(bool on);
  bool depthShading() const;
  // Headlight shading of kPoints through a normal per point (the cloud's own, else estimated
  // once per cloud), for views that cannot run eye-dome lighting (CloudView). Off by default, so
  // colours are drawn as they are. A surface (kSurface) is always shaded.
  void setSurfaceShading(bool on);
  bool surfaceShading() const;

  void setTactilePoses(const std::vector<TactilePose>& poses);
  // Replaces the pool's glyphs (all in state kGlyphPool, no pick order). Each pool grasp is drawn
  // as a light mark (its two pad contacts as dots, a short stem where the hand comes in); a
  // picked grasp as a compact mark of its own (larger dots, a thicker stem; the subject's
  // numbered in pick order); only the hovered grasp with its full gripper outline
  // (docs/subject_view.md).
  void setGrasps(const std::vector<Grasp>& grasps, const GripperOutline& outline = {});
  // One state per grasp (GlyphStateBits); throws palpate::Error when the size differs. A change
  // of the hover only recolours markers and rebuilds the hovered outline.
  void setGlyphStates(const std::vector<std::uint8_t>& states);
  // Rows of the subject's picks in pick order: each pick's mark is numbered 1, 2, ... Throws
  // palpate::Error for a row outside the grasps.
  void setPickOrder(const std::vector<int>& rows);
  // The pick numbers drawn in the last frame: (number, row) of each one whose stem's end is in
  // sight.
  std::vector<std::pair<int, int>> shownPickNumbers() const;
  const std::vector<GlyphShape>& glyphShapes() const;
  // The pool markers' opacity in [0, 1] (1 by default).
  void setPoolOpacity(double opacity);
  double poolOpacity() const;
  // The view's background (RGB in [0, 1]; dark blue-grey by default). The dimmed markers are
  // mixed towards it. Throws palpate::Error for a channel outside [0, 1].
  void setBackground(const double rgb[3]);
  // One flag per grasp: its marker is drawn faded because both its contacts are hidden behind the
  // object from the current camera (updated before every frame).
  const std::vector<char>& dimmedGlyphs() const;
  // The object's depth as a view of width x height px sees it (for picking: markers behind the
  // object are not picked through it). Cached until the camera, the size or the cloud changes.
  const DepthOccluder& occluder(int width, int height) const;

  void setOverlayVisible(Overlay overlay, bool visible);
  bool overlayVisible(Overlay overlay) const;

  // Everything at once (what the offscreen renderer does).
  void setContent(const SceneContent& content);

  // Camera. resetView frames the object (the cloud, not the pool) to fill the view, keeping the
  // view direction; standard views look at the object along the base frame's axes (Z up), framed
  // the same way. Framing uses the renderer's aspect ratio (its window's size; 4:3 without one).
  void resetView();
  void setStandardView(StandardView view);
  CameraPose cameraPose() const;
  void setCameraPose(const CameraPose& pose);
  // World -> widget pixels for a viewport of width x height px (clipping range refreshed).
  ViewProjection projection(int width, int height) const;
  // VTK's own world -> display conversion (origin bottom-left), to cross-check projection().
  // Needs the renderer to be in a render window of the given size.
  Eigen::Vector2d vtkWorldToDisplay(const Eigen::Vector3d& world) const;

  vtkRenderer* renderer() const;
  // Brings what depends on the camera up to date (point size, dimming); done before every frame
  // by an observer of the renderer, callable directly for a viewport of width x height px.
  void updateForCamera(int width, int height);
  // Geometry rebuilds so far (tests check that hover rebuilds only the highlight).
  int markerRebuilds() const;
  int pickMarkRebuilds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpate::widgets

#pragma once

#include <memory>

#include <QColor>
#include <QImage>
#include <QPointF>
#include <QWidget>

#include "palpate/widgets/camera_pose.h"
#include "palpate/widgets/cloud_scene.h"
#include "palpate/widgets/screen_picker.h"

namespace palpate::widgets {

class GraspListModel;

// The interactive 3D view (QVTKOpenGLNativeWidget): a cloud with toggleable colour layers and
// overlays, the grasp markers of a GraspListModel (the truth), rotate / pan / zoom (VTK's
// trackball camera, pivoting on the object's centre), reset and standard views, hover highlight
// and click picking of the visible mark nearest the cursor (docs/subject_view.md). Tab /
// Shift+Tab step the highlight through the marks within reach of the cursor ("k of m", stopping
// at the first and the last), Space (or a click at the same spot) picks the highlighted one.
// Without OpenGL it shows "3D view unavailable" and every call is a no-op that returns empty
// values; nothing crashes.
//
// The view never changes pick state itself: a click emits glyphClicked(row) and the owner turns
// it into a QUndoCommand (SubjectSelection::toggle).
class CloudView : public QWidget {
  Q_OBJECT
 public:
  explicit CloudView(GraspListModel* model, QWidget* parent = nullptr);
  ~CloudView() override;

  bool glAvailable() const;
  QString unavailableReason() const;
  // Multisamples of the 3D view's frame: VTK's default (8) on a GPU, 0 on a CPU rasterizer
  // (GlSupport::software), where multisampling would multiply the cost of every frame.
  int frameSamples() const;

  // Throws palpate::Error as CloudScene does. `grid`: the cloud's depth grid (TrialScene::grid,
  // LoadedCloud::grid); empty = the cloud's own organization, if any.
  void setCloud(CloudConstPtr cloud, const PointLayers& layers = {}, const CloudGrid& grid = {});
  // New layers for the same cloud (e.g. after the inspector recomputed), keeping the camera and,
  // when still available, the colour layer. Throws palpate::Error as setCloud does.
  void setLayers(const PointLayers& layers);
  CloudConstPtr cloud() const { return cloud_; }
  void setColorLayer(ColorLayer layer);
  ColorLayer colorLayer() const;
  // Surface (the default) or points (supervoxel debugging); keeps the camera.
  void setObjectStyle(ObjectStyle style);
  ObjectStyle objectStyle() const;
  bool hasLayer(ColorLayer layer) const;
  void setTactilePoses(const std::vector<TactilePose>& poses);
  void setGripperOutline(const GripperOutline& outline);
  void setOverlayVisible(Overlay overlay, bool visible);
  bool overlayVisible(Overlay overlay) const;
  // The pool markers' opacity in [0, 1].
  void setPoolOpacity(double opacity);
  // The view's background colour (CloudScene::setBackground; `palpate gui --view-background`).
  void setBackground(const QColor& colour);
  // Clicks and hover do nothing while disabled (e.g. after the subject confirmed).
  void setPickingEnabled(bool enabled) { picking_enabled_ = enabled; }
  void setPickParams(const PickParams& params) { pick_params_ = params; }

  // Frames the object (its centre is the rotation pivot), keeping the view direction.
  void resetView();
  void setStandardView(StandardView view);
  CameraPose cameraPose() const;
  void setCameraPose(const CameraPose& pose);

  // World -> widget pixels for the view as it is now (logical px, origin top-left).
  ViewProjection projection() const;
  // Highlights the grasp with this id as hovering its mark does (e.g. from a list of the picks);
  // -1 or an id not in the pool clears the highlight.
  void setHighlightedGrasp(int grasp_id);
  // "k of m" while several marks are within reach of the cursor (Tab / Shift+Tab step k), ""
  // otherwise.
  QString cycleText() const;

  // A place to click for each visible pool mark: in the pixels of grabFrame()'s image (what
  // --view-screenshot saves), a point on the mark where a click picks exactly that grasp.
  struct MarkTarget {
    int grasp_id = -1;
    int row = -1;
    QPointF pixel;           // in grabFrame()'s image
    bool clickable = false;  // false: covered by nearer marks everywhere; Tab reaches it
  };
  std::vector<MarkTarget> markTargets() const;

  // Every finite sample of the cloud that has a depth-grid cell (setCloud's grid, else the
  // organized cloud's own), with where it projects in grabFrame()'s image (what the gap measure
  // uses: docs/subject_view.md "How it is measured"). Empty without a grid or GL.
  struct SampleTarget {
    int row = -1, col = -1;  // grid cell
    Eigen::Vector3f xyz;     // the sample (m)
    QPointF pixel;           // in grabFrame()'s image; NaN when it does not project
  };
  std::vector<SampleTarget> sampleTargets() const;

  // The glyph a click at `pos` (widget px) would pick (the nearest visible marker); index -1 for
  // none.
  PickResult pickAt(const QPointF& pos) const;
  // Every marker within the pick radius of `pos`, in the order Tab cycles through them: those
  // with a visible contact first, each group nearest first.
  std::vector<PickResult> candidatesAt(const QPointF& pos) const;
  // The occluder of the current view (markers behind the object are hidden by it).
  const DepthOccluder* occluder() const;
  // Per row, a pixel on a visible part of its marker (ScreenPicker::visibleAnchors), NaN when
  // none is visible: where a synthetic click on that marker lands.
  std::vector<Eigen::Vector2d> visibleAnchors() const;
  // The cloud point under a click at `pos` (widget px; nearestProjectedPoint); -1 for none.
  int pointAt(const QPointF& pos, double radius_px = 6.0) const;
  // The VTK widget receiving mouse events (for synthetic clicks in tests); null without GL.
  QWidget* renderWidget() const;

  void render();
  // Renders and reads the frame back (vtkWindowToImageFilter). Null image without GL.
  QImage grabFrame();

  CloudScene* scene() const { return scene_.get(); }

 signals:
  void glyphClicked(int row);
  // Every click (press and release without a drag) at `pos` (widget px), glyph or not.
  void clicked(const QPointF& pos);
  void hoveredChanged(int row);
  // The marks within reach of the cursor changed or Tab stepped: `position` (1-based) of `count`;
  // count <= 1 means nothing to step through (cycleText() is then "").
  void cycleChanged(int position, int count, const QString& text);
  // After an interaction that moved the camera (drag, wheel, reset, standard view).
  void viewChanged(const palpate::widgets::CameraPose& camera);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void syncGlyphs();
  // grabFrame()'s image px per widget px (the device pixel ratio), per axis.
  QPointF frameScale() const;
  void syncStates();
  void noteViewChange();
  void hoverAt(const QPointF& pos);
  void cycle(int step);

  struct Vtk;
  GraspListModel* model_;
  std::unique_ptr<Vtk> vtk_;
  std::unique_ptr<CloudScene> scene_;
  void setHovered(int row);
  void noteCycle();
  CloudConstPtr cloud_;  // what setCloud was given (point picks)
  CloudGrid grid_;
  ScreenPicker picker_;  // the glyphs' shapes, refreshed with the model's grasps
  GripperOutline outline_;
  PickParams pick_params_;
  bool picking_enabled_ = true;
  QPointF press_pos_;
  bool pressed_ = false;
  // Tab cycling: the candidates under the cursor when the mouse last moved, and which is shown.
  QPointF cursor_;
  std::vector<PickResult> cycle_;
  int cycle_pos_ = 0;
  bool cycled_ = false;  // the highlight came from Tab, not from the nearest marker
  CameraPose last_camera_;
  QString unavailable_reason_;
};

}  // namespace palpate::widgets

Q_DECLARE_METATYPE(palpate::widgets::CameraPose)

#pragma once

// The annotation task's brush on the 3D view (docs/subject_view.md "Painting"): the left button
// paints (or erases) the points under a screen-space disc as it is dragged, the right button
// rotates the view as the left one does in the grasp task, the wheel zooms and the middle button
// pans as there. Painted points are drawn over the object's surface in one colour; a circle of
// the brush's radius follows the cursor. Each stroke ends at the button's release and is handed
// out (strokeCommitted) for the owner to commit to the store at once; undo and redo are strokes of
// their own. The selection of points (depth test, undo and redo) is AnnotationBrush's.

#include <memory>
#include <vector>

#include <QObject>
#include <QPointF>

#include "palpate/study/annotation_task.h"
#include "palpate/widgets/annotation_brush.h"

namespace palpate::widgets {

class CloudView;

class AnnotationTool : public QObject {
  Q_OBJECT
 public:
  static constexpr double kMinRadiusPx = 4.0;
  static constexpr double kMaxRadiusPx = 80.0;
  static constexpr double kDefaultRadiusPx = 16.0;

  // Attaches to `view` (its render widget's events and its renderer); inactive until begin().
  explicit AnnotationTool(CloudView* view, QObject* parent = nullptr);
  ~AnnotationTool() override;

  // Starts painting the view's cloud (set on the view first): the labels, undo and redo that
  // `committed` leaves (a resumed trial; AnnotationBrush::restore). Unlocks.
  void begin(const std::vector<study::AnnotationStroke>& committed = {});
  // Off: no brush, nothing drawn, the view's left button rotates again.
  void end();
  bool active() const { return active_; }
  // Locked (after Confirm): the painting stays drawn, the brush paints no more.
  void setLocked(bool locked);
  bool locked() const { return locked_; }

  // Clamped to [kMinRadiusPx, kMaxRadiusPx] (widget px).
  void setRadius(double px);
  double radius() const { return radius_; }
  void setErase(bool erase);
  bool erase() const { return brush_.erase(); }
  // Each emits strokeCommitted when it changed something; false otherwise.
  bool undo();
  bool redo();
  bool canUndo() const { return active_ && !locked_ && brush_.canUndo(); }
  bool canRedo() const { return active_ && !locked_ && brush_.canRedo(); }

  const PointLabels& labels() const { return brush_.labels(); }
  std::size_t painted() const { return brush_.painted(); }
  // The brush circle: shown while the cursor is over the view and the tool is active.
  bool cursorShown() const { return cursor_shown_; }
  QPointF cursorPos() const { return cursor_; }

 signals:
  // A paint or erase stroke ended (button released), or undo / redo: commit it now.
  void strokeCommitted(const palpate::study::AnnotationStroke& stroke);
  // Labels, undo / redo availability, erase or lock changed.
  void paintingChanged();
  void radiusChanged(double px);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct Vtk;
  void paintAlong(const QPointF& from, const QPointF& to);
  bool finishStroke();
  void forwardAsLeft(QObject* watched, QEvent* event);
  void moveCursor(const QPointF& pos, bool shown);
  void redrawPainted();
  void emitCommitted(const study::AnnotationStroke& stroke);

  CloudView* view_;
  std::unique_ptr<Vtk> vtk_;
  AnnotationBrush brush_;
  bool active_ = false;
  bool locked_ = false;
  bool painting_ = false;    // left button held in a stroke
  bool forwarding_ = false;  // a right-button event re-sent as the left button's (rotation)
  double radius_ = kDefaultRadiusPx;
  QPointF last_;
  QPointF cursor_;
  bool cursor_shown_ = false;
};

}  // namespace palpate::widgets

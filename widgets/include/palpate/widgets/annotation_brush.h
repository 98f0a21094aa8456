#pragma once

// The annotation task's brush (docs/method.md "Annotation task"), without any drawing: which
// points a screen-space disc covers, and the painting's state with its undo and redo, each change
// an AnnotationStroke the study commits as it happens (study/annotation_task.h).

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/saliency_scores.h"
#include "palpate/core/types.h"
#include "palpate/study/annotation_task.h"
#include "palpate/widgets/screen_picker.h"

namespace palpate::widgets {

// The points a brush of `radius_px` (widget px, > 0) centred at `centre` paints: finite points
// projecting within the disc that the occluder finds on the visible surface (the depth test of
// picking: a point behind the surface drawn at its pixel is hidden) and whose normal, when they
// have one, faces the camera. Sorted by index. Linear in the points.
std::vector<int> pointsUnderBrush(const Cloud& cloud, const ViewProjection& view,
                                  const DepthOccluder& occluder, const Eigen::Vector2d& centre,
                                  double radius_px);
// The same for a brush dragged from `from` to `to` (one mouse move): the points within
// `radius_px` of the segment, so a fast drag leaves no gaps.
std::vector<int> pointsUnderStroke(const Cloud& cloud, const ViewProjection& view,
                                   const DepthOccluder& occluder, const Eigen::Vector2d& from,
                                   const Eigen::Vector2d& to, double radius_px);

// The painting: per-point labels, the stroke in progress, undo and redo. A stroke lists only the
// points whose label it changed, so undoing it sets exactly those back.
class AnnotationBrush {
 public:
  explicit AnnotationBrush(std::size_t points = 0);

  // Replays committed strokes (a resumed trial): labels, undo and redo stacks as they were.
  void restore(const std::vector<study::AnnotationStroke>& committed);

  void setErase(bool erase) { erase_ = erase; }
  bool erase() const { return erase_; }

  // Adds the points under one brush position to the stroke in progress (starting one if none);
  // returns the points whose label changed now, for the view to recolour.
  std::vector<int> apply(const std::vector<int>& points);
  bool stroking() const { return stroking_; }
  // Ends the stroke in progress: the stroke to commit, or nothing when it changed no label.
  bool endStroke(double brush_px, const Pose& camera, study::AnnotationStroke& out);

  // The stroke to commit that undoes (redoes) the last stroke; false when there is none.
  bool undo(const Pose& camera, study::AnnotationStroke& out);
  bool redo(const Pose& camera, study::AnnotationStroke& out);
  bool canUndo() const { return !done_.empty(); }
  bool canRedo() const { return !undone_.empty(); }

  const PointLabels& labels() const { return labels_; }
  std::size_t painted() const;

 private:
  PointLabels labels_;
  bool erase_ = false;
  bool stroking_ = false;
  std::vector<int> current_;                     // points changed by the stroke in progress
  std::vector<study::AnnotationStroke> done_;    // paint / erase strokes that can be undone
  std::vector<study::AnnotationStroke> undone_;  // undone strokes that can be redone
};

}  // namespace palpate::widgets

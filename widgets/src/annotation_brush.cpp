// The annotation brush (annotation_brush.h).

#include "palpate/widgets/annotation_brush.h"

#include <algorithm>
#include <cmath>

#include "palpate/core/error.h"

namespace palpate::widgets {

using study::AnnotationStroke;
using study::StrokeKind;

std::vector<int> pointsUnderBrush(const Cloud& cloud, const ViewProjection& view,
                                  const DepthOccluder& occluder, const Eigen::Vector2d& centre,
                                  double radius_px) {
  return pointsUnderStroke(cloud, view, occluder, centre, centre, radius_px);
}

std::vector<int> pointsUnderStroke(const Cloud& cloud, const ViewProjection& view,
                                   const DepthOccluder& occluder, const Eigen::Vector2d& from,
                                   const Eigen::Vector2d& to, double radius_px) {
  if (!(radius_px > 0.0)) throw Error("brush: the radius must be > 0 px");
  // The camera's position in the world, for the normals' facing test.
  const Eigen::Matrix4d eye_to_world = view.world_to_eye.inverse();
  const Eigen::Vector3d eye = eye_to_world.block<3, 1>(0, 3);
  const Eigen::Vector3d forward = -eye_to_world.block<3, 1>(0, 2).normalized();
  const bool orthographic = std::abs(view.world_to_ndc(3, 2)) < 1e-12;
  std::vector<int> out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d w(p.x, p.y, p.z);
    Eigen::Vector2d px;
    double depth = 0;
    if (!view.project(w, px, depth) || segmentDistance(px, from, to) > radius_px) continue;
    const Eigen::Vector3d n(p.normal_x, p.normal_y, p.normal_z);
    if (n.allFinite()) {
      const Eigen::Vector3d to_eye = orthographic ? Eigen::Vector3d(-forward) : (eye - w);
      if (n.dot(to_eye) <= 0.0) continue;  // a back face
    }
    if (!occluder.empty() && !occluder.visibleAt(px, view.eyeDepth(w))) continue;
    out.push_back(static_cast<int>(i));
  }
  return out;
}

AnnotationBrush::AnnotationBrush(std::size_t points) : labels_(points, 0) {}

void AnnotationBrush::restore(const std::vector<AnnotationStroke>& committed) {
  std::fill(labels_.begin(), labels_.end(), 0);
  done_.clear();
  undone_.clear();
  current_.clear();
  stroking_ = false;
  for (const AnnotationStroke& s : committed) {
    for (int i : s.points) labels_.at(static_cast<std::size_t>(i)) = s.value;
    if (s.kind == StrokeKind::kPaint || s.kind == StrokeKind::kErase) {
      done_.push_back(s);
      undone_.clear();
    } else if (s.kind == StrokeKind::kUndo && !done_.empty()) {
      undone_.push_back(done_.back());
      done_.pop_back();
    } else if (s.kind == StrokeKind::kRedo && !undone_.empty()) {
      done_.push_back(undone_.back());
      undone_.pop_back();
    }
  }
}

std::vector<int> AnnotationBrush::apply(const std::vector<int>& points) {
  stroking_ = true;
  const std::uint8_t value = erase_ ? 0 : 1;
  std::vector<int> changed;
  for (int i : points) {
    std::uint8_t& l = labels_.at(static_cast<std::size_t>(i));
    if (l == value) continue;
    l = value;
    changed.push_back(i);
  }
  current_.insert(current_.end(), changed.begin(), changed.end());
  return changed;
}

bool AnnotationBrush::endStroke(double brush_px, const Pose& camera, AnnotationStroke& out) {
  stroking_ = false;
  if (current_.empty()) return false;
  out = AnnotationStroke{};
  out.kind = erase_ ? StrokeKind::kErase : StrokeKind::kPaint;
  out.value = erase_ ? 0 : 1;
  std::sort(current_.begin(), current_.end());
  out.points = std::move(current_);
  current_.clear();
  out.brush_px = brush_px;
  out.camera = camera;
  done_.push_back(out);
  undone_.clear();
  return true;
}

bool AnnotationBrush::undo(const Pose& camera, AnnotationStroke& out) {
  if (done_.empty() || stroking_) return false;
  const AnnotationStroke last = done_.back();
  done_.pop_back();
  out = AnnotationStroke{};
  out.kind = StrokeKind::kUndo;
  out.points = last.points;
  out.value = last.value ? 0 : 1;
  out.brush_px = last.brush_px;
  out.camera = camera;
  for (int i : out.points) labels_[static_cast<std::size_t>(i)] = out.value;
  undone_.push_back(last);
  return true;
}

bool AnnotationBrush::redo(const Pose& camera, AnnotationStroke& out) {
  if (undone_.empty() || stroking_) return false;
  const AnnotationStroke again = undone_.back();
  undone_.pop_back();
  out = again;
  out.kind = StrokeKind::kRedo;
  out.camera = camera;
  for (int i : out.points) labels_[static_cast<std::size_t>(i)] = out.value;
  done_.push_back(again);
  return true;
}

std::size_t AnnotationBrush::painted() const {
  return static_cast<std::size_t>(std::count(labels_.begin(), labels_.end(), 1));
}

}  // namespace palpate::widgets

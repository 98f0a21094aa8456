// CloudScene's camera: framing on the object's centre (the rotation pivot), standard views,
// poses and the world -> pixel projection (docs/subject_view.md "Framing").

#include <algorithm>
#include <cmath>
#include <limits>

#include <vtkCamera.h>
#include <vtkMath.h>
#include <vtkMatrix4x4.h>

#include "cloud_scene_impl.h"

namespace palpate::widgets {
namespace {
// The object fills this share of the view's height or width when framed.
constexpr double kFrameFill = 0.85;
// Across, with the colour bar (from 0.88 of the width): the object's half-width at most this
// share of the view's half-width, so it ends at 0.86.
constexpr double kBarFreeFill = 0.72;
}  // namespace

// The camera's clipping range over the cloud and the overlays (the shared camera's range must
// hold both layers; the renderer's own reset sees only the cloud).
void CloudScene::Impl::resetClipping() {
  if (overlay.Get() == renderer.Get()) {
    renderer->ResetCameraClippingRange();
    return;
  }
  double a[6], b[6];
  renderer->ComputeVisiblePropBounds(a);
  overlay->ComputeVisiblePropBounds(b);
  if (!vtkMath::AreBoundsInitialized(b)) {
    renderer->ResetCameraClippingRange();
    return;
  }
  if (!vtkMath::AreBoundsInitialized(a)) std::copy(b, b + 6, a);
  for (int k = 0; k < 3; ++k) {
    a[2 * k] = std::min(a[2 * k], b[2 * k]);
    a[2 * k + 1] = std::max(a[2 * k + 1], b[2 * k + 1]);
  }
  renderer->ResetCameraClippingRange(a);
}

// Pixels per metre at the focal distance for a viewport height of h px.
double CloudScene::Impl::pixelsPerMetre(int h) const {
  vtkCamera* cam = renderer->GetActiveCamera();
  if (cam->GetParallelProjection()) return h / (2.0 * cam->GetParallelScale());
  const double half = 0.5 * cam->GetViewAngle() * M_PI / 180.0;
  return h / (2.0 * cam->GetDistance() * std::tan(half));
}

double CloudScene::Impl::aspect() const {
  if (renderer->GetRenderWindow()) {
    const int* size = renderer->GetSize();
    if (size[0] > 0 && size[1] > 0) return static_cast<double>(size[0]) / size[1];
  }
  return 4.0 / 3.0;
}

// Places the camera on `back` (unit, focal point to camera) looking at the object's centre (the
// rotation pivot), at the smallest distance at which the object's points fill kFrameFill of the
// view: for a point at lateral offsets (x, y) and height z towards the camera, the camera
// distance D must satisfy |x| <= tx (D - z) and |y| <= ty (D - z).
void CloudScene::Impl::frame(const Eigen::Vector3d& back_in, const Eigen::Vector3d& up_in) {
  vtkCamera* cam = renderer->GetActiveCamera();
  const Eigen::Vector3d back = back_in.normalized();
  const Eigen::Vector3d up = (up_in - up_in.dot(back) * back).normalized();
  const Eigen::Vector3d right = up.cross(back);
  Eigen::Vector3d focal = centre;
  if (samples->empty()) {
    const Eigen::Vector3d pos = focal + back;
    cam->SetFocalPoint(focal.data());
    cam->SetPosition(pos.data());
    cam->SetViewUp(up.data());
    renderer->ResetCamera();
    return;
  }
  const double ty = std::tan(0.5 * cam->GetViewAngle() * M_PI / 180.0) * kFrameFill;
  // With the colour bar shown (operator, saliency), the object stays left of its strip.
  const double tx = ty * aspect() * (color_bar->GetVisibility() ? kBarFreeFill / kFrameFill : 1.0);
  // For a focal point: the smallest distance that holds every sample in the view, and, seen
  // from `from` (0: not yet known), the middle of the samples' projected extent (tangents).
  struct Fit {
    double distance = 0.0;
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
  };
  auto fit = [&](const Eigen::Vector3d& f, double from) {
    Fit out;
    double zmax = -std::numeric_limits<double>::infinity();
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const PointT& p : *samples) {
      const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - f;
      const double x = q.dot(right), y = q.dot(up), z = q.dot(back);
      out.distance = std::max({out.distance, z + std::abs(x) / tx, z + std::abs(y) / ty});
      zmax = std::max(zmax, z);
      if (from > z) {
        const Eigen::Vector2d t(x / (from - z), y / (from - z));
        lo = lo.cwiseMin(t);
        hi = hi.cwiseMax(t);
      }
    }
    out.distance = std::max(out.distance, zmax + 1e-3);
    if (hi.x() >= lo.x()) out.mid = 0.5 * (lo + hi);
    return out;
  };
  // The focal point moves across the view (at the box centre's depth) to the middle of the
  // object's projected extent: a capture seen from one side sits in the view's centre rather
  // than off towards the half of its box that is empty.
  const Fit first = fit(focal, fit(focal, 0.0).distance);
  focal += first.distance * (first.mid.x() * right + first.mid.y() * up);
  const double distance = fit(focal, 0.0).distance;
  const Eigen::Vector3d pos = focal + distance * back;
  cam->SetFocalPoint(focal.data());
  cam->SetPosition(pos.data());
  cam->SetViewUp(up.data());
  if (cam->GetParallelProjection()) {
    double half = 0.0;
    for (const PointT& p : *samples) {
      const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - focal;
      half = std::max({half, std::abs(q.dot(up)), std::abs(q.dot(right)) / aspect()});
    }
    cam->SetParallelScale(std::max(half, 1e-3) / kFrameFill);
  }
  resetClipping();
  framed = true;
  framed_position = pos;
  framed_focal = focal;
  framed_aspect = aspect();
}

// Re-frames along the same direction when the camera is still where frame() put it (the colour
// bar came or went); a camera the user moved stays.
void CloudScene::Impl::reframeIfUntouched() {
  if (!framed || !has_cloud) return;
  vtkCamera* cam = renderer->GetActiveCamera();
  Eigen::Vector3d pos, focal, up;
  cam->GetPosition(pos.data());
  cam->GetFocalPoint(focal.data());
  cam->GetViewUp(up.data());
  const double tol = 1e-9 * std::max(1.0, (pos - focal).norm());
  if ((pos - framed_position).norm() > tol || (focal - framed_focal).norm() > tol) return;
  frame(pos - focal, up);
}

void CloudScene::resetView() {
  Impl& d = *impl_;
  vtkCamera* cam = d.renderer->GetActiveCamera();
  Eigen::Vector3d pos, focal, up;
  cam->GetPosition(pos.data());
  cam->GetFocalPoint(focal.data());
  cam->GetViewUp(up.data());
  Eigen::Vector3d back = pos - focal;
  if (!(back.norm() > 0.0)) back = Eigen::Vector3d(-1, -1, 1);
  d.frame(back, up);
}

void CloudScene::setStandardView(StandardView view) {
  Impl& d = *impl_;
  Eigen::Vector3d dir = -Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitZ();
  // Camera position relative to the centre (base frame: X left-right, Y front-back, Z up).
  switch (view) {
    case StandardView::kFront:
      dir = -Eigen::Vector3d::UnitY();
      break;
    case StandardView::kBack:
      dir = Eigen::Vector3d::UnitY();
      break;
    case StandardView::kLeft:
      dir = -Eigen::Vector3d::UnitX();
      break;
    case StandardView::kRight:
      dir = Eigen::Vector3d::UnitX();
      break;
    case StandardView::kTop:
      dir = Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitY();
      break;
    case StandardView::kBottom:
      dir = -Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitY();
      break;
    case StandardView::kIsometric:
      dir = Eigen::Vector3d(-1, -1, 1).normalized();
      break;
    case StandardView::kCapture:
      dir = Eigen::Vector3d(-1, -1, 1).normalized();
      if (d.surface.poly && d.surface.from_grid && d.surface.has_capture_eye) {
        // From where the camera stood, the image's up as up (a scene's mean facing is its
        // table's normal, which looks down on the objects).
        double b[6];
        d.surface.poly->GetBounds(b);
        const Eigen::Vector3d centre(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
        const Eigen::Vector3d back = d.surface.capture_eye - centre;
        if (back.norm() > 1e-6) {
          dir = back.normalized();
          up = d.surface.capture_up;
          break;
        }
      }
      if (d.surface.poly && d.surface.from_grid && d.surface.facing.norm() > 0.0) {
        dir = d.surface.facing;
        if (std::abs(dir.z()) > 0.95) up = Eigen::Vector3d::UnitY();
      }
      break;
  }
  d.frame(dir, up);
}

CameraPose CloudScene::cameraPose() const {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  CameraPose p;
  cam->GetPosition(p.position.data());
  cam->GetFocalPoint(p.focal_point.data());
  cam->GetViewUp(p.view_up.data());
  p.view_angle_deg = cam->GetViewAngle();
  p.parallel = cam->GetParallelProjection() != 0;
  p.parallel_scale = cam->GetParallelScale();
  return p;
}

void CloudScene::setCameraPose(const CameraPose& p) {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  cam->SetPosition(p.position.data());
  cam->SetFocalPoint(p.focal_point.data());
  cam->SetViewUp(p.view_up.data());
  cam->SetViewAngle(p.view_angle_deg);
  cam->SetParallelProjection(p.parallel ? 1 : 0);
  cam->SetParallelScale(p.parallel_scale);
  impl_->resetClipping();
}

ViewProjection CloudScene::projection(int width, int height) const {
  Impl& d = *impl_;
  d.resetClipping();
  ViewProjection v;
  v.width = width;
  v.height = height;
  vtkMatrix4x4* m = d.renderer->GetActiveCamera()->GetCompositeProjectionTransformMatrix(
      static_cast<double>(width) / std::max(1, height), -1.0, 1.0);
  vtkMatrix4x4* e = d.renderer->GetActiveCamera()->GetViewTransformMatrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      v.world_to_ndc(r, c) = m->GetElement(r, c);
      v.world_to_eye(r, c) = e->GetElement(r, c);
    }
  }
  return v;
}

Eigen::Vector2d CloudScene::vtkWorldToDisplay(const Eigen::Vector3d& w) const {
  vtkRenderer* r = impl_->renderer;
  r->SetWorldPoint(w.x(), w.y(), w.z(), 1.0);
  r->WorldToDisplay();
  double out[3];
  r->GetDisplayPoint(out);
  return {out[0], out[1]};
}

}  // namespace palpate::widgets

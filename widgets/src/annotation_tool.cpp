// The annotation brush on the 3D view (annotation_tool.h; docs/subject_view.md "Painting").

#include "palpate/widgets/annotation_tool.h"

#include <algorithm>
#include <cmath>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <QCoreApplication>
#include <QEvent>
#include <QMouseEvent>
#include <QWidget>

#include "palpate/core/error.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/study_controller.h"

namespace palpate::widgets {

namespace {
// The painted points' colour: a saturated orange, far from the captures' greys and browns.
constexpr double kPaintRgb[3] = {1.0, 0.42, 0.0};
}  // namespace

struct AnnotationTool::Vtk {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkNew<vtkPolyData> painted;
  vtkNew<vtkPolyDataMapper> painted_mapper;
  vtkNew<vtkActor> painted_actor;
  vtkNew<vtkRegularPolygonSource> circle;
  vtkNew<vtkPolyDataMapper2D> circle_mapper;
  vtkNew<vtkActor2D> circle_dark;   // wide, under
  vtkNew<vtkActor2D> circle_light;  // thin, over: the circle reads on any background
};

AnnotationTool::AnnotationTool(CloudView* view, QObject* parent) : QObject(parent), view_(view) {
  PALPATE_CHECK(view_, "AnnotationTool needs a view");
  if (!view_->scene() || !view_->renderWidget()) return;  // no GL: the tool does nothing
  vtk_ = std::make_unique<Vtk>();
  Vtk& v = *vtk_;
  v.renderer = view_->scene()->renderer();
  v.painted_mapper->SetInputData(v.painted);
  v.painted_mapper->ScalarVisibilityOff();
  v.painted_actor->SetMapper(v.painted_mapper);
  v.painted_actor->GetProperty()->SetColor(kPaintRgb[0], kPaintRgb[1], kPaintRgb[2]);
  v.painted_actor->GetProperty()->SetLighting(false);
  v.painted_actor->PickableOff();
  v.painted_actor->VisibilityOff();
  v.renderer->AddActor(v.painted_actor);
  v.circle->SetNumberOfSides(64);
  v.circle->GeneratePolygonOff();
  v.circle->GeneratePolylineOn();
  v.circle_mapper->SetInputConnection(v.circle->GetOutputPort());
  for (vtkActor2D* a : {v.circle_dark.Get(), v.circle_light.Get()}) {
    a->SetMapper(v.circle_mapper);
    a->PickableOff();
    a->VisibilityOff();
    v.renderer->AddActor2D(a);
  }
  v.circle_dark->GetProperty()->SetColor(0.05, 0.05, 0.05);
  v.circle_dark->GetProperty()->SetLineWidth(3.0f);
  v.circle_light->GetProperty()->SetLineWidth(1.0f);
  view_->renderWidget()->installEventFilter(this);
  // After a rotation or zoom the painted points move with the camera (redrawPainted).
  connect(view_, &CloudView::viewChanged, this, [this] {
    if (!active_) return;
    redrawPainted();
    view_->render();
  });
}

AnnotationTool::~AnnotationTool() {
  if (vtk_ && view_->scene()) {
    vtk_->renderer->RemoveActor(vtk_->painted_actor);
    vtk_->renderer->RemoveActor2D(vtk_->circle_dark);
    vtk_->renderer->RemoveActor2D(vtk_->circle_light);
  }
}

void AnnotationTool::begin(const std::vector<study::AnnotationStroke>& committed) {
  const CloudConstPtr cloud = view_->cloud();
  brush_ = AnnotationBrush(cloud ? cloud->size() : 0);
  brush_.restore(committed);
  active_ = vtk_ != nullptr && cloud != nullptr;
  locked_ = false;
  painting_ = false;
  redrawPainted();
  moveCursor(cursor_, false);
  emit paintingChanged();
}

void AnnotationTool::end() {
  active_ = false;
  painting_ = false;
  redrawPainted();
  moveCursor(cursor_, false);
  emit paintingChanged();
}

void AnnotationTool::setLocked(bool locked) {
  if (painting_) finishStroke();
  locked_ = locked;
  moveCursor(cursor_, cursor_shown_ && !locked_);
  emit paintingChanged();
}

void AnnotationTool::setRadius(double px) {
  const double r = std::clamp(px, kMinRadiusPx, kMaxRadiusPx);
  if (r == radius_) return;
  radius_ = r;
  moveCursor(cursor_, cursor_shown_);
  emit radiusChanged(radius_);
}

void AnnotationTool::setErase(bool erase) {
  if (painting_) finishStroke();  // a stroke is all paint or all erase
  if (erase == brush_.erase()) return;
  brush_.setErase(erase);
  moveCursor(cursor_, cursor_shown_);  // the circle's colour says which
  emit paintingChanged();
}

void AnnotationTool::emitCommitted(const study::AnnotationStroke& stroke) {
  redrawPainted();
  view_->render();
  emit strokeCommitted(stroke);
  emit paintingChanged();
}

namespace {
Pose currentCamera(const CloudView& view) {
  try {
    return cameraToPose(view.cameraPose());
  } catch (const Error&) {
    return Pose::Identity();  // a degenerate camera cannot paint anything anyway
  }
}
}  // namespace

bool AnnotationTool::undo() {
  study::AnnotationStroke s;
  if (!active_ || locked_ || painting_ || !brush_.undo(currentCamera(*view_), s)) return false;
  emitCommitted(s);
  return true;
}

bool AnnotationTool::redo() {
  study::AnnotationStroke s;
  if (!active_ || locked_ || painting_ || !brush_.redo(currentCamera(*view_), s)) return false;
  emitCommitted(s);
  return true;
}

void AnnotationTool::paintAlong(const QPointF& from, const QPointF& to) {
  const CloudConstPtr cloud = view_->cloud();
  if (!cloud || cloud->size() != brush_.labels().size()) return;
  const DepthOccluder* occ = view_->occluder();
  const std::vector<int> points =
      pointsUnderStroke(*cloud, view_->projection(), occ ? *occ : DepthOccluder(),
                        {from.x(), from.y()}, {to.x(), to.y()}, radius_);
  if (!brush_.apply(points).empty()) {
    redrawPainted();
    emit paintingChanged();
  }
}

bool AnnotationTool::finishStroke() {
  painting_ = false;
  study::AnnotationStroke s;
  if (!brush_.endStroke(radius_, currentCamera(*view_), s)) return false;
  emitCommitted(s);
  return true;
}

void AnnotationTool::redrawPainted() {
  if (!vtk_) return;
  Vtk& v = *vtk_;
  const CloudConstPtr cloud = view_->cloud();
  const bool show = active_ && cloud && cloud->size() == brush_.labels().size();
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> verts;
  if (show) {
    // Each painted point a little towards the eye (a point spacing), so the surface drawn through
    // it does not cover its dot; sized to about 1.6 spacings as the spacing projects now.
    const CameraPose cam = view_->cameraPose();
    const double spacing =
        view_->scene()->pointSpacing() > 0 ? view_->scene()->pointSpacing() : 0.002;
    const PointLabels& labels = brush_.labels();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (!labels[i]) continue;
      const PointT& p = (*cloud)[i];
      const Eigen::Vector3d w(p.x, p.y, p.z);
      if (!w.allFinite()) continue;
      const Eigen::Vector3d to_eye = (cam.position - w).normalized();
      const Eigen::Vector3d q = w + spacing * to_eye;
      verts->InsertNextCell(1);
      verts->InsertCellPoint(points->InsertNextPoint(q.x(), q.y(), q.z()));
    }
    const double dist = (cam.position - cam.focal_point).norm();
    const int height = std::max(1, view_->renderWidget()->height());
    const double metres_per_px =
        cam.parallel ? 2.0 * cam.parallel_scale / height
                     : 2.0 * dist * std::tan(cam.view_angle_deg * M_PI / 360.0) / height;
    const double size = metres_per_px > 0 ? 1.6 * spacing / metres_per_px : 4.0;
    v.painted_actor->GetProperty()->SetPointSize(static_cast<float>(std::clamp(size, 3.0, 24.0)));
  }
  v.painted->SetPoints(points);
  v.painted->SetVerts(verts);
  v.painted->Modified();
  v.painted_actor->SetVisibility(show && points->GetNumberOfPoints() > 0);
}

void AnnotationTool::moveCursor(const QPointF& pos, bool shown) {
  cursor_ = pos;
  cursor_shown_ = shown && active_ && !locked_;
  if (!vtk_) return;
  Vtk& v = *vtk_;
  const QWidget* w = view_->renderWidget();
  const double ratio = w->devicePixelRatioF();
  // VTK's display coordinates: device pixels, origin bottom-left.
  v.circle->SetCenter(pos.x() * ratio, (w->height() - pos.y()) * ratio, 0.0);
  v.circle->SetRadius(radius_ * ratio);
  if (brush_.erase()) {
    v.circle_light->GetProperty()->SetColor(0.55, 0.85, 1.0);  // erase: light blue
  } else {
    v.circle_light->GetProperty()->SetColor(1.0, 1.0, 1.0);
  }
  v.circle_dark->SetVisibility(cursor_shown_);
  v.circle_light->SetVisibility(cursor_shown_);
  view_->render();
}

void AnnotationTool::forwardAsLeft(QObject* watched, QEvent* event) {
  auto* e = static_cast<QMouseEvent*>(event);
  const Qt::MouseButton button = e->button() == Qt::RightButton ? Qt::LeftButton : e->button();
  Qt::MouseButtons buttons = e->buttons() & ~Qt::RightButton;
  if (e->buttons() & Qt::RightButton) buttons |= Qt::LeftButton;
  QMouseEvent as_left(e->type(), e->localPos(), e->windowPos(), e->screenPos(), button, buttons,
                      e->modifiers());
  forwarding_ = true;
  QCoreApplication::sendEvent(watched, &as_left);
  forwarding_ = false;
}

bool AnnotationTool::eventFilter(QObject* watched, QEvent* event) {
  if (forwarding_ || !active_ || watched != view_->renderWidget()) return false;
  switch (event->type()) {
    case QEvent::MouseButtonPress:
    case QEvent::MouseButtonDblClick: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::RightButton) {
        forwardAsLeft(watched, event);
        return true;
      }
      if (e->button() != Qt::LeftButton || locked_) return false;  // locked: left rotates
      painting_ = true;
      last_ = e->localPos();
      paintAlong(last_, last_);
      moveCursor(last_, true);
      return true;
    }
    case QEvent::MouseMove: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (painting_) {
        paintAlong(last_, e->localPos());
        last_ = e->localPos();
        moveCursor(last_, true);
        return true;
      }
      moveCursor(e->localPos(), true);
      if (e->buttons() & Qt::RightButton) {
        forwardAsLeft(watched, event);
        return true;
      }
      return false;
    }
    case QEvent::MouseButtonRelease: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::RightButton) {
        forwardAsLeft(watched, event);
        return true;
      }
      if (e->button() == Qt::LeftButton && painting_) {
        finishStroke();
        return true;
      }
      return false;
    }
    case QEvent::Leave:
      moveCursor(cursor_, false);
      return false;
    default:
      return false;
  }
}

}  // namespace palpate::widgets

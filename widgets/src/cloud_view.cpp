#include "palpate/widgets/cloud_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <QVTKOpenGLNativeWidget.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkWindowToImageFilter.h>
#include <QEvent>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QVBoxLayout>

#include "palpate/widgets/gl_support.h"
#include "palpate/widgets/grasp_list_model.h"

namespace palpate::widgets {

struct CloudView::Vtk {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkInteractorStyleTrackballCamera> style;
  vtkSmartPointer<vtkCallbackCommand> end_interaction;
};

namespace {
// A press and release closer than this (px, Manhattan) is a click, not a camera drag.
constexpr double kClickSlopPx = 4.0;
}  // namespace

CloudView::CloudView(GraspListModel* model, QWidget* parent) : QWidget(parent), model_(model) {
  qRegisterMetaType<CameraPose>();
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  const GlSupport gl = probeOpenGl();
  if (!gl.available) {
    unavailable_reason_ = gl.reason;
    auto* label =
        new QLabel(QString("<h3>3D view unavailable</h3><p>%1</p><p>Everything else works: panels, "
                           "plots and exports.</p>")
                       .arg(gl.reason.toHtmlEscaped()),
                   this);
    label->setObjectName("unavailableLabel");
    label->setAlignment(Qt::AlignCenter);
    label->setWordWrap(true);
    layout->addWidget(label);
  } else {
    vtk_ = std::make_unique<Vtk>();
    vtk_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    vtk_->renderer = vtkSmartPointer<vtkRenderer>::New();
    vtk_->window->AddRenderer(vtk_->renderer);
    // VTK draws the widget's frame into a framebuffer with 8x multisampling by default; a CPU
    // rasterizer (Xvfb, remote desktops) then shades every fragment eight times. Off there: the
    // points are several pixels wide and the grasp lines read without it (docs/subject_view.md).
    if (gl.software) vtk_->window->SetMultiSamples(0);
    vtk_->widget = new QVTKOpenGLNativeWidget(this);
    vtk_->widget->setObjectName("vtkWidget");
    vtk_->widget->setRenderWindow(vtk_->window);
    vtk_->widget->setMouseTracking(true);
    vtk_->widget->setFocusPolicy(Qt::StrongFocus);  // Tab / Space reach the view
    vtk_->style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
    vtk_->widget->interactor()->SetInteractorStyle(vtk_->style);
    vtk_->end_interaction = vtkSmartPointer<vtkCallbackCommand>::New();
    vtk_->end_interaction->SetClientData(this);
    vtk_->end_interaction->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      static_cast<CloudView*>(self)->noteViewChange();
    });
    vtk_->style->AddObserver(vtkCommand::EndInteractionEvent, vtk_->end_interaction);
    vtk_->widget->installEventFilter(this);
    layout->addWidget(vtk_->widget);
    // One layer here (CloudScene::Impl::overlayFor), so no eye-dome lighting: on one layer it
    // shades the 1 px grasp lines dark.
    scene_ = std::make_unique<CloudScene>(vtk_->renderer);
    scene_->setDepthShading(false);
    scene_->setSurfaceShading(true);  // the depth cue of this view (docs/subject_view.md)
    last_camera_ = scene_->cameraPose();
  }
  if (model_) {
    connect(model_, &GraspListModel::graspsReset, this, &CloudView::syncGlyphs);
    connect(model_, &GraspListModel::subjectPickChanged, this, &CloudView::syncStates);
    connect(model_, &GraspListModel::algorithmPicksChanged, this, &CloudView::syncStates);
    connect(model_, &GraspListModel::hoveredRowChanged, this, &CloudView::syncStates);
    syncGlyphs();
  }
}

CloudView::~CloudView() {
  scene_.reset();  // removes its actors while the renderer is alive
}

bool CloudView::glAvailable() const { return vtk_ != nullptr; }
QString CloudView::unavailableReason() const { return unavailable_reason_; }
int CloudView::frameSamples() const { return vtk_ ? vtk_->window->GetMultiSamples() : 0; }
QWidget* CloudView::renderWidget() const { return vtk_ ? vtk_->widget : nullptr; }

void CloudView::setCloud(CloudConstPtr cloud, const PointLayers& layers, const CloudGrid& grid) {
  if (!scene_) return;
  cloud_ = cloud;
  grid_ = grid;
  scene_->setCloud(std::move(cloud), layers, grid);
  picker_.setGlyphs(scene_->glyphShapes());  // contacts snapped to the new cloud
  syncStates();
  scene_->setStandardView(StandardView::kCapture);
  last_camera_ = scene_->cameraPose();
  render();
}

void CloudView::setLayers(const PointLayers& layers) {
  if (!scene_ || !cloud_) return;
  const CameraPose camera = scene_->cameraPose();
  const ColorLayer layer = scene_->colorLayer();
  scene_->setCloud(cloud_, layers, grid_);
  scene_->setCameraPose(camera);
  if (scene_->hasLayer(layer)) scene_->setColorLayer(layer);
  render();
}

int CloudView::pointAt(const QPointF& pos, double radius_px) const {
  if (!scene_ || !cloud_) return -1;
  return nearestProjectedPoint(*cloud_, projection(), {pos.x(), pos.y()}, radius_px);
}

void CloudView::setColorLayer(ColorLayer layer) {
  if (!scene_) return;
  scene_->setColorLayer(layer);
  render();
}
void CloudView::setObjectStyle(ObjectStyle style) {
  if (!scene_) return;
  scene_->setObjectStyle(style);
  render();
}
ObjectStyle CloudView::objectStyle() const {
  return scene_ ? scene_->objectStyle() : ObjectStyle::kSurface;
}

ColorLayer CloudView::colorLayer() const {
  return scene_ ? scene_->colorLayer() : ColorLayer::kRgb;
}
bool CloudView::hasLayer(ColorLayer layer) const { return scene_ && scene_->hasLayer(layer); }

void CloudView::setTactilePoses(const std::vector<TactilePose>& poses) {
  if (!scene_) return;
  scene_->setTactilePoses(poses);
  render();
}

void CloudView::setGripperOutline(const GripperOutline& outline) {
  outline_ = outline;
  syncGlyphs();
}

void CloudView::setOverlayVisible(Overlay overlay, bool visible) {
  if (!scene_) return;
  scene_->setOverlayVisible(overlay, visible);
  render();
}
void CloudView::setPoolOpacity(double opacity) {
  if (!scene_) return;
  scene_->setPoolOpacity(opacity);
  render();
}

void CloudView::setBackground(const QColor& colour) {
  if (!scene_) return;
  const double rgb[3] = {colour.redF(), colour.greenF(), colour.blueF()};
  scene_->setBackground(rgb);
  render();
}

bool CloudView::overlayVisible(Overlay overlay) const {
  return scene_ && scene_->overlayVisible(overlay);
}

void CloudView::resetView() {
  if (!scene_) return;
  scene_->resetView();
  render();
  noteViewChange();
}

void CloudView::setStandardView(StandardView view) {
  if (!scene_) return;
  scene_->setStandardView(view);
  render();
  noteViewChange();
}

CameraPose CloudView::cameraPose() const { return scene_ ? scene_->cameraPose() : CameraPose{}; }

void CloudView::setCameraPose(const CameraPose& pose) {
  if (!scene_) return;
  scene_->setCameraPose(pose);
  last_camera_ = scene_->cameraPose();  // restoring a pose is not the subject's doing
  render();
}

ViewProjection CloudView::projection() const {
  if (!scene_) return {};
  const QWidget* w = vtk_->widget;
  return scene_->projection(std::max(1, w->width()), std::max(1, w->height()));
}

const DepthOccluder* CloudView::occluder() const {
  if (!scene_ || !cloud_) return nullptr;
  const QWidget* w = vtk_->widget;
  return &scene_->occluder(std::max(1, w->width()), std::max(1, w->height()));
}

std::vector<PickResult> CloudView::candidatesAt(const QPointF& pos) const {
  // Hidden glyphs cannot be clicked.
  if (!scene_ || scene_->glyphShapes().empty() || !scene_->overlayVisible(Overlay::kPool)) {
    return {};
  }
  const DepthOccluder* occ = occluder();
  std::vector<PickResult> c =
      picker_.candidates(projection(), {pos.x(), pos.y()}, pick_params_, occ);
  if (occ) {
    // Markers with a visible contact before those seen only by their stem (contacts behind the
    // object): a marker behind the object never wins over one in front.
    const auto& glyphs = picker_.glyphs();
    std::stable_partition(c.begin(), c.end(), [&](const PickResult& r) {
      const GlyphShape& g = glyphs[static_cast<std::size_t>(r.index)];
      return occ->visible(g.contacts[0]) || occ->visible(g.contacts[1]);
    });
  }
  return c;
}

std::vector<Eigen::Vector2d> CloudView::visibleAnchors() const {
  if (!scene_) return {};
  return picker_.visibleAnchors(projection(), occluder());
}

PickResult CloudView::pickAt(const QPointF& pos) const {
  const std::vector<PickResult> c = candidatesAt(pos);
  return c.empty() ? PickResult{} : c.front();
}

void CloudView::setHovered(int row) {
  if (!model_ || row == model_->hoveredRow()) return;
  model_->setHoveredRow(row);
  emit hoveredChanged(model_->hoveredRow());
}

QString CloudView::cycleText() const {
  if (cycle_.size() < 2) return {};
  return QString("%1 of %2").arg(cycle_pos_ + 1).arg(cycle_.size());
}

void CloudView::noteCycle() {
  emit cycleChanged(cycle_.empty() ? 0 : cycle_pos_ + 1, static_cast<int>(cycle_.size()),
                    cycleText());
}

void CloudView::hoverAt(const QPointF& pos) {
  cursor_ = pos;
  const std::size_t before = cycle_.size();
  cycle_ = candidatesAt(pos);
  cycle_pos_ = 0;
  cycled_ = false;
  setHovered(cycle_.empty() ? -1 : cycle_.front().index);
  if (cycle_.size() >= 2 || before >= 2) noteCycle();
}

void CloudView::cycle(int step) {
  if (cycle_.empty()) return;
  const int n = static_cast<int>(cycle_.size());
  // Stops at the first and the last (no wrap: Tab + Space never lands on a surprise).
  const int next = std::clamp(cycle_pos_ + step, 0, n - 1);
  cycled_ = true;
  cycle_pos_ = next;
  setHovered(cycle_[static_cast<std::size_t>(cycle_pos_)].index);
  noteCycle();
}

void CloudView::setHighlightedGrasp(int grasp_id) {
  if (!model_) return;
  cycle_.clear();
  cycle_pos_ = 0;
  cycled_ = false;
  setHovered(grasp_id < 0 ? -1 : model_->rowOfId(grasp_id));
  noteCycle();
}

std::vector<CloudView::MarkTarget> CloudView::markTargets() const {
  std::vector<MarkTarget> out;
  if (!scene_ || !model_ || !scene_->overlayVisible(Overlay::kPool)) return out;
  const QWidget* w = vtk_->widget;
  const ViewProjection view = projection();
  const DepthOccluder* occ = occluder();
  const QPointF scale = frameScale();
  const double sx = scale.x(), sy = scale.y();
  for (std::size_t i = 0; i < picker_.glyphs().size(); ++i) {
    MarkTarget t;
    t.row = static_cast<int>(i);
    t.grasp_id = model_->grasps()[i].id;
    bool seen = false;
    // The first of the mark's visible points (stem from its outer end, then the dots) where a
    // click at that whole pixel takes this grasp.
    for (const Eigen::Vector2d& p : picker_.visiblePoints(i, view, occ)) {
      const QPointF px(std::round(p.x()), std::round(p.y()));
      if (px.x() < 0 || px.y() < 0 || px.x() >= w->width() || px.y() >= w->height()) continue;
      if (!seen) t.pixel = QPointF(px.x() * sx, px.y() * sy);
      seen = true;
      if (pickAt(px).index == static_cast<int>(i)) {
        t.pixel = QPointF(px.x() * sx, px.y() * sy);
        t.clickable = true;
        break;
      }
    }
    if (seen) out.push_back(t);
  }
  return out;
}

QPointF CloudView::frameScale() const {
  const QWidget* w = vtk_->widget;
  const int* size = vtk_->window->GetSize();
  return {size[0] > 0 ? static_cast<double>(size[0]) / std::max(1, w->width()) : 1.0,
          size[1] > 0 ? static_cast<double>(size[1]) / std::max(1, w->height()) : 1.0};
}

std::vector<CloudView::SampleTarget> CloudView::sampleTargets() const {
  std::vector<SampleTarget> out;
  if (!scene_ || !cloud_) return out;
  const Cloud& cloud = *cloud_;
  const bool own = grid_.empty();
  if (own && cloud.height <= 1) return out;
  if (!own && grid_.size() != cloud.size()) return out;
  const ViewProjection view = projection();
  const QPointF scale = frameScale();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    SampleTarget t;
    t.row = own ? static_cast<int>(i / cloud.width) : grid_.row[i];
    t.col = own ? static_cast<int>(i % cloud.width) : grid_.col[i];
    t.xyz = p.getVector3fMap();
    Eigen::Vector2d px;
    double depth = 0.0;
    t.pixel = view.project(t.xyz.cast<double>(), px, depth)
                  ? QPointF(px.x() * scale.x(), px.y() * scale.y())
                  : QPointF(nan, nan);
    out.push_back(t);
  }
  return out;
}

void CloudView::render() {
  if (vtk_ && vtk_->widget->isVisible()) vtk_->window->Render();
}

QImage CloudView::grabFrame() {
  if (!vtk_ || !vtk_->widget->isVisible()) return {};
  // An explicit Render(), then read back with vtkWindowToImageFilter (which renders once more).
  // QOpenGLWidget::grabFramebuffer() returns black under QT_QPA_PLATFORM=offscreen; this works
  // under both offscreen and xcb.
  vtk_->window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(vtk_->window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  const auto* data = static_cast<const uchar*>(img->GetScalarPointer());
  const int comps = img->GetNumberOfScalarComponents();
  if (!data || dims[0] <= 0 || dims[1] <= 0 || comps < 3) return {};
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  for (int y = 0; y < dims[1]; ++y) {
    const uchar* src = data + static_cast<std::size_t>(dims[1] - 1 - y) * dims[0] * comps;
    uchar* dst = out.scanLine(y);
    for (int x = 0; x < dims[0]; ++x) {
      std::memcpy(dst + 3 * x, src + comps * x, 3);
    }
  }
  return out;
}

void CloudView::syncGlyphs() {
  if (!scene_ || !model_) return;
  scene_->setGrasps(model_->grasps(), outline_);
  picker_.setGlyphs(scene_->glyphShapes());
  cycle_.clear();
  syncStates();
}

void CloudView::syncStates() {
  if (!scene_ || !model_) return;
  const int n = model_->rowCount();
  std::vector<std::uint8_t> states(static_cast<std::size_t>(n), kGlyphPool);
  for (int r = 0; r < n; ++r) {
    std::uint8_t s = kGlyphPool;
    if (model_->subjectPicked(r)) s |= kGlyphSubject;
    if (model_->algorithmPicked(r)) s |= kGlyphAlgorithm;
    if (model_->hoveredRow() == r) s |= kGlyphHovered;
    states[static_cast<std::size_t>(r)] = s;
  }
  scene_->setGlyphStates(states);
  scene_->setPickOrder(model_->subjectPickRows());
  render();
}

void CloudView::noteViewChange() {
  if (!scene_) return;
  const CameraPose pose = scene_->cameraPose();
  if (pose.approx(last_camera_)) return;
  last_camera_ = pose;
  emit viewChanged(pose);
}

bool CloudView::eventFilter(QObject* watched, QEvent* event) {
  if (!vtk_ || watched != vtk_->widget) return QWidget::eventFilter(watched, event);
  switch (event->type()) {
    case QEvent::MouseButtonPress: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::LeftButton) {
        press_pos_ = e->localPos();
        pressed_ = true;
      }
      break;
    }
    case QEvent::MouseButtonRelease: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::LeftButton && pressed_) {
        pressed_ = false;
        const QPointF d = e->localPos() - press_pos_;
        if (picking_enabled_ && model_ && std::abs(d.x()) + std::abs(d.y()) < kClickSlopPx) {
          // After Tab at this spot the highlighted marker is the one meant; else the nearest.
          const QPointF moved = e->localPos() - cursor_;
          const bool same_spot = std::abs(moved.x()) + std::abs(moved.y()) < 1.0;
          int row = -1;
          if (cycled_ && same_spot && model_->hoveredRow() >= 0) {
            row = model_->hoveredRow();
          } else {
            row = pickAt(e->localPos()).index;
          }
          if (row >= 0) emit glyphClicked(row);
        }
        if (std::abs(d.x()) + std::abs(d.y()) < kClickSlopPx) emit clicked(e->localPos());
      }
      break;
    }
    case QEvent::MouseMove: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->buttons() == Qt::NoButton && picking_enabled_ && model_) hoverAt(e->localPos());
      break;
    }
    case QEvent::Enter:
      if (picking_enabled_ && model_) vtk_->widget->setFocus(Qt::MouseFocusReason);
      break;
    case QEvent::KeyPress: {
      auto* e = static_cast<QKeyEvent*>(event);
      if (!picking_enabled_ || !model_) break;
      if (e->key() == Qt::Key_Tab || e->key() == Qt::Key_Backtab) {
        const bool back = e->key() == Qt::Key_Backtab || (e->modifiers() & Qt::ShiftModifier);
        cycle(back ? -1 : 1);
        return true;  // not a focus change
      }
      if (e->key() == Qt::Key_Space) {
        if (model_->hoveredRow() >= 0) emit glyphClicked(model_->hoveredRow());
        return true;
      }
      break;
    }
    case QEvent::Leave:
      if (cycle_.size() >= 2) {
        cycle_.clear();
        noteCycle();
      }
      cycle_.clear();
      cycled_ = false;
      setHovered(-1);
      break;
    default:
      break;
  }
  return false;  // VTK still gets every event (rotate, pan, zoom)
}

}  // namespace palpate::widgets

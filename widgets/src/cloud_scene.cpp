#include "palpate/widgets/cloud_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <pcl/kdtree/kdtree_flann.h>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkEDLShading.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLookupTable.h>
#include <vtkMath.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderStepsPass.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "grasp_layers.h"
#include "palpate/core/error.h"
#include "palpate/widgets/palette.h"
#include "surface_shading.h"

namespace palpate::widgets {
namespace {

// Fig. 3 colours.
constexpr Rgb8 kRegionPoseColour{0, 200, 0};
constexpr Rgb8 kSupervoxelPoseColour{0, 80, 255};

vtkSmartPointer<vtkUnsignedCharArray> colourArray(const char* name, std::size_t n) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

constexpr double kBackground[3] = {0.16, 0.17, 0.20};
// The object fills this share of the view's height or width when framed.
constexpr double kFrameFill = 0.85;
// Automatic point size: this many times the projected point spacing (squares of that side
// overlap their neighbours on an irregular cloud), within [kMinPointPx, kMaxPointPx].
constexpr double kSpacingToSize = 1.3;
constexpr double kMinPointPx = 2.0, kMaxPointPx = 9.0;
// Points kept for framing and spacing (a deterministic stride over the finite points).
constexpr std::size_t kSamplePoints = 4000;

// Median nearest-neighbour distance over up to 1000 points of the cloud (m); 0 for < 2 points.
double medianSpacing(const Cloud& cloud, const std::vector<int>& finite) {
  if (finite.size() < 2) return 0.0;
  auto pts = std::make_shared<Cloud>();
  pts->reserve(finite.size());
  for (int i : finite) pts->push_back(cloud[static_cast<std::size_t>(i)]);
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(pts);
  const std::size_t step = std::max<std::size_t>(1, finite.size() / 1000);
  std::vector<double> d;
  pcl::Indices idx(2);
  std::vector<float> sq(2);
  for (std::size_t i = 0; i < pts->size(); i += step) {
    if (tree.nearestKSearch((*pts)[i], 2, idx, sq) == 2 && sq[1] > 0.0f) {
      d.push_back(std::sqrt(static_cast<double>(sq[1])));
    }
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace

struct CloudScene::Impl {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderer> overlay;  // `renderer` itself or a second layer (overlayFor)
  // Cloud.
  vtkNew<vtkPolyData> cloud_poly;
  vtkNew<vtkPolyDataMapper> cloud_mapper;
  vtkNew<vtkActor> cloud_actor;
  vtkNew<vtkLookupTable> heat_lut;
  vtkNew<vtkScalarBarActor> color_bar;
  PointLayers layers;
  bool has_cloud = false;
  ColorLayer layer = ColorLayer::kRgb;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  CloudPtr samples = std::make_shared<Cloud>();       // for framing
  CloudPtr finite_cloud = std::make_shared<Cloud>();  // for the occluder
  double spacing = 0.0;                               // m
  double point_size = 0.0;                            // px, 0 = automatic
  double drawn_point_size = 3.0;
  std::uint64_t cloud_generation = 0;
  vtkNew<vtkRenderStepsPass> steps;
  vtkNew<vtkEDLShading> edl;
  bool depth_shading = true;
  detail::SurfaceShading shading;  // headlight shading through normals (interactive view)
  vtkNew<vtkCallbackCommand> on_start;
  unsigned long on_start_tag = 0;
  // Camera-dependent state: the occluder (mutable cache) and the dimmed markers.
  struct OccluderKey {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    int w = 0, h = 0;
    std::uint64_t generation = ~0ull;
    double splat = 0.0;
    bool operator==(const OccluderKey& o) const {
      return m == o.m && w == o.w && h == o.h && generation == o.generation && splat == o.splat;
    }
  };
  mutable OccluderKey occluder_key;
  mutable DepthOccluder occluder_cache;
  std::vector<char> dimmed;
  // Overlays.
  vtkNew<vtkPolyData> poses_poly;
  vtkNew<vtkPolyDataMapper> poses_mapper;
  vtkNew<vtkActor> poses_actor;
  detail::GraspLayers grasp_layers;
  std::vector<GlyphShape> glyphs;
  std::vector<Grasp> grasps;
  GripperOutline outline;
  pcl::KdTreeFLANN<PointT> tree;  // on finite_cloud, for snapping contacts
  std::vector<std::uint8_t> states;
  bool visible[5] = {true, true, true, true, true};

  // The overlays (grasps, poses) go on a second layer of the renderer's window, sharing camera and
  // depth but not the eye-dome lighting, which shades thin lines dark. Not in a Qt widget's window
  // (vtkGenericOpenGLRenderWindow): there the second layer drawn after the EDL pass never reaches
  // the widget's frame (VTK 9.1, Qt 5.15, Mesa: the grasps vanished), so CloudView draws
  // everything on one layer without EDL. Without a window, one layer too.
  static vtkRenderer* overlayFor(vtkRenderer* r) {
    vtkRenderWindow* w = r->GetRenderWindow();
    if (!w || w->IsA("vtkGenericOpenGLRenderWindow")) return r;
    vtkRenderer* o = vtkRenderer::New();
    o->SetLayer(r->GetLayer() + 1);
    o->SetPreserveColorBuffer(1);
    o->SetPreserveDepthBuffer(1);
    o->InteractiveOff();
    o->SetActiveCamera(r->GetActiveCamera());
    w->SetNumberOfLayers(std::max(w->GetNumberOfLayers(), r->GetLayer() + 2));
    w->AddRenderer(o);
    return o;
  }

  explicit Impl(vtkRenderer* r) : renderer(r), overlay(overlayFor(r)), grasp_layers(overlay) {
    if (overlay.Get() != r) overlay->UnRegister(nullptr);  // New() above; the smart pointer owns it
    cloud_mapper->SetInputData(cloud_poly);
    cloud_mapper->SetScalarModeToUsePointFieldData();
    cloud_actor->SetMapper(cloud_mapper);
    cloud_actor->GetProperty()->SetPointSize(3.0f);
    cloud_actor->GetProperty()->LightingOff();  // colours are data: show them unshaded
    cloud_actor->VisibilityOff();

    heat_lut->SetNumberOfTableValues(256);
    for (int i = 0; i < 256; ++i) {
      const Rgb8 c = heatColour(i / 255.0);
      heat_lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
    }
    heat_lut->SetNanColor(kNoLabelGrey[0] / 255.0, kNoLabelGrey[1] / 255.0, kNoLabelGrey[2] / 255.0,
                          1.0);
    heat_lut->SetTableRange(0.0, 1.0);
    heat_lut->Build();
    color_bar->SetLookupTable(heat_lut);
    color_bar->SetTitle("Tactile saliency");
    color_bar->SetNumberOfLabels(6);
    color_bar->SetLabelFormat("%.1f");
    color_bar->SetMaximumWidthInPixels(90);
    color_bar->SetPosition(0.88, 0.1);
    color_bar->SetWidth(0.1);
    color_bar->SetHeight(0.8);
    color_bar->GetTitleTextProperty()->SetFontSize(14);
    color_bar->VisibilityOff();

    poses_mapper->SetInputData(poses_poly);
    poses_mapper->SetScalarModeToUseCellData();
    poses_mapper->SetColorModeToDirectScalars();
    poses_actor->SetMapper(poses_mapper);
    poses_actor->GetProperty()->SetLineWidth(3.0f);
    poses_actor->GetProperty()->LightingOff();

    renderer->AddActor(cloud_actor);
    overlay->AddActor(poses_actor);
    renderer->AddActor2D(color_bar);
    // Plain background: with a gradient, QVTKOpenGLNativeWidget (VTK 9.1, Qt 5.15, Mesa) draws
    // the background over the geometry and the view shows nothing else.
    renderer->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
    grasp_layers.setBackground(kBackground);
    edl->SetDelegatePass(steps);
    renderer->SetPass(edl);
  }

  // The camera's clipping range over the cloud and the overlays (the shared camera's range must
  // hold both layers; the renderer's own reset sees only the cloud).
  void resetClipping() {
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
  double pixelsPerMetre(int h) const {
    vtkCamera* cam = renderer->GetActiveCamera();
    if (cam->GetParallelProjection()) return h / (2.0 * cam->GetParallelScale());
    const double half = 0.5 * cam->GetViewAngle() * M_PI / 180.0;
    return h / (2.0 * cam->GetDistance() * std::tan(half));
  }

  void updatePointSize(int h) {
    double size = point_size;
    if (size <= 0.0) {
      size = spacing > 0.0 ? std::clamp(kSpacingToSize * spacing * pixelsPerMetre(h), kMinPointPx,
                                        kMaxPointPx)
                           : 3.0;
    }
    drawn_point_size = size;
    cloud_actor->GetProperty()->SetPointSize(static_cast<float>(size));
  }

  void updateDimmed(int w, int h, const CloudScene& self) {
    if (glyphs.empty() || !has_cloud) return;
    const DepthOccluder& occ = self.occluder(w, h);
    std::vector<char> dim(glyphs.size(), 0);
    for (std::size_t i = 0; i < glyphs.size(); ++i) {
      dim[i] = !occ.visible(glyphs[i].contacts[0]) && !occ.visible(glyphs[i].contacts[1]);
    }
    if (dim != dimmed) {
      dimmed = std::move(dim);
      grasp_layers.setDimmed(dimmed);
    }
  }

  double aspect() const {
    if (renderer->GetRenderWindow()) {
      const int* size = renderer->GetSize();
      if (size[0] > 0 && size[1] > 0) return static_cast<double>(size[0]) / size[1];
    }
    return 4.0 / 3.0;
  }

  // Places the camera on `back` (unit, focal point to camera) so that the object's points fill
  // kFrameFill of the view: for a point at lateral offsets (x, y) and height z towards the
  // camera, the camera distance D must satisfy |x| <= tx (D - z) and |y| <= ty (D - z). Two
  // passes re-centre the focal point on the projected extent.
  void frame(const Eigen::Vector3d& back_in, const Eigen::Vector3d& up_in) {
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
    const double tx = ty * aspect();
    double distance = 1.0;
    for (int pass = 0; pass < 3; ++pass) {
      double need = 0.0, zmax = -std::numeric_limits<double>::infinity();
      for (const PointT& p : *samples) {
        const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - focal;
        const double x = q.dot(right), y = q.dot(up), z = q.dot(back);
        need = std::max({need, z + std::abs(x) / tx, z + std::abs(y) / ty});
        zmax = std::max(zmax, z);
      }
      distance = std::max(need, zmax + 1e-3);
      if (pass == 2) break;
      // Re-centre: the mean of the extreme projected offsets (as tangents) at that distance.
      double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
      for (const PointT& p : *samples) {
        const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - focal;
        const double dz = distance - q.dot(back);
        xmin = std::min(xmin, q.dot(right) / dz);
        xmax = std::max(xmax, q.dot(right) / dz);
        ymin = std::min(ymin, q.dot(up) / dz);
        ymax = std::max(ymax, q.dot(up) / dz);
      }
      focal += distance * (0.5 * (xmin + xmax) * right + 0.5 * (ymin + ymax) * up);
    }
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
  }

  void applyLayer() {
    const char* name = toString(layer);
    if (layer == ColorLayer::kSaliency) {
      cloud_mapper->SetColorModeToMapScalars();
      cloud_mapper->SetLookupTable(heat_lut);
      cloud_mapper->UseLookupTableScalarRangeOn();
    } else {
      cloud_mapper->SetColorModeToDirectScalars();
    }
    cloud_mapper->SelectColorArray(name);
    cloud_mapper->ScalarVisibilityOn();
    cloud_mapper->Modified();
    updateVisibility();
  }

  void updateVisibility() {
    cloud_actor->SetVisibility(has_cloud);
    color_bar->SetVisibility(has_cloud && layer == ColorLayer::kSaliency &&
                             visible[static_cast<int>(Overlay::kColorBar)]);
    poses_actor->SetVisibility(visible[static_cast<int>(Overlay::kTactilePoses)]);
    grasp_layers.setVisibility(visible[static_cast<int>(Overlay::kPool)],
                               visible[static_cast<int>(Overlay::kSubjectPicks)],
                               visible[static_cast<int>(Overlay::kAlgorithmPicks)]);
  }
};

CloudScene::CloudScene(vtkRenderer* renderer) {
  PALPATE_CHECK(renderer != nullptr, "CloudScene needs a renderer");
  impl_ = std::make_unique<Impl>(renderer);
  Impl& d = *impl_;
  d.on_start->SetClientData(this);
  d.on_start->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
    auto* r = static_cast<vtkRenderer*>(caller);
    const int* size = r->GetSize();
    static_cast<CloudScene*>(self)->updateForCamera(size[0], size[1]);
  });
  d.on_start_tag = d.renderer->AddObserver(vtkCommand::StartEvent, d.on_start);
}

CloudScene::~CloudScene() {
  Impl& d = *impl_;
  d.renderer->RemoveObserver(d.on_start_tag);
  d.renderer->RemoveActor(d.cloud_actor);
  d.overlay->RemoveActor(d.poses_actor);
  d.renderer->RemoveActor2D(d.color_bar);
  if (vtkRenderWindow* w = d.renderer->GetRenderWindow()) {
    d.edl->ReleaseGraphicsResources(w);
    if (d.overlay.Get() != d.renderer.Get()) w->RemoveRenderer(d.overlay);
  }
  d.renderer->SetPass(nullptr);
}

void CloudScene::updateForCamera(int width, int height) {
  Impl& d = *impl_;
  if (width <= 0 || height <= 0) return;
  d.resetClipping();
  d.updatePointSize(height);
  d.updateDimmed(width, height, *this);
  double eye[3];
  d.renderer->GetActiveCamera()->GetPosition(eye);
  d.shading.faceCamera(Eigen::Vector3d(eye[0], eye[1], eye[2]));
}

const DepthOccluder& CloudScene::occluder(int width, int height) const {
  Impl& d = *impl_;
  const ViewProjection view = projection(width, height);
  Impl::OccluderKey key;
  key.m = view.world_to_ndc;
  key.w = width;
  key.h = height;
  key.generation = d.has_cloud ? d.cloud_generation : ~0ull - 1;
  key.splat = 0.5 * d.drawn_point_size + 0.5;
  if (!(key == d.occluder_key)) {
    d.occluder_key = key;
    d.occluder_cache = d.has_cloud ? DepthOccluder(*d.finite_cloud, view, key.splat,
                                                   std::max(0.004, 3.0 * d.spacing))
                                   : DepthOccluder();
  }
  return d.occluder_cache;
}

int CloudScene::markerRebuilds() const { return impl_->grasp_layers.rebuilds().markers; }
int CloudScene::outlineRebuilds() const { return impl_->grasp_layers.rebuilds().outlines; }

vtkRenderer* CloudScene::renderer() const { return impl_->renderer; }

void CloudScene::setCloud(CloudConstPtr cloud, const PointLayers& layers) {
  Impl& d = *impl_;
  if (!cloud || cloud->empty()) {
    throw Error("3D view: the cloud is empty; load an object cloud first");
  }
  validateLayers(*cloud, layers);
  std::vector<int> kept;
  kept.reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const PointT& p = (*cloud)[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      kept.push_back(static_cast<int>(i));
    }
  }
  if (kept.empty()) {
    throw Error("3D view: none of the cloud's " + std::to_string(cloud->size()) +
                " points is finite; check the capture");
  }
  const std::size_t n = kept.size();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  auto rgb = colourArray("rgb", n);
  for (std::size_t k = 0; k < n; ++k) {
    const PointT& p = (*cloud)[static_cast<std::size_t>(kept[k])];
    points->SetPoint(static_cast<vtkIdType>(k), p.x, p.y, p.z);
    const unsigned char c[3] = {p.r, p.g, p.b};
    rgb->SetTypedTuple(static_cast<vtkIdType>(k), c);
  }
  // One vertex cell per point, built in one go (offsets 0..n, connectivity 0..n-1).
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (std::size_t k = 0; k <= n; ++k) offsets->SetValue(static_cast<vtkIdType>(k), k);
  for (std::size_t k = 0; k < n; ++k) connectivity->SetValue(static_cast<vtkIdType>(k), k);
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, connectivity);

  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->AddArray(rgb);
  auto addLabels = [&](const std::vector<int>& labels, const char* name) {
    if (labels.empty()) return;
    auto a = colourArray(name, n);
    for (std::size_t k = 0; k < n; ++k) {
      a->SetTypedTuple(static_cast<vtkIdType>(k),
                       labelColour(labels[static_cast<std::size_t>(kept[k])]).data());
    }
    poly->GetPointData()->AddArray(a);
  };
  addLabels(layers.regions, "regions");
  addLabels(layers.supervoxels, "supervoxels");
  if (!layers.saliency.empty()) {
    vtkNew<vtkFloatArray> s;
    s->SetName("saliency");
    s->SetNumberOfValues(static_cast<vtkIdType>(n));
    for (std::size_t k = 0; k < n; ++k) {
      s->SetValue(static_cast<vtkIdType>(k), layers.saliency[static_cast<std::size_t>(kept[k])]);
    }
    poly->GetPointData()->AddArray(s);
  }
  d.cloud_poly->ShallowCopy(poly);
  d.layers = layers;
  d.has_cloud = true;
  ++d.cloud_generation;
  d.finite_cloud = std::make_shared<Cloud>();
  d.finite_cloud->reserve(n);
  for (int i : kept) d.finite_cloud->push_back((*cloud)[static_cast<std::size_t>(i)]);
  d.samples = std::make_shared<Cloud>();
  const std::size_t stride = std::max<std::size_t>(1, n / kSamplePoints);
  for (std::size_t k = 0; k < n; k += stride) d.samples->push_back((*d.finite_cloud)[k]);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const PointT& p : *d.finite_cloud) {
    lo = lo.cwiseMin(Eigen::Vector3d(p.x, p.y, p.z));
    hi = hi.cwiseMax(Eigen::Vector3d(p.x, p.y, p.z));
  }
  d.centre = 0.5 * (lo + hi);  // the box centre: what framing starts from
  d.spacing = medianSpacing(*cloud, kept);
  d.tree.setInputCloud(d.finite_cloud);
  d.shading.setCloud(*d.finite_cloud, d.cloud_poly, d.cloud_actor);
  if (!d.grasps.empty()) {
    // The markers' contacts are snapped to this cloud: rebuild them (not a hover change).
    const std::vector<Grasp> grasps = d.grasps;
    const std::vector<std::uint8_t> states = d.states;
    setGrasps(grasps, d.outline);
    setGlyphStates(states);
  }
  if (!layers.has(d.layer)) d.layer = ColorLayer::kRgb;
  d.applyLayer();
}

void CloudScene::setColorLayer(ColorLayer layer) {
  Impl& d = *impl_;
  if (d.has_cloud && !d.layers.has(layer)) {
    throw Error(std::string("the ") + toString(layer) +
                " layer is not available for this cloud; compute it (palpate saliency) or load "
                "it with the cloud");
  }
  d.layer = layer;
  if (d.has_cloud) d.applyLayer();
}

ColorLayer CloudScene::colorLayer() const { return impl_->layer; }
bool CloudScene::hasLayer(ColorLayer layer) const {
  return impl_->has_cloud && impl_->layers.has(layer);
}
void CloudScene::setPointSize(double pixels) {
  if (!(pixels >= 0.0)) {
    throw Error("point size must be >= 0 px (0 = from the cloud's spacing)");
  }
  impl_->point_size = pixels;
  if (pixels > 0.0) impl_->drawn_point_size = pixels;
  impl_->cloud_actor->GetProperty()->SetPointSize(
      static_cast<float>(pixels > 0.0 ? pixels : impl_->drawn_point_size));
}
double CloudScene::pointSize() const { return impl_->drawn_point_size; }
double CloudScene::pointSpacing() const { return impl_->spacing; }

void CloudScene::setDepthShading(bool on) {
  Impl& d = *impl_;
  d.depth_shading = on;
  d.renderer->SetPass(on ? static_cast<vtkRenderPass*>(d.edl.Get()) : nullptr);
}
bool CloudScene::depthShading() const { return impl_->depth_shading; }

void CloudScene::setSurfaceShading(bool on) {
  Impl& d = *impl_;
  d.shading.setEnabled(on);
  if (d.has_cloud) d.shading.setCloud(*d.finite_cloud, d.cloud_poly, d.cloud_actor);
}
bool CloudScene::surfaceShading() const { return impl_->shading.enabled(); }

void CloudScene::setTactilePoses(const std::vector<TactilePose>& poses) {
  Impl& d = *impl_;
  // Fig. 3: each pose as small axes; the approach (2 cm) ends at the surface point.
  std::vector<Eigen::Vector3d> ends;
  auto colours = colourArray("colours", 3 * poses.size());
  vtkIdType cell = 0;
  for (const TactilePose& pose : poses) {
    const Rgb8 main =
        pose.origin == TactileOrigin::kRegion ? kRegionPoseColour : kSupervoxelPoseColour;
    const Rgb8 dim{static_cast<std::uint8_t>(main[0] / 2), static_cast<std::uint8_t>(main[1] / 2),
                   static_cast<std::uint8_t>(main[2] / 2)};
    const Eigen::Vector3d o = pose.frame.translation();
    const Eigen::Matrix3d r = pose.frame.linear();
    ends.push_back(o - 0.02 * r.col(0));
    ends.push_back(o);
    ends.push_back(o);
    ends.push_back(o + 0.01 * r.col(1));
    ends.push_back(o);
    ends.push_back(o + 0.01 * r.col(2));
    colours->SetTypedTuple(cell++, main.data());
    colours->SetTypedTuple(cell++, dim.data());
    colours->SetTypedTuple(cell++, dim.data());
  }
  detail::fillLines(d.poses_poly, ends);
  d.poses_poly->GetCellData()->SetScalars(colours);
}

void CloudScene::setGrasps(const std::vector<Grasp>& grasps, const GripperOutline& outline) {
  Impl& d = *impl_;
  d.glyphs.clear();
  d.glyphs.reserve(grasps.size());
  d.grasps = grasps;
  d.outline = outline;
  pcl::Indices near;
  std::vector<float> sq;
  std::vector<int> idx;
  for (const Grasp& g : grasps) {
    GlyphShape glyph = gripperGlyph(g, outline);
    if (d.has_cloud) {
      const double r =
          std::sqrt(std::pow(0.5 * outline.pad_length, 2) + std::pow(0.5 * outline.pad_width, 2) +
                    std::pow(0.5 * g.width + 0.005, 2));
      PointT q;
      q.getVector3fMap() = g.position().cast<float>();
      d.tree.radiusSearch(q, r, near, sq);
      idx.assign(near.begin(), near.end());
      snapContacts(glyph, g, *d.finite_cloud, idx, outline);
    }
    d.glyphs.push_back(std::move(glyph));
  }
  d.states.assign(grasps.size(), kGlyphPool);
  d.dimmed.assign(grasps.size(), 0);
  d.grasp_layers.setGlyphs(d.glyphs);
}

void CloudScene::setPoolOpacity(double opacity) {
  if (!(opacity >= 0.0 && opacity <= 1.0)) {
    throw Error("pool opacity must be in [0, 1]");
  }
  impl_->grasp_layers.setPoolOpacity(opacity);
}
double CloudScene::poolOpacity() const { return impl_->grasp_layers.poolOpacity(); }
const std::vector<char>& CloudScene::dimmedGlyphs() const { return impl_->dimmed; }

void CloudScene::setGlyphStates(const std::vector<std::uint8_t>& states) {
  Impl& d = *impl_;
  if (states.size() != d.glyphs.size()) {
    throw Error("glyph states: " + std::to_string(states.size()) + " states for " +
                std::to_string(d.glyphs.size()) + " grasps; set the grasps first");
  }
  d.states = states;
  d.grasp_layers.setStates(states);
}

const std::vector<GlyphShape>& CloudScene::glyphShapes() const { return impl_->glyphs; }

void CloudScene::setOverlayVisible(Overlay overlay, bool visible) {
  Impl& d = *impl_;
  d.visible[static_cast<int>(overlay)] = visible;
  d.updateVisibility();
}

bool CloudScene::overlayVisible(Overlay overlay) const {
  return impl_->visible[static_cast<int>(overlay)];
}

void CloudScene::setContent(const SceneContent& c) {
  if (c.cloud) setCloud(c.cloud, c.layers);
  setTactilePoses(c.tactile_poses);
  setGrasps(c.grasps, c.outline);
  std::unordered_map<int, std::size_t> row;
  for (std::size_t i = 0; i < c.grasps.size(); ++i) row[c.grasps[i].id] = i;
  std::vector<std::uint8_t> states(c.grasps.size(), kGlyphPool);
  auto mark = [&](const std::vector<int>& ids, std::uint8_t bit, const char* what) {
    for (int id : ids) {
      auto it = row.find(id);
      if (it == row.end()) {
        throw Error(std::string(what) + ": grasp id " + std::to_string(id) +
                    " is not in the pool; picks must come from the pool shown");
      }
      states[it->second] |= bit;
    }
  };
  mark(c.subject_pick_ids, kGlyphSubject, "subject picks");
  mark(c.algorithm_pick_ids, kGlyphAlgorithm, "algorithm picks");
  setGlyphStates(states);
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

#include "palpate/widgets/cloud_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "cloud_scene_impl.h"
#include "palpate/core/error.h"
#include "palpate/widgets/palette.h"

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
// Points kept for framing and spacing (a deterministic stride over the finite points).
constexpr std::size_t kSamplePoints = 50000;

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

CloudScene::Impl::Impl(vtkRenderer* r)
    : renderer(r), overlay(overlayFor(r)), grasp_layers(overlay) {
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
  poses_actor->GetProperty()->SetLineWidth(2.0f);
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
  // The view changed shape (docks opened, the window resized) under a camera nobody moved:
  // framed again for the new shape.
  if (d.framed && std::abs(d.aspect() - d.framed_aspect) > 1e-6) d.reframeIfUntouched();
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
  // What is drawn at a point: its square (points), or the surface around it (its triangles or
  // splat reach about one spacing away).
  key.splat = 0.5 * d.drawn_point_size + 0.5;
  if (d.surface.poly) key.splat = std::max(key.splat, std::min(0.75 * d.spacing_px + 0.5, 40.0));
  if (!(key == d.occluder_key)) {
    d.occluder_key = key;
    d.occluder_cache = d.has_cloud ? DepthOccluder(*d.finite_cloud, view, key.splat,
                                                   std::max(0.004, 3.0 * d.spacing))
                                   : DepthOccluder();
  }
  return d.occluder_cache;
}

int CloudScene::markerRebuilds() const { return impl_->grasp_layers.rebuilds().markers; }
int CloudScene::pickMarkRebuilds() const { return impl_->grasp_layers.rebuilds().picks; }

vtkRenderer* CloudScene::renderer() const { return impl_->renderer; }

namespace {

// The finite points of `cloud` as VTK points with one vertex each and the colour arrays of the
// layers (rgb, regions, supervoxels, saliency), aligned with `kept`.
void fillPointPoly(vtkPolyData* out, const Cloud& cloud, const PointLayers& layers,
                   const std::vector<int>& kept) {
  const std::size_t n = kept.size();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  auto rgb = colourArray("rgb", n);
  for (std::size_t k = 0; k < n; ++k) {
    const PointT& p = cloud[static_cast<std::size_t>(kept[k])];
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
  out->ShallowCopy(poly);
}

}  // namespace

// What the mapper draws: the surface (grid triangles, else splats) or the points.
void CloudScene::Impl::buildDisplay() {
  surface = {};
  if (style == ObjectStyle::kSurface) {
    if (!cells.empty()) surface = detail::gridSurface(point_poly, cells);
    if (!surface.poly)
      surface =
          detail::splatSurface(point_poly, *finite_cloud, detail::pointNormals(*finite_cloud));
  }
  if (surface.poly) {
    cloud_poly->ShallowCopy(surface.poly);
    // The surface's normals agree with its triangles' winding; VTK's two-sided headlight shades
    // it from either side.
    shading.clear();
    detail::SurfaceShading::light(cloud_actor, true);
  } else {
    cloud_poly->ShallowCopy(point_poly);
    shading.setCloud(*finite_cloud, cloud_poly, cloud_actor);
  }
  cloud_mapper->Modified();
}

void CloudScene::setCloud(CloudConstPtr cloud, const PointLayers& layers, const CloudGrid& grid) {
  Impl& d = *impl_;
  if (!cloud || cloud->empty()) {
    throw Error("3D view: the cloud is empty; load an object cloud first");
  }
  validateLayers(*cloud, layers);
  validateGrid(*cloud, grid, "3D view");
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
  fillPointPoly(d.point_poly, *cloud, layers, kept);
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
  d.centre = 0.5 * (lo + hi);  // the box centre: the camera's focal point and rotation pivot
  d.spacing = medianSpacing(*cloud, kept);
  d.tree.setInputCloud(d.finite_cloud);
  d.cells = detail::keptCells(*cloud, grid, kept);
  d.buildDisplay();
  if (!d.grasps.empty()) {
    // The markers' contacts are snapped to this cloud: rebuild them (not a hover change).
    const std::vector<Grasp> grasps = d.grasps;
    const std::vector<std::uint8_t> states = d.states;
    const std::vector<int> order = d.pick_order;
    setGrasps(grasps, d.outline);
    setGlyphStates(states);
    setPickOrder(order);
  }
  if (!layers.has(d.layer)) d.layer = ColorLayer::kRgb;
  d.applyLayer();
}

void CloudScene::setObjectStyle(ObjectStyle style) {
  Impl& d = *impl_;
  if (d.style == style) return;
  d.style = style;
  ++d.cloud_generation;  // the occluder follows what is drawn
  if (d.has_cloud) {
    d.buildDisplay();
    d.applyLayer();
  }
}
ObjectStyle CloudScene::objectStyle() const { return impl_->style; }
bool CloudScene::drawnAsGridSurface() const {
  return impl_->surface.poly && impl_->surface.from_grid;
}
std::size_t CloudScene::surfaceTriangles() const {
  return impl_->surface.poly ? impl_->surface.triangles : 0;
}
std::size_t CloudScene::surfaceFilledCells() const {
  return impl_->surface.poly ? impl_->surface.filled_cells : 0;
}
bool CloudScene::drawnAsSplats() const { return impl_->surface.poly && !impl_->surface.from_grid; }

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
  if (d.has_cloud) d.buildDisplay();
}
bool CloudScene::surfaceShading() const { return impl_->shading.enabled(); }

void CloudScene::setTactilePoses(const std::vector<TactilePose>& poses) {
  Impl& d = *impl_;
  // Fig. 3: each pose as small axes; the approach (1 cm, 2 px) ends at the surface point. (2 cm
  // at 3 px hatched the object in the operator's view.)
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
    ends.push_back(o - 0.01 * r.col(0));
    ends.push_back(o);
    ends.push_back(o);
    ends.push_back(o + 0.005 * r.col(1));
    ends.push_back(o);
    ends.push_back(o + 0.005 * r.col(2));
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
  d.pick_order.clear();
  d.grasp_layers.setGlyphs(d.glyphs);
}

void CloudScene::setPoolOpacity(double opacity) {
  if (!(opacity >= 0.0 && opacity <= 1.0)) {
    throw Error("pool opacity must be in [0, 1]");
  }
  impl_->grasp_layers.setPoolOpacity(opacity);
}
double CloudScene::poolOpacity() const { return impl_->grasp_layers.poolOpacity(); }
void CloudScene::setBackground(const double rgb[3]) {
  for (int k = 0; k < 3; ++k) {
    if (!(rgb[k] >= 0.0 && rgb[k] <= 1.0))
      throw Error("background colour channels must be in [0, 1]");
  }
  impl_->renderer->SetBackground(rgb[0], rgb[1], rgb[2]);
  impl_->grasp_layers.setBackground(rgb);
}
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

void CloudScene::setPickOrder(const std::vector<int>& rows) {
  Impl& d = *impl_;
  for (int r : rows) {
    if (r < 0 || static_cast<std::size_t>(r) >= d.glyphs.size()) {
      throw Error("pick order: row " + std::to_string(r) + " is not one of the " +
                  std::to_string(d.glyphs.size()) + " grasps; set the grasps first");
    }
  }
  d.pick_order = rows;
  d.grasp_layers.setPickOrder(rows);
}

std::vector<std::pair<int, int>> CloudScene::shownPickNumbers() const {
  return impl_->grasp_layers.shownLabels();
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
  if (c.cloud) setCloud(c.cloud, c.layers, c.grid);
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
  std::vector<int> order;
  for (int id : c.subject_pick_ids) order.push_back(static_cast<int>(row.at(id)));
  setPickOrder(order);
}

}  // namespace palpate::widgets

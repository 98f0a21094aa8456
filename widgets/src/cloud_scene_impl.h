#pragma once

// The state behind CloudScene, shared by cloud_scene.cpp (cloud, overlays) and
// cloud_scene_camera.cpp (framing, projection). Private to the widgets library.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <pcl/kdtree/kdtree_flann.h>

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkEDLShading.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderStepsPass.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>

#include "grasp_layers.h"
#include "object_surface.h"
#include "palpate/widgets/cloud_scene.h"
#include "surface_shading.h"

namespace palpate::widgets {

// Automatic point size: this many times the projected point spacing (squares of that side
// overlap their neighbours on an irregular cloud), within [kMinPointPx, kMaxPointPx].
constexpr double kSpacingToSize = 1.3;
constexpr double kMinPointPx = 2.0, kMaxPointPx = 9.0;

struct CloudScene::Impl {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderer> overlay;  // `renderer` itself or a second layer (overlayFor)
  // Cloud: its finite points with their colour arrays (point_poly) and what is drawn of them
  // (cloud_poly: the points, or the surface of object_surface.h).
  vtkNew<vtkPolyData> point_poly;
  vtkNew<vtkPolyData> cloud_poly;
  ObjectStyle style = ObjectStyle::kSurface;
  CloudGrid cells;               // grid cells of the finite points; empty = no grid
  detail::BuiltSurface surface;  // the last surface built (null poly: points drawn)
  double spacing_px = 0.0;       // the spacing as projected in the last frame (px)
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
  std::vector<int> pick_order;  // rows of the subject's picks, in pick order (their numbers)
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

  explicit Impl(vtkRenderer* r);

  // cloud_scene_camera.cpp
  void resetClipping();
  double pixelsPerMetre(int h) const;
  double aspect() const;
  void frame(const Eigen::Vector3d& back, const Eigen::Vector3d& up);
  // The camera as frame() left it (position, focal point), to tell whether the user moved it.
  bool framed = false;
  Eigen::Vector3d framed_position = Eigen::Vector3d::Zero(), framed_focal = framed_position;
  double framed_aspect = 0.0;  // the view's width / height then
  void reframeIfUntouched();
  // cloud_scene.cpp
  void buildDisplay();

  void updatePointSize(int h) {
    double size = point_size;
    if (size <= 0.0) {
      size = spacing > 0.0 ? std::clamp(kSpacingToSize * spacing * pixelsPerMetre(h), kMinPointPx,
                                        kMaxPointPx)
                           : 3.0;
    }
    spacing_px = spacing * pixelsPerMetre(h);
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
    // A pick's number shows where its stem's end can be seen.
    std::vector<char> seen(glyphs.size(), 0);
    for (int row : pick_order) {
      const auto i = static_cast<std::size_t>(row);
      if (i < glyphs.size()) seen[i] = occ.visible(glyphs[i].stem_end);
    }
    grasp_layers.setLabelAnchorsVisible(seen);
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
    const bool bar = has_cloud && layer == ColorLayer::kSaliency &&
                     visible[static_cast<int>(Overlay::kColorBar)];
    const bool was = color_bar->GetVisibility() != 0;
    color_bar->SetVisibility(bar);
    if (bar != was) reframeIfUntouched();  // the bar's strip is kept free of the object
    poses_actor->SetVisibility(visible[static_cast<int>(Overlay::kTactilePoses)]);
    grasp_layers.setVisibility(visible[static_cast<int>(Overlay::kPool)],
                               visible[static_cast<int>(Overlay::kSubjectPicks)],
                               visible[static_cast<int>(Overlay::kAlgorithmPicks)]);
  }
};

}  // namespace palpate::widgets

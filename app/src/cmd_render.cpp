// palpate render CLOUD --layer rgb|regions|supervoxels|saliency|pool --out file.png: a headless
// screenshot of the 3D view (offscreen VTK; needs an X display such as Xvfb's). --subject-view
// draws what the subject sees (RGB, the pool's markers, no algorithm picks, no poses); without
// --pool the object alone from exactly the same camera (framed on the object).

#include <iostream>
#include <memory>

#include "command_registry.h"
#include "gui_commands.h"
#include "gui_inputs.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/saliency.h"
#include "palpate/widgets/offscreen_render.h"

namespace palpate::app {
namespace {

struct RenderCliOptions {
  std::string cloud;
  std::string layer = "rgb";
  std::string out;
  std::string layer_file;  // file holding the layer's property; default: the cloud itself
  std::string pool;
  std::string poses;
  std::string selection;
  std::string subject_ids;
  std::string view;  // empty: isometric, or capture with --subject-view
  std::string units = "m";
  int width = 1024;
  int height = 768;
  double point_size = 0.0;  // 0 = from the cloud's spacing
  double pool_opacity = 1.0;
  bool no_color_bar = false;
  bool subject_view = false;
  bool no_depth_shading = false;
  std::string object = "surface";
};

widgets::StandardView viewFromString(const std::string& text) {
  using widgets::StandardView;
  for (StandardView v : {StandardView::kFront, StandardView::kBack, StandardView::kLeft,
                         StandardView::kRight, StandardView::kTop, StandardView::kBottom,
                         StandardView::kIsometric, StandardView::kCapture}) {
    if (text == widgets::toString(v)) return v;
  }
  throw Error("--view '" + text +
              "': use front, back, left, right, top, bottom, isometric or capture");
}

void runRender(const RenderCliOptions& o) {
  LoadOptions load;
  load.units = unitsFromString(o.units);
  const LoadedCloud loaded = loadCloud(o.cloud, load);
  widgets::SceneContent content;
  content.cloud = loaded.cloud;
  content.grid = loaded.grid;  // a stored capture's depth grid: drawn as its surface
  widgets::RenderOptions options;
  options.style = widgets::objectStyleFromString(o.object);
  options.width = o.width;
  options.height = o.height;
  options.point_size = o.point_size;
  options.color_bar = !o.no_color_bar;
  options.view =
      viewFromString(o.view.empty() ? (o.subject_view ? "capture" : "isometric") : o.view);
  options.pool_opacity = o.pool_opacity;
  options.depth_shading = !o.no_depth_shading;
  if (o.subject_view) {
    // What the subject's view shows by default (docs/subject_view.md): the RGB object and the
    // pool's markers; the subject never sees the algorithm's picks or the tactile poses.
    if (o.layer != "rgb" && o.layer != "pool") {
      throw Error("--subject-view shows the RGB layer; drop --layer " + o.layer);
    }
    if (!o.selection.empty() || !o.poses.empty()) {
      throw Error(
          "--subject-view shows no algorithm picks and no tactile poses; drop --selection "
          "and --poses");
    }
    options.color_bar = false;
    options.algorithm_picks = false;
    // Drawn as the live view draws it: headlight shading, no eye-dome lighting.
    options.depth_shading = false;
    options.surface_shading = true;
  }

  const std::string source = o.layer_file.empty() ? o.cloud : o.layer_file;
  auto property = [&](const char* name) {
    std::vector<double> v = readPointProperty(source, name);
    if (v.size() != loaded.cloud->size()) {
      throw Error("--layer-file '" + source + "' has " + std::to_string(v.size()) +
                  " points, the cloud " + std::to_string(loaded.cloud->size()) +
                  "; the layer must come from the same cloud (e.g. render saliency.ply itself)");
    }
    return v;
  };
  if (o.layer == "pool") {
    if (o.pool.empty() && !o.subject_view) {
      throw Error("--layer pool needs --pool pool.json (written by `palpate grasps`)");
    }
    options.layer = widgets::ColorLayer::kRgb;
  } else {
    options.layer = widgets::colorLayerFromString(o.layer);
  }
  // Without a layer file, a cloud that does not carry the layer gets it from core's
  // computeSaliency with the paper's defaults (what `palpate saliency` would write).
  std::unique_ptr<SaliencyMap> computed;
  auto fromFile = [&](const char* name) {
    return !o.layer_file.empty() || hasPointProperty(source, name);
  };
  auto map = [&]() -> const SaliencyMap& {
    if (!computed) computed = std::make_unique<SaliencyMap>(computeSaliency(*loaded.cloud));
    return *computed;
  };
  switch (options.layer) {
    case widgets::ColorLayer::kRegions:
      content.layers.regions =
          fromFile("label") ? toLabels(property("label")) : map().regions.labels;
      break;
    case widgets::ColorLayer::kSupervoxels:
      content.layers.supervoxels =
          fromFile("label") ? toLabels(property("label")) : map().supervoxels.point_supervoxel;
      break;
    case widgets::ColorLayer::kSaliency:
      content.layers.saliency =
          fromFile("saliency") ? toFloats(property("saliency")) : map().saliency;
      break;
    case widgets::ColorLayer::kRgb:
      break;
  }
  if (!o.pool.empty()) content.grasps = loadGraspPool(o.pool).grasps;
  if (!o.poses.empty()) content.tactile_poses = loadTactilePoses(o.poses);
  if (!o.selection.empty()) content.algorithm_pick_ids = loadSelectionIds(o.selection);
  if (!o.subject_ids.empty())
    content.subject_pick_ids = parseGraspIdList(o.subject_ids, "--subject");

  const widgets::RenderedImage image = widgets::renderOffscreen(content, options);
  widgets::writePng(image, o.out);
  std::cout << "render: " << o.out << " (" << image.width << " x " << image.height << " px, layer "
            << o.layer << ", " << loaded.finite_points << " points";
  if (computed) std::cout << ", layer computed by computeSaliency with default params";
  if (!content.grasps.empty()) std::cout << ", " << content.grasps.size() << " grasps";
  if (!content.tactile_poses.empty()) {
    std::cout << ", " << content.tactile_poses.size() << " tactile poses";
  }
  std::cout << ")\n";
}

const RegisterCommand kRegister("render", [](CLI::App& parent) {
  auto o = std::make_shared<RenderCliOptions>();
  CLI::App* cmd = parent.add_subcommand("render", guiCommandDescription("render"));
  cmd->add_option("cloud", o->cloud,
                  "Object cloud (PCD/PLY/mesh). For regions/supervoxels/saliency, a PLY with a "
                  "per-vertex 'label' / 'saliency' property (palpate saliency's regions.ply, "
                  "supervoxels.ply, saliency.ply); without one the layer is computed with the "
                  "paper's default params")
      ->required();
  cmd->add_option("--layer", o->layer, "rgb | regions | supervoxels | saliency | pool")
      ->check(CLI::IsMember({"rgb", "regions", "supervoxels", "saliency", "pool"}));
  cmd->add_option("--out", o->out, "PNG file to write")->required();
  cmd->add_option("--layer-file", o->layer_file,
                  "File with the layer's per-point property, same points as CLOUD");
  cmd->add_option("--pool", o->pool,
                  "pool.json: draw the grasp pool (light markers; picks as gripper outlines)");
  cmd->add_option("--poses", o->poses, "tactile_poses.json: draw the tactile poses (Fig. 3)");
  cmd->add_option("--selection", o->selection,
                  "selection.json: draw the algorithm's picks in blue (Fig. 6)");
  cmd->add_option("--subject", o->subject_ids, "Subject's picks as ids 3,7,12 (green)");
  cmd->add_option("--view", o->view,
                  "front|back|left|right|top|bottom|isometric|capture (default: isometric; with "
                  "--subject-view capture, as the live view)");
  cmd->add_option("--width", o->width, "Image width (px)");
  cmd->add_option("--height", o->height, "Image height (px)");
  cmd->add_option("--point-size", o->point_size,
                  "Point size (px); 0 = from the cloud's point spacing")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--pool-opacity", o->pool_opacity, "Opacity of the pool's markers, 0-1")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--subject-view", o->subject_view,
                "The subject's view as the live view draws it: RGB, headlight-shaded, the pool's "
                "marks (with --pool), no algorithm picks; without --pool the object alone from "
                "the same camera");
  cmd->add_flag("--no-depth-shading", o->no_depth_shading, "Without eye-dome lighting");
  cmd->add_option("--object", o->object,
                  "How the object is drawn: surface (triangles over a capture's depth grid, else "
                  "splats) | points")
      ->check(CLI::IsMember({"surface", "points"}));
  cmd->add_option("--units", o->units, "Units of the cloud file: m | mm");
  cmd->add_flag("--no-color-bar", o->no_color_bar, "Hide the saliency colour bar");
  cmd->callback([o] { runRender(*o); });
});

}  // namespace
}  // namespace palpate::app

#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "palpate/widgets/cloud_scene.h"

namespace palpate::widgets {

// Whether an X display answers (VTK 9.1 from Debian renders through GLX only: no EGL, no
// OSMesa; docs/method.md "Verified on this kind of machine"). `reason` says why not. The
// connection that answered stays open until the process exits, so the X server cannot reset
// under the connections Qt and VTK open next (docs/architecture.md, rendering without a desktop).
bool xDisplayAvailable(std::string* reason = nullptr);

struct RenderOptions {
  int width = 1024;  // px, [16, 8192]
  int height = 768;  // px, [16, 8192]
  ColorLayer layer = ColorLayer::kRgb;
  StandardView view = StandardView::kIsometric;
  bool color_bar = true;         // with the saliency layer
  bool tactile_poses = true;     // when the content has poses
  bool pool = true;              // when the content has grasps
  bool algorithm_picks = true;   // the algorithm's picks in blue (false: drawn as pool grasps)
  bool depth_shading = true;     // eye-dome lighting (CloudScene::setDepthShading)
  bool surface_shading = false;  // headlight shading of kPoints (CloudScene::setSurfaceShading)
  ObjectStyle style = ObjectStyle::kSurface;  // the object as a surface or as points
  double pool_opacity = 1.0;                  // [0, 1]
  double point_size = 0.0;                    // px, >= 0; 0 = from the cloud's spacing (CloudScene)
};

struct RenderedImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major from the top row, 3 bytes per pixel
};

// Renders the content in an offscreen VTK window: an explicit Render(), then
// vtkWindowToImageFilter reads the frame back. Throws palpate::Error when no X display answers
// (remedy: run under Xvfb, e.g. xvfb-run), for bad options, or for a layer the content lacks.
// The camera is the standard view framed on the object (the cloud, not the pool), so a render
// with and one without the pool share it exactly.
RenderedImage renderOffscreen(const SceneContent& content, const RenderOptions& options = {});

// Writes an image as PNG (vtkPNGWriter); throws palpate::Error when the file cannot be written.
void writePng(const RenderedImage& image, const std::string& path);

}  // namespace palpate::widgets

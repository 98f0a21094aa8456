#include "palpate/widgets/offscreen_render.h"

#include <cstring>
#include <filesystem>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "palpate/core/error.h"
#include "x_display.h"

namespace palpate::widgets {

RenderedImage renderOffscreen(const SceneContent& content, const RenderOptions& o) {
  if (o.width < 16 || o.width > 8192 || o.height < 16 || o.height > 8192) {
    throw Error("render: image size " + std::to_string(o.width) + " x " + std::to_string(o.height) +
                " px; use 16-8192 px per side");
  }
  if (!(o.point_size >= 0.0)) throw Error("render: point size must be >= 0 px (0 = automatic)");
  if (!(o.pool_opacity >= 0.0 && o.pool_opacity <= 1.0)) {
    throw Error("render: pool opacity must be in [0, 1]");
  }
  std::string why;
  // VTK's own XOpenDisplay has no retry; give it the process's connection, known to work.
  void* display = detail::heldXDisplay(&why);
  if (!display) {
    throw Error("render: no X display for OpenGL (" + why +
                "); VTK here renders through GLX only: run under Xvfb, e.g. "
                "`xvfb-run -a palpate render ...`");
  }
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetSize(o.width, o.height);
  window->AddRenderer(renderer);  // before framing: the camera is fitted to the window's aspect
  window->SetMultiSamples(0);     // the read-back must be the frame itself
  CloudScene scene(renderer);
  scene.setObjectStyle(o.style);
  scene.setSurfaceShading(o.surface_shading);
  scene.setContent(content);
  scene.setColorLayer(o.layer);
  scene.setPointSize(o.point_size);
  scene.setDepthShading(o.depth_shading);
  scene.setPoolOpacity(o.pool_opacity);
  scene.setOverlayVisible(Overlay::kColorBar, o.color_bar);
  scene.setOverlayVisible(Overlay::kTactilePoses, o.tactile_poses);
  scene.setOverlayVisible(Overlay::kPool, o.pool);
  scene.setOverlayVisible(Overlay::kAlgorithmPicks, o.algorithm_picks);
  scene.setStandardView(o.view);
  window->Render();  // explicit: the filter reads what was last rendered
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  auto* data = static_cast<const std::uint8_t*>(img->GetScalarPointer());
  PALPATE_CHECK(data != nullptr && img->GetNumberOfScalarComponents() == 3,
                "vtkWindowToImageFilter returned no RGB image");
  RenderedImage out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(static_cast<std::size_t>(dims[0]) * dims[1] * 3);
  const std::size_t row = static_cast<std::size_t>(dims[0]) * 3;
  // VTK images start at the bottom row.
  for (int y = 0; y < dims[1]; ++y) {
    std::memcpy(out.rgb.data() + static_cast<std::size_t>(y) * row,
                data + static_cast<std::size_t>(dims[1] - 1 - y) * row, row);
  }
  return out;
}

void writePng(const RenderedImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw Error("writePng: the image is empty or its size does not match its pixels");
  }
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw Error("cannot write '" + path + "': the folder " + parent.string() + " does not exist");
  }
  vtkNew<vtkImageData> img;
  img->SetDimensions(image.width, image.height, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<std::uint8_t*>(img->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(dst + static_cast<std::size_t>(image.height - 1 - y) * row,
                image.rgb.data() + static_cast<std::size_t>(y) * row, row);
  }
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(img);
  writer->Write();
  if (writer->GetErrorCode() != 0 || !fs::exists(path, ec) || fs::file_size(path, ec) == 0) {
    throw Error("cannot write '" + path + "' (disk full or no permission?)");
  }
}

}  // namespace palpate::widgets

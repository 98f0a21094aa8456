#include "palpate/widgets/view_metrics.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include "palpate/core/error.h"

namespace palpate::widgets {
namespace {

void checkImage(const RenderedImage& img, const char* what) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3) {
    throw Error(std::string(what) + ": the image is empty or its size does not match its pixels");
  }
}

// Pixels that differ from the top-left pixel (the background) by more than `tolerance`.
std::vector<char> objectMask(const RenderedImage& img, int tolerance) {
  const std::uint8_t* bg = img.rgb.data();
  std::vector<char> mask(static_cast<std::size_t>(img.width) * img.height, 0);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const std::uint8_t* p = img.rgb.data() + 3 * i;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(static_cast<int>(p[k]) - bg[k]) > tolerance) mask[i] = 1;
    }
  }
  return mask;
}

// Dilation (take = max) or erosion (take = min) by a (2 r + 1) square, separably; outside the
// image counts as `edge`.
std::vector<char> squareFilter(const std::vector<char>& in, int w, int h, int r, bool dilate) {
  const char edge = dilate ? 0 : 1;
  std::vector<char> rows(in.size()), out(in.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      char v = dilate ? 0 : 1;
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = x + dx;
        const char s = (xx < 0 || xx >= w) ? edge : in[static_cast<std::size_t>(y) * w + xx];
        v = dilate ? std::max(v, s) : std::min(v, s);
      }
      rows[static_cast<std::size_t>(y) * w + x] = v;
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      char v = dilate ? 0 : 1;
      for (int dy = -r; dy <= r; ++dy) {
        const int yy = y + dy;
        const char s = (yy < 0 || yy >= h) ? edge : rows[static_cast<std::size_t>(yy) * w + x];
        v = dilate ? std::max(v, s) : std::min(v, s);
      }
      out[static_cast<std::size_t>(y) * w + x] = v;
    }
  }
  return out;
}

}  // namespace

GapMeasure measureGaps(const RenderedImage& image, int close_px, int tolerance) {
  checkImage(image, "gap measure");
  if (close_px < 1) throw Error("gap measure: close over at least 1 px");
  const std::vector<char> mask = objectMask(image, tolerance);
  const std::vector<char> closed =
      squareFilter(squareFilter(mask, image.width, image.height, close_px, true), image.width,
                   image.height, close_px, false);
  GapMeasure m;
  m.gaps.assign(mask.size(), 0);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!closed[i]) continue;
    ++m.outline_px;
    m.gaps[i] = !mask[i];
    m.gap_px += !mask[i];
  }
  return m;
}

CoverMeasure measureCover(const RenderedImage& alone, const RenderedImage& marked, int tolerance,
                          int background_tolerance) {
  checkImage(alone, "cover measure");
  checkImage(marked, "cover measure");
  if (alone.width != marked.width || alone.height != marked.height) {
    throw Error("cover measure: the images are " + std::to_string(alone.width) + " x " +
                std::to_string(alone.height) + " and " + std::to_string(marked.width) + " x " +
                std::to_string(marked.height) + " px; render both with the same size and camera");
  }
  const std::vector<char> mask = objectMask(alone, background_tolerance);
  CoverMeasure m;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    ++m.object_px;
    bool same = true;
    for (int k = 0; k < 3; ++k) {
      same = same && std::abs(static_cast<int>(alone.rgb[3 * i + k]) -
                              static_cast<int>(marked.rgb[3 * i + k])) <= tolerance;
    }
    m.shown_px += same;
  }
  return m;
}

RenderedImage readPng(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("cannot read '" + path + "': no such file");
  }
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(path.c_str())) throw Error("cannot read '" + path + "': not a PNG");
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  const int comps = img->GetNumberOfScalarComponents();
  const auto* data = static_cast<const std::uint8_t*>(img->GetScalarPointer());
  if (!data || comps < 3 || img->GetScalarType() != VTK_UNSIGNED_CHAR) {
    throw Error("cannot read '" + path + "': not an 8-bit RGB(A) PNG");
  }
  RenderedImage out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(static_cast<std::size_t>(dims[0]) * dims[1] * 3);
  for (int y = 0; y < dims[1]; ++y) {  // VTK images start at the bottom row
    const std::uint8_t* src = data + static_cast<std::size_t>(dims[1] - 1 - y) * dims[0] * comps;
    std::uint8_t* dst = out.rgb.data() + static_cast<std::size_t>(y) * dims[0] * 3;
    for (int x = 0; x < dims[0]; ++x) {
      for (int k = 0; k < 3; ++k) dst[3 * x + k] = src[comps * x + k];
    }
  }
  return out;
}

}  // namespace palpate::widgets

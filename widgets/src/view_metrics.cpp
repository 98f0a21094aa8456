#include "palpate/widgets/view_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"

namespace palpate::widgets {
namespace {

void checkImage(const RenderedImage& img, const char* what) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3) {
    throw Error(std::string(what) + ": the image is empty or its size does not match its pixels");
  }
}

// Both images valid and of one size; else throws `what` + both sizes + `remedy`.
void checkPair(const RenderedImage& a, const RenderedImage& b, const std::string& what,
               const char* remedy) {
  const std::string name = what.substr(0, what.find(':'));
  checkImage(a, name.c_str());
  checkImage(b, name.c_str());
  if (a.width != b.width || a.height != b.height) {
    throw Error(what + std::to_string(a.width) + " x " + std::to_string(a.height) + " and " +
                std::to_string(b.width) + " x " + std::to_string(b.height) + " px; " + remedy);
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

// Dilation of a 0/1 mask by a disc: a pixel is set when some set pixel lies within the disc,
// found row by row of the disc from prefix counts of the image rows (outside counts as unset).
std::vector<char> discDilate(const std::vector<char>& in, int w, int h, int r) {
  std::vector<int> prefix(static_cast<std::size_t>(w + 1) * h, 0);
  for (int y = 0; y < h; ++y) {
    int* p = prefix.data() + static_cast<std::size_t>(y) * (w + 1);
    for (int x = 0; x < w; ++x) p[x + 1] = p[x] + in[static_cast<std::size_t>(y) * w + x];
  }
  std::vector<int> half(2 * r + 1);  // the disc's half-width at each row offset
  for (int dy = -r; dy <= r; ++dy) {
    half[dy + r] = static_cast<int>(std::floor(std::sqrt(static_cast<double>(r * r - dy * dy))));
  }
  std::vector<char> out(in.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int dy = -r; dy <= r; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= h) continue;
        const int* p = prefix.data() + static_cast<std::size_t>(yy) * (w + 1);
        const int lo = std::max(0, x - half[dy + r]), hi = std::min(w, x + half[dy + r] + 1);
        if (p[hi] > p[lo]) {
          out[static_cast<std::size_t>(y) * w + x] = 1;
          break;
        }
      }
    }
  }
  return out;
}

std::vector<char> inverted(const std::vector<char>& m) {
  std::vector<char> out(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) out[i] = !m[i];
  return out;
}

using CellIndex = std::map<std::pair<int, int>, std::size_t>;

double distance(const ScreenSample& p, const ScreenSample& q) {
  return std::hypot(p.pos[0] - q.pos[0], p.pos[1] - q.pos[1], p.pos[2] - q.pos[2]);
}

// Median distance (m) between row or column neighbours of the grid; 0 when there are none.
double gridPitch(const std::vector<ScreenSample>& samples, const CellIndex& at) {
  std::vector<double> d;
  for (const ScreenSample& s : samples) {
    for (const auto& step : {std::make_pair(0, 1), std::make_pair(1, 0)}) {
      const auto it = at.find({s.row + step.first, s.col + step.second});
      if (it != at.end()) d.push_back(distance(s, samples[it->second]));
    }
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// Sets the pixels of `mask` whose centre is inside (or on) the triangle a, b, c.
void fillTriangle(const ScreenSample& a, const ScreenSample& b, const ScreenSample& c, int w, int h,
                  std::vector<char>& mask) {
  const auto edge = [](const ScreenSample& p, const ScreenSample& q, double x, double y) {
    return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
  };
  const double area = edge(a, b, c.x, c.y);
  if (area == 0.0) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
  const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
  const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      if (edge(a, b, px, py) * area >= 0.0 && edge(b, c, px, py) * area >= 0.0 &&
          edge(c, a, px, py) * area >= 0.0) {
        mask[static_cast<std::size_t>(y) * w + x] = 1;
      }
    }
  }
}

}  // namespace

std::vector<char> backgroundByTwoRenders(const RenderedImage& a, const RenderedImage& b) {
  checkPair(a, b, "gap measure: the two screenshots are ", "take both of the same view");
  int k_max = 0, span = 0;  // the channel where the backgrounds differ most, and by how much
  for (int k = 0; k < 3; ++k) {
    const int d = static_cast<int>(a.rgb[k]) - b.rgb[k];
    if (std::abs(d) > std::abs(span)) span = d, k_max = k;
  }
  if (std::abs(span) < 128) {
    throw Error("gap measure: the two screenshots' backgrounds (their top-left pixels) differ by " +
                std::to_string(std::abs(span)) +
                " at most; take them with palpate gui --view-background '#000000' and '#ffffff'");
  }
  std::vector<char> bg(static_cast<std::size_t>(a.width) * a.height, 0);
  for (std::size_t i = 0; i < bg.size(); ++i) {
    const int d = static_cast<int>(a.rgb[3 * i + k_max]) - b.rgb[3 * i + k_max];
    bg[i] = 2 * d * (span > 0 ? 1 : -1) > std::abs(span);
  }
  return bg;
}

std::vector<char> closeByDisc(const std::vector<char>& mask, int w, int h, int radius) {
  if (radius < 1) throw Error("gap measure: close over at least 1 px");
  if (w <= 0 || h <= 0 || mask.size() != static_cast<std::size_t>(w) * h) {
    throw Error("gap measure: the mask's size does not match its image");
  }
  // Padded by radius + 1 empty px, so that the erosion's disc never leaves the padded image for
  // a pixel of the image: erosion = the complement of the complement's dilation.
  const int pad = radius + 1, pw = w + 2 * pad, ph = h + 2 * pad;
  std::vector<char> padded(static_cast<std::size_t>(pw) * ph, 0);
  for (int y = 0; y < h; ++y) {
    std::copy_n(mask.begin() + static_cast<std::ptrdiff_t>(y) * w, w,
                padded.begin() + static_cast<std::ptrdiff_t>(y + pad) * pw + pad);
  }
  const std::vector<char> closed =
      inverted(discDilate(inverted(discDilate(padded, pw, ph, radius)), pw, ph, radius));
  std::vector<char> out(mask.size());
  for (int y = 0; y < h; ++y) {
    std::copy_n(closed.begin() + static_cast<std::ptrdiff_t>(y + pad) * pw + pad, w,
                out.begin() + static_cast<std::ptrdiff_t>(y) * w);
  }
  return out;
}

std::vector<char> betweenNeighbours(const std::vector<ScreenSample>& samples, int w, int h,
                                    const GapParams& params) {
  std::vector<char> mask(static_cast<std::size_t>(std::max(0, w)) * std::max(0, h), 0);
  CellIndex at;
  for (std::size_t i = 0; i < samples.size(); ++i) at[{samples[i].row, samples[i].col}] = i;
  const double pitch = gridPitch(samples, at);
  const auto near = [&](const ScreenSample* p, const ScreenSample* q) {
    const double grid = std::hypot(p->row - q->row, p->col - q->col);  // 1 or sqrt(2)
    return distance(*p, *q) <= params.neighbour_ratio * pitch * grid;
  };
  const int dr[4] = {0, 0, 1, 1}, dc[4] = {0, 1, 0, 1};
  for (const ScreenSample& s : samples) {  // the 2 x 2 block with s at its top left
    const ScreenSample* c[4] = {&s, nullptr, nullptr, nullptr};
    for (int k = 1; k < 4; ++k) {
      const auto it = at.find({s.row + dr[k], s.col + dc[k]});
      if (it != at.end()) c[k] = &samples[it->second];
    }
    for (int skip = 0; skip < 4; ++skip) {  // every triangle of three of the block's corners
      const ScreenSample* t[3];
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        if (k != skip && c[k]) t[n++] = c[k];
      }
      if (n == 3 && near(t[0], t[1]) && near(t[1], t[2]) && near(t[2], t[0])) {
        fillTriangle(*t[0], *t[1], *t[2], w, h, mask);
      }
    }
  }
  return mask;
}

GapMeasure measureGaps(const RenderedImage& a, const RenderedImage& b,
                       const std::vector<ScreenSample>& samples, const GapParams& params) {
  const std::vector<char> bg = backgroundByTwoRenders(a, b);
  const std::vector<char> outline = closeByDisc(inverted(bg), a.width, a.height, params.close_px);
  const std::vector<char> between =
      samples.empty() ? std::vector<char>() : betweenNeighbours(samples, a.width, a.height, params);
  GapMeasure m;
  m.gaps.assign(bg.size(), 0);
  for (std::size_t i = 0; i < bg.size(); ++i) {
    if (!outline[i] || !bg[i]) {
      m.outline_px += outline[i];
      continue;
    }
    ++m.outline_px;
    ++m.background_px;
    const bool gap = between.empty() || between[i];
    m.gap_px += gap;
    m.gaps[i] = gap ? 1 : 2;
  }
  return m;
}

std::vector<ScreenSample> readScreenSamples(const std::string& path) {
  // The program's one JSON reader (bounded size and depth, no repeated key, no file bytes echoed).
  const nlohmann::json j = readJsonFile(path, "samples (palpate gui --samples-out)");
  std::vector<ScreenSample> out;
  try {
    for (const nlohmann::json& s : j.at("samples")) {
      ScreenSample p;
      p.row = s.at(0).get<int>();
      p.col = s.at(1).get<int>();
      p.x = s.at(2).get<double>();
      p.y = s.at(3).get<double>();
      for (int k = 0; k < 3; ++k) p.pos[k] = s.at(4 + k).get<double>();
      out.push_back(p);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error("samples file '" + path + "' is not palpate gui --samples-out's JSON (" +
                std::string(e.what()) + ")");
  }
  return out;
}

CoverMeasure measureCover(const RenderedImage& alone, const RenderedImage& marked, int tolerance,
                          int background_tolerance) {
  checkPair(alone, marked, "cover measure: the images are ",
            "render both with the same size and camera");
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

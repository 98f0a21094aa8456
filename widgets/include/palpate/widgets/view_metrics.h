#pragma once

// Measures of what a subject sees, from screenshots of the 3D view (docs/subject_view.md "How it
// is measured"): how much background shows through gaps in the object, and how much of the
// object the grasp marks cover.

#include <cstddef>
#include <string>
#include <vector>

#include "palpate/widgets/offscreen_render.h"

namespace palpate::widgets {

struct GapMeasure {
  std::size_t outline_px = 0;  // pixels inside the object's outline (the closed object mask)
  std::size_t gap_px = 0;      // background pixels among them
  std::vector<char> gaps;      // per pixel (row-major), 1 = counted as a gap: to show where
  double share() const { return outline_px ? static_cast<double>(gap_px) / outline_px : 0.0; }
};

// The object is every pixel that differs from the background (the top-left pixel's colour) by
// more than `tolerance` in some channel; its outline is that mask closed over `close_px`
// (dilated, then eroded, by a (2 close_px + 1) px square), so gaps narrower than about
// 2 close_px count as inside and larger openings (a handle's) do not. Throws palpate::Error for
// an empty image or close_px < 1.
GapMeasure measureGaps(const RenderedImage& image, int close_px = 12, int tolerance = 8);

struct CoverMeasure {
  std::size_t object_px = 0;  // object pixels of the image of the object alone
  std::size_t shown_px = 0;   // of those, the pixels the marked image still shows unchanged
  double share() const { return object_px ? static_cast<double>(shown_px) / object_px : 0.0; }
};

// `alone`: the object without marks; `marked`: the same camera with the marks. A pixel of the
// object still shows it when no channel differs by more than `tolerance`. Throws palpate::Error
// when the images differ in size.
CoverMeasure measureCover(const RenderedImage& alone, const RenderedImage& marked,
                          int tolerance = 24, int background_tolerance = 8);

// Reads a PNG (vtkPNGReader) as RGB; throws palpate::Error when it cannot.
RenderedImage readPng(const std::string& path);

}  // namespace palpate::widgets

#pragma once

// Measures of what a subject sees, from screenshots of the 3D view (docs/subject_view.md "How it
// is measured"): how much background shows through gaps in the object, and how much of the
// object the grasp marks cover.

#include <cstddef>
#include <string>
#include <vector>

#include "palpate/widgets/offscreen_render.h"

namespace palpate::widgets {

// One sample of the object's depth grid as the view shows it (`palpate gui --samples-out`).
struct ScreenSample {
  int row = 0, col = 0;       // grid cell
  double x = 0.0, y = 0.0;    // pixel of the screenshot (origin top-left; pixel i spans [i, i+1))
  double pos[3] = {0, 0, 0};  // the sample (m)
};

struct GapParams {
  int close_px = 12;  // the outline is the object closed by a disc of this radius (px), >= 1
  // Grid neighbours are neighbouring samples when their 3D distance is at most this many times
  // the grid's pitch (the median distance between row or column neighbours), times sqrt(2) for
  // diagonal neighbours: a surface seen at up to 80 deg from the line of sight (1 / cos 80 deg =
  // 5.8); the steps at an object's own edges and openings are ten pitches or more.
  double neighbour_ratio = 6.0;
};

struct GapMeasure {
  std::size_t outline_px = 0;     // pixels inside the object's outline (the closed object mask)
  std::size_t background_px = 0;  // background pixels among them
  // Of those, the pixels inside a triangle of three neighbouring samples (GapParams); equal to
  // background_px when no samples were given.
  std::size_t gap_px = 0;
  // Per pixel (row-major): 1 = a gap between neighbouring samples, 2 = background inside the
  // outline but between no neighbouring samples (the object's own openings, missing samples).
  std::vector<char> gaps;
  double share() const { return outline_px ? static_cast<double>(gap_px) / outline_px : 0.0; }
  double backgroundShare() const {
    return outline_px ? static_cast<double>(background_px) / outline_px : 0.0;
  }
};

// The pixels where the background shows (1) in two renders of the same view with two background
// colours: those whose colour moves by more than half as much as the background's own (the
// top-left pixel's) in the channel where the backgrounds differ most. An object pixel, however
// dark, is the same in both. Throws palpate::Error when the images differ in size or their
// backgrounds differ by less than 128 in every channel.
std::vector<char> backgroundByTwoRenders(const RenderedImage& a, const RenderedImage& b);

// A closing (dilation, then erosion) of a 0/1 mask of w x h px by a disc of `radius` px (every
// offset with dx^2 + dy^2 <= radius^2); outside the image counts as empty. Throws palpate::Error
// for radius < 1 or a mask of the wrong size.
std::vector<char> closeByDisc(const std::vector<char>& mask, int w, int h, int radius);

// The pixels (1) whose centre lies inside a triangle of three grid-neighbouring samples (cells
// of one 2 x 2 block of the grid) that are neighbouring samples (GapParams::neighbour_ratio).
std::vector<char> betweenNeighbours(const std::vector<ScreenSample>& samples, int w, int h,
                                    const GapParams& params = {});

// Background through gaps between neighbouring samples (docs/subject_view.md "How it is
// measured"): `a` and `b` are the same view on two backgrounds (backgroundByTwoRenders); the
// outline is the object (not background) closed by a disc (closeByDisc); a background pixel
// inside it is a gap when it lies between neighbouring samples (betweenNeighbours), every one
// when `samples` is empty. Throws palpate::Error as those do.
GapMeasure measureGaps(const RenderedImage& a, const RenderedImage& b,
                       const std::vector<ScreenSample>& samples = {}, const GapParams& params = {});

// Reads `palpate gui --samples-out`'s JSON; throws palpate::Error naming the file when it cannot.
std::vector<ScreenSample> readScreenSamples(const std::string& path);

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

#pragma once

// Per-point layers the GUI and `palpate render` read from PLY/PCD properties (`palpate saliency`
// writes regions.ply, supervoxels.ply, saliency.ply with per-vertex `label` / `saliency`). The
// pool, tactile poses, selection and grasp-id lists are read by core (palpate/core/file_formats.h).

#include <optional>
#include <string>
#include <vector>

#include "palpate/core/types.h"

namespace palpate::widgets {
class CloudView;
}

namespace palpate::app {

// `palpate gui --markers-out FILE`: writes (replacing the file) JSON with the view's image size
// and, for every visible pool mark, its grasp id, row, the pixel of --view-screenshot's image
// where a click picks it, and whether a click there picks it (false: nearer marks cover it
// everywhere; Tab reaches it); and where that image's top-left pixel is in the window and on the
// screen (for clicks from outside, e.g. xdotool). Throws palpate::Error when the file cannot be
// written.
void writeMarkTargets(const widgets::CloudView& view, const std::string& path);

// `palpate gui --samples-out FILE`: writes (replacing the file) JSON with the view's image size
// and, for every grid sample of the object that projects into the view, its grid row and column,
// its pixel in --view-screenshot's image and its position (m), for the gap measure
// (docs/subject_view.md "How it is measured"). Throws palpate::Error when the file cannot be
// written.
void writeSampleTargets(const widgets::CloudView& view, const std::string& path);

// A per-point numeric property of a PCD or PLY file ("label", "saliency", ...), in file order,
// converted from any numeric type. Throws palpate::Error naming the file and the fields present
// when the property is missing, or the file is unreadable.
std::vector<double> readPointProperty(const std::string& path, const std::string& name);
bool hasPointProperty(const std::string& path, const std::string& name);

std::vector<int> toLabels(const std::vector<double>& values);
std::vector<float> toFloats(const std::vector<double>& values);

}  // namespace palpate::app

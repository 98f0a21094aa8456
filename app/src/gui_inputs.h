#pragma once

// Per-point layers the GUI and `palpate render` read from PLY/PCD properties (`palpate saliency`
// writes regions.ply, supervoxels.ply, saliency.ply with per-vertex `label` / `saliency`). The
// pool, tactile poses, selection and grasp-id lists are read by core (palpate/core/file_formats.h).

#include <optional>
#include <string>
#include <vector>

#include "palpate/core/types.h"

namespace palpate::app {

// A per-point numeric property of a PCD or PLY file ("label", "saliency", ...), in file order,
// converted from any numeric type. Throws palpate::Error naming the file and the fields present
// when the property is missing, or the file is unreadable.
std::vector<double> readPointProperty(const std::string& path, const std::string& name);
bool hasPointProperty(const std::string& path, const std::string& name);

std::vector<int> toLabels(const std::vector<double>& values);
std::vector<float> toFloats(const std::vector<double>& values);

}  // namespace palpate::app

#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "palpate/core/cloud_io.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/selection.h"
#include "palpate/core/types.h"

namespace palpate::app {

// Output folder names for several inputs that cannot collide (checked before any work): each
// input lists its candidate names, most preferred first; while a name is shared, the inputs
// holding it move on to their next candidate (except one that holds it as an earlier choice than
// all the others, which keeps it). Throws palpate::Error naming two inputs whose last
// candidates still collide (or an input given twice).
std::vector<std::string> injectiveNames(const std::vector<std::string>& inputs,
                                        const std::vector<std::vector<std::string>>& candidates);

// Parses "x,y,z" (metres); throws palpate::Error naming `what`.
Eigen::Vector3d parseVector3(const std::string& text, const std::string& what);

// Colour for label i (stable palette), as Fig. 1-2 colour regions and supervoxels.
void labelColor(int label, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b);

}  // namespace palpate::app

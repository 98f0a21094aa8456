#pragma once

// Lateral load spreading in the pads' foam (docs/tactile_model.md "Foam"): a taxel's share of
// the squeeze is not its own compression only; the foam's shear carries part of the load to
// the neighbouring taxels, over a length of the order of the foam's thickness.

#include <vector>

#include "palpate/hardware/tactile.h"

namespace palpate::hw {

// Spreads a per-taxel pressure image (row-major rows x cols, kPa) with a Gaussian of standard
// deviation `sigma` (m), integrated over each taxel's cell, separably along the pad's two axes.
// Each taxel's load is renormalized over the cells inside the pad, so the pad's total force
// (sum of pressure x taxel area) is unchanged. sigma = 0 returns the input. Throws
// palpate::Error for a negative sigma or a wrong size.
std::vector<double> spreadLoad(const std::vector<double>& kpa, const PadGeometry& geometry,
                               double sigma);

}  // namespace palpate::hw

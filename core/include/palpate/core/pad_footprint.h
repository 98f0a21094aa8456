#pragma once

// Where a planned grasp's pads face the object (docs/tactile_model.md "Grasp depth"): from the
// object cloud and the grasp frame alone, so it measures any pool (ours, GPD's, an older build's).

#include <cstddef>
#include <vector>

#include "palpate/core/hand_geometry.h"
#include "palpate/core/types.h"

namespace palpate {

struct PadFootprintParams {
  int cells_along = 18;       // pad cells along the approach (the taxel columns), >= 1
  int cells_across = 10;      // pad cells along the hand axis (the taxel rows), >= 1
  double jaw_margin = 0.002;  // m beyond each pad face that still counts as between the jaws, >= 0
};

struct PadFootprint {
  // Fraction of the pad cells that face at least one object point between the jaws, [0, 1].
  double coverage = 0.0;
  // Midpoint of the extent along the approach (grasp frame, m, i.e. relative to the pad centre)
  // of the object points between the jaws over the fingers' length; > 0: towards the
  // fingertips. NaN when no point lies between the jaws.
  double offset_m = 0.0;
  std::size_t points = 0;  // object points between the jaws over the fingers' length
};

// Object points between the jaws: |closing coordinate| <= width/2 + jaw_margin, |hand-axis
// coordinate| <= pad_width/2, approach coordinate between the palm face and the fingertips.
// Throws palpate::Error for bad params.
PadFootprint padFootprint(const Cloud& object, const Grasp& grasp, const HandGeometry& hand,
                          const PadFootprintParams& params = {});

// padFootprint of each grasp, in their order, on `threads` OpenMP threads (0: OpenMP's default);
// the same values for any number of threads. Throws as padFootprint does.
std::vector<PadFootprint> padFootprints(const Cloud& object, const std::vector<Grasp>& grasps,
                                        const HandGeometry& hand, int threads = 0,
                                        const PadFootprintParams& params = {});

}  // namespace palpate

#pragma once

// Adaptive density (docs/method.md "Adaptive density"): a cloud denser than the method needs is
// thinned to one point per cube before the saliency stages, and their per-point results are
// carried back to every input point; the grasp pool measures its pad coverage on the same thinning.

#include <cstddef>
#include <vector>

#include "palpate/core/types.h"

namespace palpate::detail {

// A cloud is thinned only when its occupied cubes hold at least this many points on average:
// about 2 x 2 points of a surface per cube face, i.e. sampled at half the cube size or finer. A
// cloud near the cube size is left whole: cubes holding one or two points of a regular grid each
// would pick an irregular subset (1 mm points in 1.25 mm cubes alternate 1 and 2 mm gaps), which
// stretches the k-nearest neighbourhoods instead of evening them out.
inline constexpr double kMinMeanOccupancy = 4.0;

struct Thinning {
  // One input point per occupied cube: the member nearest the cube's centroid (ties by the
  // smaller index), in the order of the input. Non-finite points are left out.
  Cloud cloud;
  std::vector<int> source;          // per thinned point: its index in the input
  std::vector<int> representative;  // per input point: index into `cloud`, -1 when non-finite
  std::size_t finite_points = 0;    // finite input points
  double mean_occupancy = 0.0;      // finite points per occupied cube (0 when not computed)
  // False when the cloud is not oversampled (mean_occupancy < kMinMeanOccupancy) or spans too
  // many cubes for the grid key (kVoxelKeyCells per axis): then `cloud`, `source` and
  // `representative` are empty or -1 and the input is used as it is, at full density.
  bool reduced = false;
};

// Thins `cloud` to cubes of `cube` metres (> 0) on a grid anchored at the finite points' minimum.
// Deterministic; linear in the points plus a sort.
Thinning thinToCubes(const Cloud& cloud, double cube);

}  // namespace palpate::detail

#pragma once

#include <cstdint>

#include "palpate/core/types.h"

namespace palpate::widgets {

// NOT a grasp pool: n gripper poses placed on seeded surface points, approach along the inward
// normal, a random rotation about it, a fixed opening; no collision, width or antipodal check.
// For widget tests and screenshots that need no planner (core's generateGraspPool); grasps are
// marked GraspSource::kImported so they cannot pass for a generated pool. Normals missing from
// the cloud are replaced by the direction from the centroid. Same seed -> same poses. Throws
// palpate::Error for an empty or all-NaN cloud or n == 0.
GraspPool syntheticGlyphPool(const Cloud& cloud, std::size_t n, std::uint64_t seed = 1,
                             double width = 0.03);

}  // namespace palpate::widgets

#pragma once

#include <vector>

#include <Eigen/Core>

#include "palpate/core/saliency.h"
#include "palpate/core/types.h"

namespace palpate {

// Tactile grasp poses (paper III-C; docs/method.md "Tactile grasp poses" and "Grasp frame").
struct TactilePoseParams {
  // Match radius = clamp(max member distance to the centroid, min_radius, max_radius) (m).
  double min_radius = 0.01;
  double max_radius = 0.05;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // Z of the base frame (the paper's Z_R)
  bool from_small_regions = true;                 // one pose per small region (Fig. 3 green)
  bool from_supervoxels = true;                   // one pose per supervoxel (Fig. 3 blue)
};

// The hand frame of a tactile pose at `position` whose surface normal is `normal` (pointing out
// of the object): approach a = -n, closing b = normalize(n x up) (x of the base frame when n is
// parallel to up), hand axis c = a x b. Throws palpate::Error for non-finite or zero input.
Pose tactileFrame(const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                  const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// One pose per small region (in region order), then one per supervoxel (in label order); ids
// 0, 1, ... in that order. Position = centroid of the members; normal = their PCA normal oriented
// away from the object's centroid. Throws palpate::Error when the map was not computed on this
// cloud (sizes differ) or the params are invalid.
std::vector<TactilePose> tactilePoses(const Cloud& cloud, const SaliencyMap& map,
                                      const TactilePoseParams& params = {});

}  // namespace palpate

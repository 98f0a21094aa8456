#pragma once

// Filters behind prepareScene, internal to palpate_core.

#include <vector>

#include "palpate/core/types.h"

namespace palpate::detail {

// Statistical outlier removal as in PCL (mean distance to the k nearest neighbours against the
// global mean + stddev_mul * sigma), parallel with OpenMP; returns the kept indices into `cloud`,
// ascending. Identical for any thread count.
std::vector<int> removeStatisticalOutliers(const CloudConstPtr& cloud, int k, double stddev_mul);

// Euclidean clusters of `cloud[indices]`, computed on voxel centroids (leaf = tolerance / 2) so the
// cost stays bounded on dense close-range captures (a RealSense crop has sub-millimetre spacing:
// a 1 cm radius search there returns thousands of points). Two voxels connect when their centroids
// are within `tolerance`. Clusters hold indices into `cloud`, ascending, sorted by size (largest
// first, ties by first index); sizes are counted in points.
std::vector<std::vector<int>> euclideanClusters(const CloudConstPtr& cloud,
                                                const std::vector<int>& indices, double tolerance,
                                                int min_points, int max_points);

// Sorts clusters (ascending indices each) by size, largest first, ties by first index.
void sortBySize(std::vector<std::vector<int>>& clusters);

}  // namespace palpate::detail

#pragma once

// The convexity cut behind prepareScene (docs/method.md "Preprocessing"), internal to
// palpate_core.

#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate::detail {

struct ConvexityParams {
  double voxel = 0.0075;      // supervoxel voxel size (m)
  double seed = 0.03;         // supervoxel seed spacing (m)
  double tolerance_deg = 10;  // LCCP concavity tolerance (deg)
  bool sanity_check = true;   // LCCP sanity criterion
  // A segment with fewer points or supervoxels is a fragment of its neighbour.
  int min_points = 200;
  int min_supervoxels = 3;
  // A segment that is concave as the camera sees it, with a mean curvature above this (of a quadric
  // fitted to it, 1/m: 2 is a cylinder of 25 cm radius), is the inside of a container.
  double max_concave_curvature = 2.0;
  // A segment whose lowest point is higher than support_height above the table, and whose highest
  // point is at most hang_tolerance above its neighbour's, hangs from that neighbour (m).
  double support_height = 0.02;
  double hang_tolerance = 0.01;
  Eigen::Vector4d table = Eigen::Vector4d(0, 0, 1, 0);  // in the points' frame, unit normal
  // The camera's frame from the points' frame: PCL orients supervoxel normals towards the origin
  // of the frame they are computed in, and LCCP's convexity needs normals that point out of the
  // surface, towards the camera that saw it.
  Pose camera_from_points = Pose::Identity();
};

// Cuts one cluster, `cloud[cluster]`, into locally convex segments: supervoxels (PCL's
// SupervoxelClustering on geometry only, in the camera frame: spatial weight 1, normal weight 4),
// grouped by PCL's LCCP. Then, smallest first, a segment is merged into the neighbouring segment
// it shares the most supervoxel adjacencies with (ties: the larger one, then the earlier one)
// while it is
// - a fragment: fewer than min_points points or min_supervoxels supervoxels;
// - the inside of a container: concave as the camera sees it (a cup's inner wall, a bowl; a
//   merged segment is tested anew);
// - a part hanging from that neighbour: it does not reach the table and does not rise above the
//   neighbour (a mug's handle). An object seen behind another one, its foot hidden, shows above it.
// Points left without a supervoxel take the segment of the nearest point that has one. Segments
// hold indices into `cloud`, ascending, and together hold every index of `cluster`; they are
// ordered by their first index. Deterministic.
std::vector<std::vector<int>> convexSegments(const CloudConstPtr& cloud,
                                             const std::vector<int>& cluster,
                                             const ConvexityParams& params);

// Mean curvature (1/m) of the quadric h = a u^2 + b v^2 + c u v + d u + e v + f fitted by least
// squares to `points` in their principal frame, h along the
// smallest principal axis turned towards `eye`: a + b, positive when the surface is concave as seen
// from the eye (its rim nearer than its middle: a cup's inside), negative when it bulges towards
// the eye (the outside of a can). Points and eye in one frame (m). 0 for fewer than 6 points.
double meanCurvatureTowards(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& eye);

}  // namespace palpate::detail

#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/normals.h"
#include "palpate/core/types.h"

namespace palpate {

// Smooth regions by region growing (paper III-B, [19] Rabbani 2006 as PCL's RegionGrowing; its
// thresholds are the PCL tutorial's, see docs/method.md "Smooth regions").
struct RegionParams {
  int k = 30;                      // neighbours a region grows through, [3, table k]
  double smoothness_angle = 0.06;  // max angle between neighbouring normals (rad), (0, pi/2]
  // A point whose surface variation exceeds this stops growth (it joins but seeds no further).
  // Surface variation is at most 1/3, so the paper's 1.0 disables the test: only the angle counts.
  double curvature_threshold = 1.0;
  int min_points = 50;  // smaller fragments are edge points (no region, salient), >= 1
  // Area estimator (docs/method.md "Region area vs tactile patch").
  double area_voxel = 0.002;          // voxel edge r (m), > 0
  double patch_area = 0.055 * 0.030;  // theta_surf (m^2): the tactile pad's active area
};

struct SmoothRegion {
  std::vector<int> indices;  // into the cloud, ascending
  double area = 0.0;         // estimated surface area (m^2)
  bool large = false;        // area > patch_area: gets supervoxels; else it is a "small region"
};

struct SmoothRegions {
  // Per input point: index into `regions`, or -1 for an edge point (a fragment smaller than
  // min_points, a point without a normal, or a non-finite point; see `edge_points`).
  std::vector<int> labels;
  // Largest first (ties by smallest point index), so labels do not depend on thread count.
  std::vector<SmoothRegion> regions;
  std::size_t edge_points = 0;          // finite points with label -1
  double grow_ms = 0.0, area_ms = 0.0;  // wall time of growth and of the area estimates
  std::size_t large() const;
  std::size_t small() const { return regions.size() - large(); }
};

// Grows regions over the table's first params.k neighbours, seeding from the flattest point
// (ascending curvature, ties by index) like PCL. Throws palpate::Error when the sizes of cloud,
// normals and table disagree or params are out of range.
SmoothRegions computeSmoothRegions(const Cloud& cloud, const Normals& normals,
                                   const NeighbourTable& table, const RegionParams& params = {});
// Convenience: estimates normals (NormalParams defaults) and the table itself.
SmoothRegions computeSmoothRegions(const Cloud& cloud, const RegionParams& params = {});

// Voxel-column area estimator (m^2): each point falls in the voxel-grid column (edge `voxel`)
// along the dominant axis a of its normal, split by the sign of n_a; each occupied column with
// unit mean normal n adds voxel^2 / |n_a|. Within 10% on planes and cylinders in any pose
// (docs/method.md count of occupied 3D voxels at voxel^2 / (|nx| + |ny| + |nz|) reads 13-16% low
// there, as voxels clipped at a corner hold no sample). Points with NaN normals are skipped.
double estimateSurfaceArea(const Cloud& cloud, const std::vector<int>& indices,
                           const std::vector<Eigen::Vector3f>& normals, double voxel);

}  // namespace palpate

#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "palpate/core/normals.h"
#include "palpate/core/smooth_regions.h"
#include "palpate/core/supervoxels.h"
#include "palpate/core/types.h"

namespace palpate {

// The tactile saliency map (paper III-B; docs/method.md "Saliency map"). Defaults are the paper's.
struct SaliencyParams {
  NormalParams normals;          // k = 50 (or the normal scale `radius`)
  RegionParams regions;          // 0.06 rad, curvature 1.0 (off), k = 30, >= 50 points, 55x30 mm
  SupervoxelParams supervoxels;  // V_res 5 mm, S_dist 10 mm, eq. 2 weights 0.2 / 0.8 / 0.8
  // A labelled point is at an interconnection (salient) when a point within
  // `interconnection_radius` (m, (0, 0.05]) carries another label; edge points are salient in
  // themselves. interconnection_k > 0 looks only at that many nearest points (within the
  // radius), which keeps the band about one point spacing wide; 0 = every neighbour of the
  // table within the radius (the neighbour table holds max(normals.k, regions.k) points).
  int interconnection_k = 0;
  double interconnection_radius = 0.005;
  // Also count boundaries between two supervoxels of one large region (the paper's literal
  // "interconnections of the computed clusters and all individual supervoxels"). Off by
  // default: supervoxels are S_dist = 10 mm across, so their boundaries make nearly every point
  // of a large region salient (95.5% of milk_color.pcd at 5 mm, 70% even with
  // interconnection_k = 6), which leaves no map. Off, the interconnections are those between
  // smooth regions (small regions, and each large region as a whole) plus the edge points;
  // supervoxels still give the combined labels and the tactile poses.
  bool supervoxel_interconnections = false;
  double sigma = 0.005;  // saliency value exp(-d^2 / (2 sigma^2)), d to the nearest salient (m)
  // Adaptive density (docs/method.md "Adaptive density"): the stages run on one point per cube
  // of this size (m, [0, 0.01]; the member nearest the cube's centroid) and every input point
  // takes its cube's results, so a cloud denser than the method needs costs about what its
  // thinning costs. V_res / 4 = 1.25 mm: the k = 50 nearest points then span about V_res
  // (radius ~ spacing sqrt(50 / pi)), as on the Kinect-density clouds the paper's values come
  // from. Only an oversampled cloud is thinned (at least 4 points per occupied cube on average,
  // i.e. spacing about half the cube or finer); any other runs unchanged. 0 = every point.
  double thinning = 0.00125;
};

// Points farther than this many sigma from every salient point get the value 0 (exactly: the
// true value there is below exp(-8) = 3.4e-4), which bounds the nearest-salient search.
constexpr double kSaliencyReach = 4.0;

struct SaliencyTimings {  // wall time per stage (ms)
  double neighbours = 0, normals = 0, regions = 0, areas = 0, voxels = 0, fpfh = 0, supervoxels = 0,
         saliency = 0, thinning = 0, carry_back = 0, total = 0;
};

// Everything the GUI inspector, the selection and the study need; every per-point vector is
// aligned with the input cloud (non-finite points: NaN normal, label -1, not salient, value 0).
struct SaliencyMap {
  std::size_t points = 0;         // input size
  std::size_t finite_points = 0;  // points with finite coordinates
  // Points the stages ran on: finite_points, or fewer when the cloud was thinned
  // (SaliencyParams::thinning).
  std::size_t computed_points = 0;
  Normals normals;          // per-point normal (away from normals.centroid) and curvature
  SmoothRegions regions;    // per-point region label, regions with area and large flag
  Supervoxels supervoxels;  // in the large regions; Voxel/Supervoxel::region is the
                            // smooth-region index
  // Per point: the combined label (docs/method.md): a small region r -> r; a supervoxel s ->
  // regions.regions.size() + s; an edge point or non-finite point -> -1.
  std::vector<int> labels;
  std::vector<float> saliency;        // per point, in [0, 1]
  std::vector<std::uint8_t> salient;  // per point, 1 = salient (edge or interconnection)
  std::size_t salient_points = 0;
  SaliencyTimings timings;

  int regionLabel(int region) const { return region; }
  int supervoxelLabel(int supervoxel) const {
    return static_cast<int>(regions.regions.size()) + supervoxel;
  }
  bool isSupervoxelLabel(int label) const {
    return label >= static_cast<int>(regions.regions.size());
  }
};

// Normals, smooth regions with areas, supervoxels in the large regions, the combined labelling,
// salient points and the per-point value. One neighbour search is shared by all stages; OpenMP
// where it pays; identical output for any thread count. Throws palpate::Error on an empty,
// all-NaN, too small or collinear cloud, and on bad params (naming the field).
SaliencyMap computeSaliency(const Cloud& cloud, const SaliencyParams& params = {});

}  // namespace palpate

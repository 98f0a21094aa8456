#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate {

// Our VCCS [20] with the paper's 39-D feature and distance (paper III-B, eq. 1-2; docs/method.md
// "Supervoxels"), on pcl::octree::OctreePointCloudAdjacency voxels.
struct SupervoxelParams {
  double voxel_resolution = 0.005;     // V_res (m), (0, 1)
  double seed_resolution = 0.01;       // S_dist: seed grid spacing (m), >= voxel_resolution
  double color_weight = 0.2;           // lambda (eq. 2), >= 0
  double spatial_weight = 0.8;         // mu (eq. 2), >= 0
  double fpfh_weight = 0.8;            // epsilon (eq. 2), >= 0
  double color_normalization = 100.0;  // m (eq. 2), CIELab units, > 0
  double fpfh_radius = 0.0;            // FPFH radius over voxel centroids (m); 0 = 2 V_res
  // Growth reaches at most round(search_factor * S_dist / V_res) adjacency rings from a seed
  // in the constrained passes (VCCS's search volume; PCL uses 1.8). Voxels left out are then
  // flooded into the nearest adjacent supervoxel, so no voxel ends unlabelled.
  double search_factor = 1.8;
  int refinement_passes = 2;  // re-seed at the centre and regrow, [0, 10]
  // A supervoxel with fewer voxels joins its adjacent supervoxel nearest in D, >= 1.
  int min_voxels = 3;
};

constexpr int kFpfhBins = 33;
using Fpfh = Eigen::Matrix<float, kFpfhBins, 1>;

// Feature F = [x, y, z, L, a, b, FPFH_1..33] (eq. 1).
struct VoxelFeature {
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero();  // voxel centroid (m)
  Eigen::Vector3f lab = Eigen::Vector3f::Zero();  // CIELab of the mean colour (L in [0, 100])
  Fpfh fpfh = Fpfh::Constant(1.0f / kFpfhBins);   // sums to 1
};

// Eq. 2: D = sqrt(lambda Dc^2 / m^2 + mu Ds^2 / (3 S_dist^2) + eps DH^2), Dc Euclidean in CIELab,
// Ds Euclidean in metres, DH = 1 - sum_i min(h1_i, h2_i) (histogram intersection).
double supervoxelDistance(const VoxelFeature& a, const VoxelFeature& b,
                          const SupervoxelParams& params = {});

// sRGB (0-255, D65) to CIELab.
Eigen::Vector3f rgbToLab(std::uint8_t r, std::uint8_t g, std::uint8_t b);

// FPFH [21] of each point over its neighbours (self excluded), as PCL's FPFHEstimation: the sum
// of the neighbours' SPFH weighted by 1 / squared distance, each 11-bin sub-histogram normalized;
// then divided so the 33 bins sum to 1 (PCL's signature / 300). A point with no usable neighbour
// gets the uniform histogram (no shape information). OpenMP over points.
std::vector<Fpfh> computeFpfh(const std::vector<Eigen::Vector3f>& points,
                              const std::vector<Eigen::Vector3f>& normals,
                              const std::vector<std::vector<int>>& neighbours);

struct Voxel {
  int region = -1;              // smooth region it was built in
  std::vector<int> points;      // cloud indices, ascending
  std::vector<int> neighbours;  // 26-adjacent voxels of the same region, ascending
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // mean of its points' normals, unit
  VoxelFeature feature;
  int supervoxel = -1;  // label (index into Supervoxels::supervoxels)
};

struct Supervoxel {
  int label = -1;           // index into Supervoxels::supervoxels
  int region = -1;          // smooth region it lies in
  std::vector<int> voxels;  // indices into Supervoxels::voxels, ascending
  std::vector<int> points;  // cloud indices, ascending
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of its points (m)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    // PCA of its points, away from the object
  VoxelFeature feature;       // mean feature of its voxels (the final centre)
  std::vector<int> adjacent;  // labels of supervoxels with a 26-adjacent voxel, ascending
};

struct Supervoxels {
  std::vector<Voxel> voxels;
  std::vector<Supervoxel> supervoxels;
  std::vector<int> point_voxel;       // per cloud point: voxel index or -1
  std::vector<int> point_supervoxel;  // per cloud point: supervoxel label or -1
  double voxels_ms = 0.0, fpfh_ms = 0.0, clustering_ms = 0.0;  // wall time per stage
};

// Supervoxels of each given point set (the large smooth regions; region r = regions[r]), each
// voxelized on its own. `normals` are per cloud point (NaN allowed: such points are skipped);
// `object_centroid` orients the supervoxel normals. Deterministic for any thread count. Throws
// palpate::Error for bad params, mismatched sizes or out-of-range indices.
Supervoxels computeSupervoxels(const Cloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                               const std::vector<std::vector<int>>& regions,
                               const Eigen::Vector3d& object_centroid,
                               const SupervoxelParams& params = {});

}  // namespace palpate

#pragma once

// The PCL algorithms whose libraries are heavy to load (libpcl_segmentation: supervoxels and
// LCCP; libpcl_features: VFH) sit behind this table of functions, in a module of their own
// (libpalpate_pcl_compute.so, core/pcl_compute/) that a process loads the first time it needs
// one, so that a command that needs neither starts without them (docs/architecture.md "The two
// executables"). Internal to palpate_core.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

namespace palpate::detail {

// PCL's supervoxels (VCCS) of a cloud and LCCP's segments of them, as plain data.
struct ConvexPatchParams {
  float voxel = 0.0075f;  // voxel size (m)
  float seed = 0.03f;     // seed spacing (m)
  float colour_importance = 0.0f;
  float spatial_importance = 1.0f;
  float normal_importance = 4.0f;
  float tolerance_deg = 10.0f;  // LCCP concavity tolerance
  bool sanity_check = true;     // LCCP sanity criterion
};
struct ConvexPatchData {
  std::vector<std::uint32_t> supervoxels;  // labels, ascending (fewer than 2: nothing else is set)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> adjacency;  // PCL's order
  std::vector<std::uint32_t> point_supervoxel;  // each point's supervoxel (0: none)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> segment_of_supervoxel;  // ascending
};

// VFH of a patch whose points are their own normals, with the centroid and mean normal given.
struct VfhInput {
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f mean_normal = Eigen::Vector3f::UnitZ();
  bool normalize_distance = false;
  bool fill_size_component = false;
};

struct PclCompute {
  // Supervoxels with geometry-only weights, in the cloud's frame, then LCCP when there are two.
  ConvexPatchData (*convex_patches)(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                                    const ConvexPatchParams& params);
  // The 308 bins; false when PCL returned no signature.
  bool (*vfh)(const VfhInput& input, std::array<float, 308>& histogram);
};

// The module's table; loads the module on first use. Throws Error naming the paths tried and
// the remedy when it cannot be loaded.
const PclCompute& pclCompute();

}  // namespace palpate::detail

// The module's one entry point (C linkage, versioned by its name).
extern "C" const palpate::detail::PclCompute* palpate_pcl_compute_v1();

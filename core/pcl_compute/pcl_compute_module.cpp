// libpalpate_pcl_compute.so: the PCL algorithms of core/src/pcl_compute.h, linked against PCL's
// segmentation and features libraries, which only this module loads (docs/architecture.md "The
// two executables"). What is done with their results is in core (convexity_segmentation.cpp,
// tactile_descriptor.cpp).

#include "pcl_compute.h"

#include <iterator>
#include <map>
#include <memory>

#include <pcl/features/vfh.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

namespace palpate::detail {
namespace {

using Xyz = pcl::PointXYZ;

ConvexPatchData convexPatches(const pcl::PointCloud<Xyz>::Ptr& cloud,
                              const ConvexPatchParams& params) {
  // Voxels of one size in metres at every depth: PCL's single-camera transform (voxels growing
  // with depth) is off.
  pcl::SupervoxelClustering<Xyz> vccs(params.voxel, params.seed);
  vccs.setUseSingleCameraTransform(false);
  vccs.setInputCloud(cloud);
  vccs.setColorImportance(params.colour_importance);
  vccs.setSpatialImportance(params.spatial_importance);
  vccs.setNormalImportance(params.normal_importance);
  std::map<std::uint32_t, pcl::Supervoxel<Xyz>::Ptr> supervoxels;
  vccs.extract(supervoxels);
  ConvexPatchData out;
  for (const auto& entry : supervoxels) out.supervoxels.push_back(entry.first);
  if (supervoxels.size() < 2) return out;

  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  vccs.getSupervoxelAdjacency(adjacency);
  out.adjacency.assign(adjacency.begin(), adjacency.end());
  const auto labelled = vccs.getLabeledCloud();
  out.point_supervoxel.reserve(labelled->size());
  for (const auto& p : *labelled) out.point_supervoxel.push_back(p.label);

  pcl::LCCPSegmentation<Xyz> lccp;
  lccp.setConcavityToleranceThreshold(params.tolerance_deg);
  lccp.setSanityCheck(params.sanity_check);
  lccp.setKFactor(0);
  lccp.setSmoothnessCheck(false, params.voxel, params.seed);
  lccp.setMinSegmentSize(0);  // fragments are merged in core
  lccp.setInputSupervoxels(supervoxels, adjacency);
  lccp.segment();
  std::map<std::uint32_t, std::uint32_t> segment_of_supervoxel;
  lccp.getSupervoxelToSegmentMap(segment_of_supervoxel);
  out.segment_of_supervoxel.assign(segment_of_supervoxel.begin(), segment_of_supervoxel.end());
  return out;
}

bool vfh(const VfhInput& in, std::array<float, 308>& histogram) {
  pcl::VFHEstimation<pcl::PointNormal, pcl::PointNormal, pcl::VFHSignature308> estimation;
  estimation.setInputCloud(in.cloud);
  estimation.setInputNormals(in.cloud);
  // VFH uses no neighbourhoods (every point is paired with the centroid), but Feature requires a
  // search method.
  estimation.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
  estimation.setViewPoint(in.viewpoint.x(), in.viewpoint.y(), in.viewpoint.z());
  estimation.setUseGivenCentroid(true);
  estimation.setCentroidToUse(in.centroid);
  estimation.setUseGivenNormal(true);
  estimation.setNormalToUse(in.mean_normal);
  estimation.setNormalizeBins(true);
  estimation.setNormalizeDistance(in.normalize_distance);
  estimation.setFillSizeComponent(in.fill_size_component);
  pcl::PointCloud<pcl::VFHSignature308> out;
  estimation.compute(out);
  if (out.size() != 1) return false;
  std::copy(std::begin(out[0].histogram), std::end(out[0].histogram), histogram.begin());
  return true;
}

}  // namespace
}  // namespace palpate::detail

extern "C" __attribute__((visibility("default"))) const palpate::detail::PclCompute*
palpate_pcl_compute_v1() {
  static const palpate::detail::PclCompute table{&palpate::detail::convexPatches,
                                                 &palpate::detail::vfh};
  return &table;
}

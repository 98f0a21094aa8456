// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "convexity_segmentation.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>

#include <pcl/search/kdtree.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "pcl_compute.h"

namespace palpate::detail {
namespace {

using Xyz = pcl::PointXYZ;

// Supervoxel weights of the distance (PCL's SupervoxelClustering): geometry only, so that a
// printed box is one object; normals weigh four times the position (the values of PCL's LCCP
// example; docs/method.md "Preprocessing").
constexpr float kColourImportance = 0.0f;
constexpr float kSpatialImportance = 1.0f;
constexpr float kNormalImportance = 4.0f;

// The quadric fit uses at most this many points of a segment, evenly strided.
constexpr std::size_t kCurvatureSamples = 4000;

// LCCP segments of one cluster as a graph: their points (indices into the camera-frame cloud) and
// supervoxel counts, their height ranges above the table, and the number of supervoxel adjacencies
// each pair shares.
class SegmentGraph {
 public:
  SegmentGraph(int n, const pcl::PointCloud<pcl::PointXYZ>& camera_points)
      : camera_points_(camera_points),
        members_(n),
        supervoxels_(n, 0),
        inside_(n, -1),
        lowest_(n, std::numeric_limits<double>::max()),
        highest_(n, std::numeric_limits<double>::lowest()),
        shared_(n),
        merged_into_(n, -1) {}

  // Point k of the camera-frame cloud belongs to segment s and lies `height` above the table (m).
  void addPoint(int s, int k, double height) {
    members_[s].push_back(k);
    lowest_[s] = std::min(lowest_[s], height);
    highest_[s] = std::max(highest_[s], height);
  }
  void addSupervoxel(int s) { ++supervoxels_[s]; }
  void addAdjacency(int a, int b) {
    if (a == b) return;
    ++shared_[a][b];
    ++shared_[b][a];
  }

  // Merges, smallest first, every segment that has a neighbour and is a fragment, a container's
  // inside or a part hanging from its neighbour (see convexSegments), until none is left.
  void mergeParts(const ConvexityParams& p) {
    const int n = static_cast<int>(members_.size());
    for (;;) {
      int pick = -1, pick_target = -1;
      for (int s = 0; s < n; ++s) {
        if (merged_into_[s] >= 0 || shared_[s].empty()) continue;
        const int target = neighbourOf(s);
        const bool fragment = size(s) < p.min_points || supervoxels_[s] < p.min_supervoxels;
        const bool hanging =
            lowest_[s] > p.support_height && highest_[s] <= highest_[target] + p.hang_tolerance;
        if (!fragment && !hanging && !inside(s, p.max_concave_curvature)) continue;
        if (pick < 0 || size(s) < size(pick)) pick = s, pick_target = target;
      }
      if (pick < 0) return;
      merge(pick, pick_target);
    }
  }

  // The point lists (indices into the camera-frame cloud) of the segments left, unordered; none
  // empty.
  std::vector<std::vector<int>> parts() && {
    std::vector<std::vector<int>> out;
    for (std::size_t s = 0; s < members_.size(); ++s)
      if (merged_into_[s] < 0 && !members_[s].empty()) out.push_back(std::move(members_[s]));
    return out;
  }

 private:
  int size(int s) const { return static_cast<int>(members_[s].size()); }

  // Whether segment s is concave as the camera (the origin) sees it; computed once per segment.
  bool inside(int s, double max_concave_curvature) {
    if (inside_[s] < 0) {
      const std::size_t stride = std::max<std::size_t>(1, members_[s].size() / kCurvatureSamples);
      std::vector<Eigen::Vector3d> sample;
      for (std::size_t j = 0; j < members_[s].size(); j += stride) {
        sample.push_back(camera_points_[members_[s][j]].getVector3fMap().cast<double>());
      }
      inside_[s] = meanCurvatureTowards(sample, Eigen::Vector3d::Zero()) > max_concave_curvature;
    }
    return inside_[s] > 0;
  }

  void merge(int from, int into) {
    members_[into].insert(members_[into].end(), members_[from].begin(), members_[from].end());
    members_[from].clear();
    supervoxels_[into] += supervoxels_[from];
    inside_[into] = -1;  // a new shape
    lowest_[into] = std::min(lowest_[into], lowest_[from]);
    highest_[into] = std::max(highest_[into], highest_[from]);
    for (const auto& [c, count] : shared_[from]) {
      shared_[c].erase(from);
      if (c == into) continue;
      shared_[into][c] += count;
      shared_[c][into] += count;
    }
    shared_[from].clear();
    merged_into_[from] = into;
  }

  // The neighbour s shares the most supervoxel adjacencies with (ties: the larger one, then the
  // earlier one); s must have one.
  int neighbourOf(int s) const {
    int target = -1, best = 0;
    for (const auto& [c, count] : shared_[s]) {  // ascending c: ties keep the earlier one
      if (target < 0 || count > best || (count == best && size(c) > size(target))) {
        target = c;
        best = count;
      }
    }
    return target;
  }

  const pcl::PointCloud<pcl::PointXYZ>& camera_points_;
  std::vector<std::vector<int>> members_;
  std::vector<int> supervoxels_;
  std::vector<signed char> inside_;  // -1 not computed yet
  std::vector<double> lowest_, highest_;
  std::vector<std::map<int, int>> shared_;
  std::vector<int> merged_into_;
};

}  // namespace

double meanCurvatureTowards(const std::vector<Eigen::Vector3d>& points,
                            const Eigen::Vector3d& eye) {
  if (points.size() < 6) return 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(scatter);
  Eigen::Vector3d h_axis = pca.eigenvectors().col(0);
  if (h_axis.dot(eye - centroid) < 0) h_axis = -h_axis;
  const Eigen::Vector3d u_axis = pca.eigenvectors().col(2), v_axis = pca.eigenvectors().col(1);
  // Normal equations of the 6-term quadric, in centimetres to keep them well conditioned.
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = (p - centroid) * 100.0;
    const double u = d.dot(u_axis), v = d.dot(v_axis);
    Eigen::Matrix<double, 6, 1> row;
    row << u * u, v * v, u * v, u, v, 1.0;
    ata += row * row.transpose();
    atb += row * d.dot(h_axis);
  }
  const Eigen::Matrix<double, 6, 1> q = ata.ldlt().solve(atb);
  return (q[0] + q[1]) * 100.0;  // 1/cm -> 1/m
}

namespace {

// The cluster's points (ascending indices into `cloud`) in the camera frame, where the
// supervoxels' normals face the camera.
pcl::PointCloud<Xyz>::Ptr inCameraFrame(const Cloud& cloud, const std::vector<int>& members,
                                        const ConvexityParams& params) {
  pcl::PointCloud<Xyz>::Ptr xyz(new pcl::PointCloud<Xyz>);
  xyz->reserve(members.size());
  const Eigen::Affine3f camera_from_points = params.camera_from_points.cast<float>();
  for (int i : members) {
    Xyz q;
    q.getVector3fMap() = camera_from_points * cloud[i].getVector3fMap();
    xyz->push_back(q);
  }
  return xyz;
}

// PCL's supervoxels of the cluster and LCCP's segments of them (through the PCL module,
// pcl_compute.h): segment ids compacted to 0..m-1, in the order of LCCP's labels.
struct ConvexPatches {
  ConvexPatchData data;
  std::map<std::uint32_t, std::uint32_t> segment_of_supervoxel;
  std::map<std::uint32_t, int> compact;
  int m = 0;
  int segmentOf(std::uint32_t supervoxel) const {
    const auto it = segment_of_supervoxel.find(supervoxel);
    return it == segment_of_supervoxel.end() ? -1 : compact.at(it->second);
  }
};

// PCL's supervoxels (VCCS) of the cluster, their adjacency, each point's label and LCCP's
// convexity segments of them (merging is ours, below). Voxels of one size in metres at every
// depth (PCL's single-camera transform is off), so a 7.5 mm voxel means the same on a Kinect scene
// and a RealSense crop.
ConvexPatches convexPatches(const pcl::PointCloud<Xyz>::Ptr& xyz, const ConvexityParams& params) {
  ConvexPatchParams p;
  p.voxel = static_cast<float>(params.voxel);
  p.seed = static_cast<float>(params.seed);
  p.colour_importance = kColourImportance;
  p.spatial_importance = kSpatialImportance;
  p.normal_importance = kNormalImportance;
  p.tolerance_deg = static_cast<float>(params.tolerance_deg);
  p.sanity_check = params.sanity_check;
  ConvexPatches patches;
  patches.data = pclCompute().convex_patches(xyz, p);
  patches.segment_of_supervoxel.insert(patches.data.segment_of_supervoxel.begin(),
                                       patches.data.segment_of_supervoxel.end());
  for (const auto& entry : patches.segment_of_supervoxel) patches.compact.emplace(entry.second, 0);
  for (auto& entry : patches.compact) entry.second = patches.m++;
  return patches;
}

// Each point's segment; points outside every supervoxel take their nearest labelled point's.
// Empty when no point has a segment.
std::vector<int> pointSegments(const pcl::PointCloud<Xyz>::Ptr& xyz, const ConvexPatches& patches) {
  const int n = static_cast<int>(xyz->size());
  std::vector<int> segment(n, -1);
  pcl::PointCloud<Xyz>::Ptr with_label(new pcl::PointCloud<Xyz>);
  std::vector<int> with_label_segment;
  for (int k = 0; k < n; ++k) {
    const std::uint32_t label = patches.data.point_supervoxel[k];
    if (label != 0) segment[k] = patches.segmentOf(label);
    if (segment[k] >= 0) {
      with_label->push_back((*xyz)[k]);
      with_label_segment.push_back(segment[k]);
    }
  }
  if (with_label->empty()) return {};
  if (static_cast<int>(with_label->size()) < n) {
    pcl::search::KdTree<Xyz> tree;
    tree.setInputCloud(with_label);
    std::vector<int> nn(1);
    std::vector<float> d2(1);
    for (int k = 0; k < n; ++k) {
      if (segment[k] >= 0) continue;
      tree.nearestKSearch((*xyz)[k], 1, nn, d2);
      segment[k] = with_label_segment[nn[0]];
    }
  }
  return segment;
}

// The segments merged into objects (SegmentGraph::mergeParts), as indices into `cloud`, each
// ascending, ordered by their first index.
std::vector<std::vector<int>> mergedParts(const Cloud& cloud, const std::vector<int>& members,
                                          const pcl::PointCloud<Xyz>& xyz,
                                          const std::vector<int>& segment,
                                          const ConvexPatches& patches,
                                          const ConvexityParams& params) {
  SegmentGraph graph(patches.m, xyz);
  const Eigen::Vector3d up = params.table.head<3>();
  for (std::size_t k = 0; k < members.size(); ++k) {
    const Eigen::Vector3d v = cloud[members[k]].getVector3fMap().cast<double>();
    graph.addPoint(segment[k], static_cast<int>(k), up.dot(v) + params.table[3]);
  }
  for (const std::uint32_t supervoxel : patches.data.supervoxels) {
    const int s = patches.segmentOf(supervoxel);
    if (s >= 0) graph.addSupervoxel(s);
  }
  for (const auto& [a, b] : patches.data.adjacency) {
    const int sa = patches.segmentOf(a), sb = patches.segmentOf(b);
    if (sa >= 0 && sb >= 0) graph.addAdjacency(sa, sb);
  }
  graph.mergeParts(params);

  // Back to indices into `cloud`: members is ascending, so sorted k gives ascending indices.
  std::vector<std::vector<int>> out = std::move(graph).parts();
  for (auto& part : out) {
    std::sort(part.begin(), part.end());
    for (int& k : part) k = members[k];
  }
  std::sort(out.begin(), out.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.front() < b.front();
  });
  return out;
}

}  // namespace

std::vector<std::vector<int>> convexSegments(const CloudConstPtr& cloud,
                                             const std::vector<int>& cluster,
                                             const ConvexityParams& params) {
  std::vector<int> members(cluster);
  std::sort(members.begin(), members.end());
  const pcl::PointCloud<Xyz>::Ptr xyz = inCameraFrame(*cloud, members, params);
  const ConvexPatches patches = convexPatches(xyz, params);
  if (patches.data.supervoxels.size() < 2 || patches.m < 2) return {members};
  const std::vector<int> segment = pointSegments(xyz, patches);
  if (segment.empty()) return {members};
  return mergedParts(*cloud, members, *xyz, segment, patches, params);
}

}  // namespace palpate::detail

// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "scene_filters.h"
#include "parallel_failure.h"
#include "voxel_key.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include <pcl/search/kdtree.h>

namespace palpate::detail {

std::vector<int> removeStatisticalOutliers(const CloudConstPtr& cloud, int k, double stddev_mul) {
  const int n = static_cast<int>(cloud->size());
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  if (k <= 0 || n <= k) return all;
  pcl::search::KdTree<PointT> tree(false);  // unsorted results: faster, the mean needs no order
  tree.setInputCloud(cloud);
  std::vector<double> mean_dist(n, 0.0);
  detail::ParallelFailure failure;  // docs/architecture.md, "Exceptions and OpenMP regions"
#pragma omp parallel
  {
    std::vector<int> nn;
    std::vector<float> d2;
    failure.run([&] {
      nn.resize(k + 1);
      d2.resize(k + 1);
    });
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i)
      failure.run([&] {
        const int found = tree.nearestKSearch((*cloud)[i], k + 1, nn, d2);
        double sum = 0.0;
        int used = 0;
        for (int j = 0; j < found; ++j) {
          if (nn[j] == i) continue;  // the query point itself
          sum += std::sqrt(static_cast<double>(d2[j]));
          if (++used == k) break;
        }
        mean_dist[i] = used > 0 ? sum / used : 0.0;
      });
  }
  failure.rethrow();
  // Sequential reduction: the same sums for any thread count.
  double sum = 0.0, sq = 0.0;
  for (double d : mean_dist) {
    sum += d;
    sq += d * d;
  }
  const double mean = sum / n;
  const double var = std::max(0.0, (sq - sum * sum / n) / std::max(1, n - 1));
  const double limit = mean + stddev_mul * std::sqrt(var);
  std::vector<int> kept;
  kept.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (mean_dist[i] <= limit) kept.push_back(i);
  }
  return kept;
}

std::vector<std::vector<int>> euclideanClusters(const CloudConstPtr& cloud,
                                                const std::vector<int>& indices, double tolerance,
                                                int min_points, int max_points) {
  if (indices.empty()) return {};
  // Voxelize: sort point indices by voxel key.
  const double leaf = tolerance / 2.0;
  struct Entry {
    std::uint64_t key;
    int index;
  };
  std::vector<Entry> entries;
  entries.reserve(indices.size());
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  for (int i : indices) lo = lo.cwiseMin((*cloud)[i].getVector3fMap());
  for (int i : indices) {
    const Eigen::Vector3f rel = ((*cloud)[i].getVector3fMap() - lo) / static_cast<float>(leaf);
    const std::int64_t x = static_cast<std::int64_t>(rel.x()),
                       y = static_cast<std::int64_t>(rel.y()),
                       z = static_cast<std::int64_t>(rel.z());
    entries.push_back({detail::packVoxelKey(x, y, z), i});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });
  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> voxel_start;  // into entries
  for (std::size_t e = 0; e < entries.size();) {
    std::size_t f = e;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    while (f < entries.size() && entries[f].key == entries[e].key) {
      c += (*cloud)[entries[f].index].getVector3fMap().cast<double>();
      ++f;
    }
    pcl::PointXYZ q;
    q.getVector3fMap() = (c / static_cast<double>(f - e)).cast<float>();
    centroids->push_back(q);
    voxel_start.push_back(e);
    e = f;
  }
  voxel_start.push_back(entries.size());
  const int nv = static_cast<int>(centroids->size());

  // Connected components over voxel centroids (breadth-first, deterministic order).
  pcl::search::KdTree<pcl::PointXYZ> tree(false);
  tree.setInputCloud(centroids);
  std::vector<int> component(nv, -1);
  std::vector<std::vector<int>> clusters;
  std::vector<int> nn;
  std::vector<float> d2;
  for (int seed = 0; seed < nv; ++seed) {
    if (component[seed] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    std::vector<int> queue{seed};
    component[seed] = id;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      tree.radiusSearch((*centroids)[queue[head]], tolerance, nn, d2);
      for (int v : nn) {
        if (component[v] < 0) {
          component[v] = id;
          queue.push_back(v);
        }
      }
    }
    std::vector<int> points;
    for (int v : queue) {
      for (std::size_t e = voxel_start[v]; e < voxel_start[v + 1]; ++e) {
        points.push_back(entries[e].index);
      }
    }
    const int size = static_cast<int>(points.size());
    if (size < min_points || size > max_points) continue;
    std::sort(points.begin(), points.end());
    clusters.push_back(std::move(points));
  }
  sortBySize(clusters);
  return clusters;
}

void sortBySize(std::vector<std::vector<int>>& clusters) {
  std::stable_sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    if (a.size() != b.size()) return a.size() > b.size();
    return a.front() < b.front();
  });
}

}  // namespace palpate::detail

#include "thinning.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <pcl/common/point_tests.h>

#include "palpate/core/error.h"
#include "voxel_key.h"

namespace palpate::detail {

namespace {

// (cube key, input index) of the finite points, sorted: each run of one key is a cube, members by
// index. Cubes of `cube` metres from `lo`.
std::vector<std::pair<std::uint64_t, int>> byCube(const Cloud& cloud, const Eigen::Vector3d& lo,
                                                  double cube, std::size_t finite_points) {
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(finite_points);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!pcl::isXYZFinite(p)) continue;
    const Eigen::Vector3d c = (p.getVector3fMap().cast<double>() - lo) / cube;
    keyed.emplace_back(packVoxelKey(static_cast<std::int64_t>(std::floor(c.x())),
                                    static_cast<std::int64_t>(std::floor(c.y())),
                                    static_cast<std::int64_t>(std::floor(c.z()))),
                       static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  return keyed;
}

// The representative of each cube (the member nearest the cube's centroid; ties: the smaller
// index), as input indices; cube_of[i] = the cube of each member.
std::vector<int> cubeRepresentatives(const Cloud& cloud,
                                     const std::vector<std::pair<std::uint64_t, int>>& keyed,
                                     std::vector<int>& cube_of) {
  std::vector<int> chosen;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (b < keyed.size() && keyed[b].first == keyed[a].first) {
      sum += cloud[keyed[b].second].getVector3fMap().cast<double>();
      ++b;
    }
    const Eigen::Vector3d centroid = sum / static_cast<double>(b - a);
    int best = keyed[a].second;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t m = a; m < b; ++m) {
      const int i = keyed[m].second;
      const double d2 = (cloud[i].getVector3fMap().cast<double>() - centroid).squaredNorm();
      if (d2 < best_d2) {  // members are in ascending index order: ties keep the smaller
        best_d2 = d2;
        best = i;
      }
      cube_of[i] = static_cast<int>(chosen.size());
    }
    chosen.push_back(best);
    a = b;
  }
  return chosen;
}

}  // namespace

Thinning thinToCubes(const Cloud& cloud, double cube) {
  PALPATE_CHECK(cube > 0 && std::isfinite(cube), "thinToCubes: cube " << cube << " m");
  Thinning t;
  const std::size_t n = cloud.size();
  t.representative.assign(n, -1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const PointT& p : cloud) {
    if (!pcl::isXYZFinite(p)) continue;
    ++t.finite_points;
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const auto keep_all = [&] {
    t.reduced = false;
    t.cloud.clear();
    t.source.clear();
    std::fill(t.representative.begin(), t.representative.end(), -1);
    return t;
  };
  if (t.finite_points == 0 ||
      ((hi - lo) / cube).maxCoeff() >= static_cast<double>(kVoxelKeyCells - 1)) {
    return keep_all();
  }

  const std::vector<std::pair<std::uint64_t, int>> keyed = byCube(cloud, lo, cube, t.finite_points);
  std::vector<int> cube_of(n, -1);  // per input point: cube index
  const std::vector<int> chosen = cubeRepresentatives(cloud, keyed, cube_of);
  t.mean_occupancy = static_cast<double>(t.finite_points) / static_cast<double>(chosen.size());
  if (t.mean_occupancy < kMinMeanOccupancy) return keep_all();  // not oversampled: keep every point

  // Thinned points in input order, so that index ties in the stages break as on the input.
  std::vector<int> order = chosen;
  std::sort(order.begin(), order.end());
  std::vector<int> thinned_of_input(n, -1);
  t.cloud.reserve(order.size());
  t.source.reserve(order.size());
  for (int i : order) {
    thinned_of_input[i] = static_cast<int>(t.source.size());
    t.source.push_back(i);
    t.cloud.push_back(cloud[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (cube_of[i] >= 0) t.representative[i] = thinned_of_input[chosen[cube_of[i]]];
  }
  t.cloud.width = static_cast<std::uint32_t>(t.cloud.size());
  t.cloud.height = 1;
  t.cloud.is_dense = true;
  t.reduced = true;
  return t;
}

}  // namespace palpate::detail

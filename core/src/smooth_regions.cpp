#include "palpate/core/smooth_regions.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>

#include "palpate/core/error.h"
#include "parallel_failure.h"

namespace palpate {
namespace {

void checkParams(const RegionParams& p, int table_k) {
  std::ostringstream os;
  if (p.k < 3 || p.k > table_k) {
    os << "region growing: k = " << p.k << " neighbours must be in [3, " << table_k
       << "] (the neighbour table's size); the paper uses 30";
  } else if (!(p.smoothness_angle > 0.0 && p.smoothness_angle <= M_PI / 2)) {
    os << "region growing: smoothness_angle = " << p.smoothness_angle
       << " rad must be in (0, pi/2]; the paper uses 0.06";
  } else if (!(p.curvature_threshold >= 0.0)) {
    os << "region growing: curvature_threshold = " << p.curvature_threshold
       << " must be >= 0 (1.0 disables it, as in the paper)";
  } else if (p.min_points < 1) {
    os << "region growing: min_points = " << p.min_points << " must be at least 1";
  } else if (!(p.area_voxel > 0.0 && p.area_voxel < 1.0)) {
    os << "region growing: area_voxel = " << p.area_voxel << " m must be in (0, 1)";
  } else if (!(p.patch_area > 0.0)) {
    os << "region growing: patch_area = " << p.patch_area << " m^2 must be positive";
  }
  if (!os.str().empty()) throw Error(os.str());
}

}  // namespace

std::size_t SmoothRegions::large() const {
  return static_cast<std::size_t>(
      std::count_if(regions.begin(), regions.end(), [](const SmoothRegion& r) { return r.large; }));
}

double estimateSurfaceArea(const Cloud& cloud, const std::vector<int>& indices,
                           const std::vector<Eigen::Vector3f>& normals, double voxel) {
  if (!(voxel > 0.0)) throw Error("area estimator: voxel size must be positive (m)");
  if (normals.size() != cloud.size()) {
    throw Error("area estimator: " + std::to_string(normals.size()) + " normals for " +
                std::to_string(cloud.size()) + " points; pass one normal per point");
  }
  // Each point falls in the r x r column, along the dominant axis of its normal (and that
  // axis' sign, so the two sides of a closed surface stay apart), of the voxel grid. A height
  // field over that axis crosses each occupied column once, with area r^2 / |n_axis| for the
  // column's unit mean normal n. (Counting occupied 3D voxels with r^2 / (|nx| + |ny| + |nz|)
  // each underestimates by 13-16% on a densely sampled plane in a random pose: the voxels a
  // tilted surface only clips at a corner hold no sample.)
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(indices.size());
  for (int i : indices) {
    const Eigen::Vector3f& n = normals[i];
    if (!n.allFinite()) continue;
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const std::uint64_t side = n[axis] < 0 ? 1 : 0;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const Eigen::Vector3d p = cloud[i].getVector3fMap().cast<double>();
    // Offset keeps keys positive for any coordinate within +-2 km.
    const auto ku = static_cast<std::uint64_t>(std::floor(p[u] / voxel) + (1 << 20)) & 0xFFFFF;
    const auto kv = static_cast<std::uint64_t>(std::floor(p[v] / voxel) + (1 << 20)) & 0xFFFFF;
    keyed.emplace_back((static_cast<std::uint64_t>(axis) << 62) | (side << 61) | (ku << 20) | kv,
                       i);
  }
  std::sort(keyed.begin(), keyed.end());
  double area = 0.0;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; b < keyed.size() && keyed[b].first == keyed[a].first; ++b)
      sum += normals[keyed[b].second].cast<double>();
    const int axis = static_cast<int>(keyed[a].first >> 62);
    const double len = sum.norm();
    // |n_axis| >= 1/sqrt(3) for the dominant axis; a cancelled mean cannot occur in a smooth
    // region, but would count at that bound.
    const double na = len > 1e-9 ? std::max(std::abs(sum[axis]) / len, 1.0 / std::sqrt(3.0))
                                 : 1.0 / std::sqrt(3.0);
    area += voxel * voxel / na;
    a = b;
  }
  return area;
}

namespace {

void checkInputs(const Cloud& cloud, const Normals& normals, const NeighbourTable& table,
                 const RegionParams& params) {
  const std::size_t n = cloud.size();
  if (normals.normal.size() != n || normals.curvature.size() != n || table.size() != n) {
    throw Error("region growing: cloud (" + std::to_string(n) + " points), normals (" +
                std::to_string(normals.normal.size()) + ") and neighbour table (" +
                std::to_string(table.size()) +
                " rows) must have the same size; compute them from the same cloud");
  }
  checkParams(params, table.k);
  if (table.inner != table.k && table.inner != params.k) {
    throw Error("region growing: the neighbour table ranks its first " +
                std::to_string(table.inner) + " entries but k = " + std::to_string(params.k) +
                " is asked; build it with nearestNeighbours(cloud, k_max, k)");
  }
}

// Region growing as PCL's smooth mode: seeds in ascending curvature, a neighbour joins when its
// normal is within the smoothness angle of the current point's, and grows on when its curvature
// is under the threshold. Every segment, in seed order.
std::vector<std::vector<int>> growSegments(const Normals& normals, const NeighbourTable& table,
                                           const RegionParams& params) {
  const std::size_t n = normals.normal.size();
  const float cos_threshold = static_cast<float>(std::cos(params.smoothness_angle));
  const float curv_threshold = static_cast<float>(params.curvature_threshold);
  // Seeds in ascending curvature; ties by index so the result never depends on sort internals.
  std::vector<int> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (normals.normal[i].allFinite()) order.push_back(static_cast<int>(i));
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return normals.curvature[a] < normals.curvature[b]; });

  std::vector<int> segment(n, -1);
  std::vector<std::vector<int>> segments;
  std::vector<int> queue;
  for (int seed : order) {
    if (segment[seed] >= 0) continue;
    const int id = static_cast<int>(segments.size());
    std::vector<int> members{seed};
    segment[seed] = id;
    queue.assign(1, seed);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int cur = queue[q];
      const Eigen::Vector3f& nc = normals.normal[cur];
      const int* row = table.row(static_cast<std::size_t>(cur));
      for (int j = 1; j < params.k; ++j) {
        const int nb = row[j];
        if (nb < 0 || segment[nb] >= 0) continue;
        const Eigen::Vector3f& nn = normals.normal[nb];
        if (!nn.allFinite()) continue;
        // Smooth mode as PCL: compare with the current point's normal, unsigned.
        if (std::abs(nc.dot(nn)) < cos_threshold) continue;
        segment[nb] = id;
        members.push_back(nb);
        if (normals.curvature[nb] <= curv_threshold) queue.push_back(nb);
      }
    }
    segments.push_back(std::move(members));
  }
  return segments;
}

// The regions: segments of at least min_points, largest first (ties by smallest point index),
// each ascending; each point's region in labels.
void keepRegions(std::vector<std::vector<int>> segments, const RegionParams& params, std::size_t n,
                 SmoothRegions& out) {
  std::vector<int> kept;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (static_cast<int>(segments[s].size()) >= params.min_points) {
      std::sort(segments[s].begin(), segments[s].end());
      kept.push_back(static_cast<int>(s));
    }
  }
  std::stable_sort(kept.begin(), kept.end(), [&](int a, int b) {
    if (segments[a].size() != segments[b].size()) return segments[a].size() > segments[b].size();
    return segments[a].front() < segments[b].front();
  });
  out.labels.assign(n, -1);
  out.regions.resize(kept.size());
  for (std::size_t r = 0; r < kept.size(); ++r) {
    out.regions[r].indices = std::move(segments[kept[r]]);
    for (int i : out.regions[r].indices) out.labels[i] = static_cast<int>(r);
  }
}

}  // namespace

SmoothRegions computeSmoothRegions(const Cloud& cloud, const Normals& normals,
                                   const NeighbourTable& table, const RegionParams& params) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::size_t n = cloud.size();
  checkInputs(cloud, normals, table, params);
  SmoothRegions out;
  keepRegions(growSegments(normals, table, params), params, n, out);

  // Each region's area against the tactile patch (docs/method.md "Region area vs tactile patch").
  const auto t1 = Clock::now();
  const long long nr = static_cast<long long>(out.regions.size());
  detail::ParallelFailure failure;  // docs/architecture.md, "Exceptions and OpenMP regions"
#pragma omp parallel for schedule(dynamic, 1)
  for (long long r = 0; r < nr; ++r)
    failure.run([&] {
      SmoothRegion& reg = out.regions[static_cast<std::size_t>(r)];
      reg.area = estimateSurfaceArea(cloud, reg.indices, normals.normal, params.area_voxel);
      reg.large = reg.area > params.patch_area;
    });
  failure.rethrow();
  for (std::size_t i = 0; i < n; ++i) {
    const PointT& p = cloud[i];
    if (out.labels[i] < 0 && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      ++out.edge_points;
  }
  const auto t2 = Clock::now();
  out.grow_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.area_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return out;
}

SmoothRegions computeSmoothRegions(const Cloud& cloud, const RegionParams& params) {
  const NormalParams np;
  detail::checkSurfaceCloud(cloud, "region growing");
  const NeighbourTable table = nearestNeighbours(cloud, std::max(np.k, params.k), params.k);
  const Normals normals = computeNormals(cloud, table, np);
  return computeSmoothRegions(cloud, normals, table, params);
}

}  // namespace palpate

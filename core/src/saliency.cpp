#include "palpate/core/saliency.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "neighbour_grid.h"
#include "palpate/core/error.h"
#include "thinning.h"

namespace palpate {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

bool isFinitePoint(const PointT& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

void checkParams(const SaliencyParams& p) {
  std::ostringstream os;
  if (!(p.interconnection_radius > 0.0 && p.interconnection_radius <= 0.05)) {
    os << "saliency: interconnection_radius = " << p.interconnection_radius
       << " m must be in (0, 0.05]";
  } else if (p.interconnection_k < 0 || p.interconnection_k > 200) {
    os << "saliency: interconnection_k = " << p.interconnection_k
       << " must be in [0, 200] (0 = no limit)";
  } else if (!(p.sigma > 0.0 && p.sigma <= 1.0)) {
    os << "saliency: sigma = " << p.sigma << " m must be in (0, 1]; the default is 0.005";
  } else if (!(p.thinning >= 0.0 && p.thinning <= 0.01)) {
    os << "saliency: thinning = " << p.thinning
       << " m must be in [0, 0.01] (0 = every point); the default is V_res / 4 = 0.00125";
  }
  if (!os.str().empty()) throw Error(os.str());
}

// The value map: exp(-d^2 / (2 sigma^2)), d the distance to the nearest salient point; 0 beyond
// kSaliencyReach sigma. Counts the salient points. `sources`, when given, are the salient points
// the distance is measured to (indices into `cloud`, a subset of the salient ones); by default all.
void fillValues(const Cloud& cloud, const SaliencyParams& params, SaliencyMap& map,
                const std::vector<int>* sources = nullptr) {
  const std::size_t n = cloud.size();
  map.salient_points = static_cast<std::size_t>(
      std::count_if(map.salient.begin(), map.salient.end(), [](std::uint8_t f) { return f != 0; }));
  map.saliency.assign(n, 0.0f);
  if (map.salient_points == 0) return;
  std::vector<int> salient_idx;
  if (sources) {
    salient_idx = *sources;
  } else {
    for (std::size_t i = 0; i < n; ++i)
      if (map.salient[i]) salient_idx.push_back(static_cast<int>(i));
  }
  const double inv2s2 = 1.0 / (2.0 * params.sigma * params.sigma);
  const float reach = static_cast<float>(kSaliencyReach * params.sigma);
  // Cells of at least reach / 3: a point far from every salient point looks at 7^3 cells.
  const detail::NeighbourGrid grid(cloud, salient_idx, 8.0, reach / 3.0);
  const long long nn = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long li = 0; li < nn; ++li) {
    const std::size_t i = static_cast<std::size_t>(li);
    if (map.salient[i]) {
      map.saliency[i] = 1.0f;
      continue;
    }
    if (!isFinitePoint(cloud[i])) continue;
    const float d2 = grid.nearestSq(cloud[i].getVector3fMap(), reach);
    if (std::isfinite(d2)) map.saliency[i] = static_cast<float>(std::exp(-d2 * inv2s2));
  }
}

// `in[rep[i]]` for every input point i, `none` where rep[i] < 0.
template <typename T>
std::vector<T> carried(const std::vector<T>& in, const std::vector<int>& rep, T none) {
  std::vector<T> out(rep.size(), none);
  for (std::size_t i = 0; i < rep.size(); ++i)
    if (rep[i] >= 0) out[i] = in[static_cast<std::size_t>(rep[i])];
  return out;
}

// Rebuilds each member list `list(l)` (ascending input indices) from the per-point labels.
void regroup(const std::vector<int>& label, std::size_t count,
             const std::function<std::vector<int>&(std::size_t)>& list) {
  for (std::size_t l = 0; l < count; ++l) list(l).clear();
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] >= 0) list(static_cast<std::size_t>(label[i])).push_back(static_cast<int>(i));
}

// The map computed on the thinned cloud, carried back to every point of `cloud`: each input point
// takes the normal, curvature, region, voxel, supervoxel, combined label and salient flag of its
// cube's representative; member lists are rebuilt over the input points and the value map is
// recomputed at full density, with distances to the nearest salient representative (at most one
// cube diagonal more than to the nearest salient input point; a dense salient set would make each
// lookup scan hundreds of points per grid cell). Region areas, voxel features, supervoxel centres
// and normals and normals.centroid (which oriented the normals) stay those of the thinned cloud
// (docs/method.md "Adaptive density").
SaliencyMap carryBack(SaliencyMap map, const detail::Thinning& t, const Cloud& cloud,
                      const SaliencyParams& params) {
  const std::vector<int>& rep = t.representative;
  std::vector<int> salient_representatives;  // input indices
  for (std::size_t j = 0; j < map.salient.size(); ++j)
    if (map.salient[j]) salient_representatives.push_back(t.source[j]);
  map.points = cloud.size();
  map.finite_points = t.finite_points;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  map.normals.normal = carried(map.normals.normal, rep, Eigen::Vector3f(nan, nan, nan));
  map.normals.curvature = carried(map.normals.curvature, rep, nan);
  map.normals.finite_points = t.finite_points;
  map.normals.with_normal = static_cast<std::size_t>(
      std::count_if(map.normals.normal.begin(), map.normals.normal.end(),
                    [](const Eigen::Vector3f& v) { return v.allFinite(); }));
  map.regions.labels = carried(map.regions.labels, rep, -1);
  regroup(map.regions.labels, map.regions.regions.size(),
          [&](std::size_t r) -> std::vector<int>& { return map.regions.regions[r].indices; });
  map.regions.edge_points = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    map.regions.edge_points += rep[i] >= 0 && map.regions.labels[i] < 0;
  Supervoxels& sv = map.supervoxels;
  sv.point_voxel = carried(sv.point_voxel, rep, -1);
  sv.point_supervoxel = carried(sv.point_supervoxel, rep, -1);
  regroup(sv.point_voxel, sv.voxels.size(),
          [&](std::size_t v) -> std::vector<int>& { return sv.voxels[v].points; });
  regroup(sv.point_supervoxel, sv.supervoxels.size(),
          [&](std::size_t s) -> std::vector<int>& { return sv.supervoxels[s].points; });
  map.labels = carried(map.labels, rep, -1);
  map.salient = carried(map.salient, rep, std::uint8_t{0});
  fillValues(cloud, params, map, &salient_representatives);
  return map;
}

void checkNeighbourCounts(const SaliencyParams& params) {
  if (params.normals.k < 3 || params.normals.k > 200) {
    throw Error("saliency: normals.k = " + std::to_string(params.normals.k) +
                " must be in [3, 200]; the paper uses 50");
  }
  if (params.regions.k < 3 || params.regions.k > 200) {
    throw Error("saliency: regions.k = " + std::to_string(params.regions.k) +
                " must be in [3, 200]; the paper uses 30");
  }
}

// The supervoxels of the large regions (docs/method.md "Supervoxels"), their region ids those of
// map.regions.
Supervoxels supervoxelsOfLargeRegions(const Cloud& cloud, const SaliencyMap& map,
                                      const SaliencyParams& params) {
  std::vector<std::vector<int>> large;
  std::vector<int> large_id;
  for (std::size_t r = 0; r < map.regions.regions.size(); ++r) {
    if (!map.regions.regions[r].large) continue;
    large.push_back(map.regions.regions[r].indices);
    large_id.push_back(static_cast<int>(r));
  }
  Supervoxels sv = computeSupervoxels(cloud, map.normals.normal, large, map.normals.centroid,
                                      params.supervoxels);
  for (Voxel& v : sv.voxels) v.region = large_id[v.region];
  for (Supervoxel& s : sv.supervoxels) s.region = large_id[s.region];
  return sv;
}

// Combined labelling: a small region's id, or the number of regions plus the supervoxel's for a
// point of a large region; -1 for an edge point.
std::vector<int> combinedLabels(const SaliencyMap& map, std::size_t n) {
  const int nregions = static_cast<int>(map.regions.regions.size());
  std::vector<int> labels(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int r = map.regions.labels[i];
    if (r < 0) continue;
    if (!map.regions.regions[r].large) {
      labels[i] = r;
    } else {
      const int s = map.supervoxels.point_supervoxel[i];
      PALPATE_CHECK(s >= 0, "point " << i << " of large region " << r << " has no supervoxel");
      labels[i] = nregions + s;
    }
  }
  return labels;
}

// Interconnections (docs/method.md "Saliency map"): a point is salient when it is an edge point
// or one of its interconnection_k nearest others within the radius carries another label. The
// label compared: supervoxels, or their whole region when supervoxel boundaries are not counted.
std::vector<std::uint8_t> interconnections(const Cloud& cloud, const NeighbourTable& table,
                                           const SaliencyMap& map, const SaliencyParams& params) {
  const std::size_t n = cloud.size();
  std::vector<int> compare(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    compare[i] = params.supervoxel_interconnections ? map.labels[i] : map.regions.labels[i];
  const float r2 =
      static_cast<float>(params.interconnection_radius * params.interconnection_radius);
  std::vector<std::uint8_t> salient(n, 0);
  const long long nn = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long li = 0; li < nn; ++li) {
    const std::size_t i = static_cast<std::size_t>(li);
    if (!isFinitePoint(cloud[i])) continue;
    const int own = compare[i];
    if (own < 0) {
      salient[i] = 1;  // edge point
      continue;
    }
    // The interconnection_k nearest others within the radius (rows are unsorted: rank them).
    const int* row = table.row(i);
    const float* d2 = table.rowDists(i);
    int nearer = 0;  // neighbours of another label, each with its rank among the row
    for (int j = 1; j < table.k && !salient[i]; ++j) {
      if (row[j] < 0 || d2[j] > r2) continue;
      const int other = compare[row[j]];
      if (other < 0 || other == own) continue;
      // Rank of row[j]: others strictly closer (ties by index), as the exact k-nearest order.
      nearer = 0;
      for (int m = 1;
           params.interconnection_k > 0 && m < table.k && nearer < params.interconnection_k; ++m) {
        if (row[m] < 0 || m == j) continue;
        if (d2[m] < d2[j] || (d2[m] == d2[j] && row[m] < row[j])) ++nearer;
      }
      if (params.interconnection_k == 0 || nearer < params.interconnection_k) salient[i] = 1;
    }
  }
  return salient;
}

// The stages of docs/method.md on every point of `cloud` (params checked by the caller).
// `checked_finite`: the finite points of a cloud the caller has already passed through
// detail::checkSurfaceCloud; otherwise it is checked here.
SaliencyMap computeAtFullDensity(const Cloud& cloud, const SaliencyParams& params,
                                 std::optional<std::size_t> checked_finite = std::nullopt) {
  const auto t_start = Clock::now();
  SaliencyMap map;
  map.points = cloud.size();
  map.finite_points =
      checked_finite ? *checked_finite : detail::checkSurfaceCloud(cloud, "saliency");

  // One k-nearest table serves normals (k = 50), region growing (its first 30) and the
  // interconnection test.
  auto t = Clock::now();
  const int table_k = std::max({params.normals.radius > 0.0 ? 0 : params.normals.k,
                                params.regions.k, params.interconnection_k + 1});
  checkNeighbourCounts(params);
  const NeighbourTable table = nearestNeighbours(cloud, table_k, params.regions.k);
  map.timings.neighbours = msSince(t);

  t = Clock::now();
  map.normals = computeNormals(cloud, table, params.normals);
  map.timings.normals = msSince(t);

  map.regions = computeSmoothRegions(cloud, map.normals, table, params.regions);
  map.timings.regions = map.regions.grow_ms;
  map.timings.areas = map.regions.area_ms;

  map.supervoxels = supervoxelsOfLargeRegions(cloud, map, params);
  map.timings.voxels = map.supervoxels.voxels_ms;
  map.timings.fpfh = map.supervoxels.fpfh_ms;
  map.timings.supervoxels = map.supervoxels.clustering_ms;

  // Combined labelling, interconnections and the value map.
  t = Clock::now();
  map.labels = combinedLabels(map, cloud.size());
  map.salient = interconnections(cloud, table, map, params);
  fillValues(cloud, params, map);
  map.timings.saliency = msSince(t);
  map.computed_points = map.finite_points;
  map.timings.total = msSince(t_start);
  return map;
}

}  // namespace

SaliencyMap computeSaliency(const Cloud& cloud, const SaliencyParams& params) {
  const auto t_start = Clock::now();
  checkParams(params);
  if (!(params.thinning > 0.0)) return computeAtFullDensity(cloud, params);
  // The input's own faults, named as such, before it is thinned.
  const std::size_t finite = detail::checkSurfaceCloud(cloud, "saliency");
  auto t = Clock::now();
  const detail::Thinning thin = detail::thinToCubes(cloud, params.thinning);
  const double thinning_ms = msSince(t);
  SaliencyMap map;
  // A cloud that thins to fewer than 3 points (all of it in one or two cubes) stays whole.
  if (thin.reduced && thin.cloud.size() >= 3) {
    map = computeAtFullDensity(thin.cloud, params);
    t = Clock::now();
    map = carryBack(std::move(map), thin, cloud, params);
    map.timings.carry_back = msSince(t);
  } else {
    map = computeAtFullDensity(cloud, params, finite);
  }
  map.timings.thinning = thinning_ms;
  map.timings.total = msSince(t_start);
  return map;
}

}  // namespace palpate

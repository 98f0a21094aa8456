// Our VCCS (paper III-B, [20] Papon 2013) with the paper's feature and distance: voxels and their
// 26-adjacency from pcl::octree::OctreePointCloudAdjacency, seeds on an S_dist grid, flow-
// constrained growth through the adjacency graph by eq. 2, centres updated and refined, and every
// voxel labelled.

// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <pcl/octree/octree_pointcloud_adjacency.h>

#include "palpate/core/error.h"
#include "palpate/core/normals.h"
#include "palpate/core/supervoxels.h"
#include "parallel_failure.h"
#include "supervoxel_internal.h"
#include "voxel_key.h"

namespace palpate {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// The leaf keeps only a count and, once built, the voxel's index in our arrays.
using Container = pcl::octree::OctreePointCloudAdjacencyContainer<PointT, int>;
using AdjacencyOctree = pcl::octree::OctreePointCloudAdjacency<PointT, Container>;

void checkParams(const SupervoxelParams& p) {
  std::ostringstream os;
  if (!(p.voxel_resolution > 0.0 && p.voxel_resolution < 1.0)) {
    os << "supervoxels: voxel_resolution = " << p.voxel_resolution
       << " m must be in (0, 1); the paper uses 0.005";
  } else if (!(p.seed_resolution >= p.voxel_resolution && p.seed_resolution < 10.0)) {
    os << "supervoxels: seed_resolution = " << p.seed_resolution
       << " m must be at least voxel_resolution (" << p.voxel_resolution
       << "); the paper uses 0.01";
  } else if (!(p.color_weight >= 0 && p.spatial_weight >= 0 && p.fpfh_weight >= 0) ||
             p.color_weight + p.spatial_weight + p.fpfh_weight <= 0) {
    os << "supervoxels: the weights lambda, mu, eps (" << p.color_weight << ", " << p.spatial_weight
       << ", " << p.fpfh_weight << ") must be >= 0 and not all zero; the paper uses 0.2, 0.8, 0.8";
  } else if (!(p.color_normalization > 0.0)) {
    os << "supervoxels: color_normalization m = " << p.color_normalization << " must be > 0";
  } else if (!(p.fpfh_radius >= 0.0)) {
    os << "supervoxels: fpfh_radius = " << p.fpfh_radius << " m must be >= 0 (0 = 2 V_res)";
  } else if (!(p.search_factor > 0.0 && p.search_factor <= 10.0)) {
    os << "supervoxels: search_factor = " << p.search_factor << " must be in (0, 10]";
  } else if (p.refinement_passes < 0 || p.refinement_passes > 10) {
    os << "supervoxels: refinement_passes = " << p.refinement_passes << " must be in [0, 10]";
  } else if (p.min_voxels < 1) {
    os << "supervoxels: min_voxels = " << p.min_voxels << " must be at least 1";
  }
  if (!os.str().empty()) throw Error(os.str());
}

// Voxelizes one region; appends its voxels (neighbour indices local to the region for now).
std::vector<Voxel> voxelizeRegion(const Cloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                                  const std::vector<int>& region, int region_id, double res) {
  auto indices = std::make_shared<pcl::Indices>();
  indices->reserve(region.size());
  for (int i : region)
    if (normals[i].allFinite()) indices->push_back(i);
  std::vector<Voxel> voxels;
  if (indices->empty()) return voxels;
  AdjacencyOctree octree(res);
  octree.setInputCloud(Cloud::ConstPtr(&cloud, [](const Cloud*) {}), indices);
  octree.addPointsFromInputCloud();
  const int count = static_cast<int>(octree.size());
  voxels.resize(count);
  for (int v = 0; v < count; ++v) octree.at(v)->setData(v);
  for (int i : *indices) {
    Container* leaf = octree.getLeafContainerAtPoint(cloud[i]);
    PALPATE_CHECK(leaf != nullptr, "point " << i << " has no voxel");
    voxels[leaf->getData()].points.push_back(i);
  }
  for (int v = 0; v < count; ++v) {
    Voxel& vox = voxels[v];
    vox.region = region_id;
    const Container* leaf = octree.at(v);
    for (auto it = leaf->cbegin(); it != leaf->cend(); ++it)
      if (*it != leaf) vox.neighbours.push_back((*it)->getData());
    std::sort(vox.neighbours.begin(), vox.neighbours.end());
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rgb = Eigen::Vector3d::Zero(),
                    nsum = Eigen::Vector3d::Zero();
    for (int i : vox.points) {
      const PointT& p = cloud[i];
      xyz += p.getVector3fMap().cast<double>();
      rgb += Eigen::Vector3d(p.r, p.g, p.b);
      nsum += normals[i].cast<double>();
    }
    const double np = static_cast<double>(vox.points.size());
    vox.feature.xyz = (xyz / np).cast<float>();
    const Eigen::Vector3d c = (rgb / np).array().round().min(255.0).max(0.0);
    vox.feature.lab = rgbToLab(static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                               static_cast<std::uint8_t>(c.z()));
    vox.normal = nsum.norm() > 1e-9 ? nsum.normalized().cast<float>() : normals[vox.points.front()];
  }
  return voxels;
}

VoxelFeature meanFeature(const std::vector<Voxel>& voxels, const std::vector<int>& members,
                         int base) {
  VoxelFeature f;
  f.xyz.setZero();
  f.lab.setZero();
  f.fpfh.setZero();
  for (int v : members) {
    const VoxelFeature& g = voxels[base + v].feature;
    f.xyz += g.xyz;
    f.lab += g.lab;
    f.fpfh += g.fpfh;
  }
  const float inv = 1.0f / static_cast<float>(members.size());
  f.xyz *= inv;
  f.lab *= inv;
  f.fpfh *= inv;
  return f;
}

// One region's voxels [base, base + count) as the clustering sees them (local indices).
struct RegionVoxels {
  const std::vector<Voxel>& voxels;
  int base = 0, count = 0;
  const std::vector<int>& adj(int v) const { return voxels[base + v].neighbours; }
  const VoxelFeature& feat(int v) const { return voxels[base + v].feature; }
  VoxelFeature mean(const std::vector<int>& members) const {
    return meanFeature(voxels, members, base);
  }
};

// The clustering between its steps: each supervoxel's seed, centre and members, each voxel's
// owner (-1: none yet) and its distance in D to the owner's centre.
struct RegionClustering {
  std::vector<int> seeds;
  std::vector<VoxelFeature> centre;
  std::vector<std::vector<int>> members;
  std::vector<int> owner;
  std::vector<float> best;
};

// Seeds at least S_dist apart (a Poisson-disk sample of the voxel centroids). A fixed 3-D grid of
// S_dist cells, as PCL's, seeds a tilted surface about 40% more densely than an axis-aligned one
// (it crosses more cells); spacing the seeds on the surface keeps the count proportional to the
// area in any pose.
std::vector<int> spacedSeeds(const RegionVoxels& r, const SupervoxelParams& p) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  for (int v = 0; v < r.count; ++v) lo = lo.cwiseMin(r.feat(v).xyz);
  const float cell = static_cast<float>(p.seed_resolution);
  const float min_d2 = cell * cell;
  auto keyOf = [&](const Eigen::Vector3f& x, int dx, int dy, int dz) {
    const Eigen::Vector3f q = (x - lo) / cell;
    return detail::packVoxelKey(static_cast<std::int64_t>(q.x()) + dx + 1,
                                static_cast<std::int64_t>(q.y()) + dy + 1,
                                static_cast<std::int64_t>(q.z()) + dz + 1);
  };
  std::vector<std::pair<std::uint64_t, int>> scan(r.count);
  // Scan in a scrambled (but fixed) order: a grid-ordered scan packs seeds regularly at some
  // angles and loosely at others; random sequential packing has the same density in any pose.
  auto scramble = [](std::uint64_t x) {  // splitmix64 finalizer
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  for (int v = 0; v < r.count; ++v)
    scan[v] = {scramble(static_cast<std::uint64_t>(v) * 0x9E3779B97F4A7C15ULL + 1), v};
  std::sort(scan.begin(), scan.end());
  std::unordered_map<std::uint64_t, std::vector<int>> seed_cells;
  std::vector<int> seeds;
  for (const auto& entry : scan) {
    const int v = entry.second;
    bool free = true;
    const Eigen::Vector3f& x = r.feat(v).xyz;
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          const auto it = seed_cells.find(keyOf(x, dx, dy, dz));
          if (it == seed_cells.end()) continue;
          for (int s : it->second)
            if ((r.feat(s).xyz - x).squaredNorm() < min_d2) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    seeds.push_back(v);
    seed_cells[keyOf(x, 0, 0, 0)].push_back(v);
  }
  return seeds;
}

// Initial centres: the seed and its connected neighbours within 2 voxels (paper III-B).
std::vector<VoxelFeature> initialCentres(const RegionVoxels& r, const std::vector<int>& seeds) {
  std::vector<VoxelFeature> centre(seeds.size());
  std::vector<int> hood;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    hood.assign(1, seeds[s]);
    for (int g1 : r.adj(seeds[s])) {
      hood.push_back(g1 - r.base);
      for (int g2 : r.adj(g1 - r.base)) hood.push_back(g2 - r.base);
    }
    std::sort(hood.begin(), hood.end());
    hood.erase(std::unique(hood.begin(), hood.end()), hood.end());
    centre[s] = r.mean(hood);
  }
  return centre;
}

// Re-seed each supervoxel at its member nearest its centre in D (ties: lower index).
void reseedNearCentres(const RegionVoxels& r, const detail::DistanceWeights& w,
                       RegionClustering& c) {
  for (std::size_t s = 0; s < c.seeds.size(); ++s) {
    float bd = std::numeric_limits<float>::max();
    for (int v : c.members[s]) {
      const float d = detail::featureDistanceSq(r.feat(v), c.centre[s], w);
      if (d < bd) {
        bd = d;
        c.seeds[s] = v;
      }
    }
  }
}

// Constrained growth from the seeds: one adjacency ring per round for every supervoxel, `rings`
// rounds; a voxel goes to (or is taken by) the supervoxel whose centre is nearest in D.
void growFromSeeds(const RegionVoxels& r, const detail::DistanceWeights& w, int rings,
                   RegionClustering& c) {
  const int ns = static_cast<int>(c.seeds.size());
  std::fill(c.owner.begin(), c.owner.end(), -1);
  std::fill(c.best.begin(), c.best.end(), std::numeric_limits<float>::max());
  std::vector<std::vector<int>> frontier(ns);
  for (int s = 0; s < ns; ++s) {
    const int v = c.seeds[s];
    const float d = detail::featureDistanceSq(r.feat(v), c.centre[s], w);
    if (d < c.best[v]) {
      c.owner[v] = s;
      c.best[v] = d;
    }
    frontier[s].assign(1, v);
  }
  std::vector<int> next;
  for (int ring = 0; ring < rings; ++ring) {
    for (int s = 0; s < ns; ++s) {
      next.clear();
      for (int v : frontier[s]) {
        if (c.owner[v] != s) continue;
        for (int g : r.adj(v)) {
          const int u = g - r.base;
          if (c.owner[u] == s) continue;
          const float d = detail::featureDistanceSq(r.feat(u), c.centre[s], w);
          if (d < c.best[u]) {
            c.owner[u] = s;
            c.best[u] = d;
            next.push_back(u);
          }
        }
      }
      frontier[s].swap(next);
    }
  }
}

// Voxels out of reach: flood them into the nearest adjacent supervoxel, round by round.
void floodUnreached(const RegionVoxels& r, const detail::DistanceWeights& w, RegionClustering& c) {
  for (bool changed = true; changed;) {
    std::vector<std::pair<int, int>> assign;
    for (int v = 0; v < r.count; ++v) {
      if (c.owner[v] >= 0) continue;
      int bs = -1;
      float bd = std::numeric_limits<float>::max();
      for (int g : r.adj(v)) {
        const int s = c.owner[g - r.base];
        if (s < 0) continue;
        const float d = detail::featureDistanceSq(r.feat(v), c.centre[s], w);
        if (d < bd || (d == bd && s < bs)) {
          bd = d;
          bs = s;
        }
      }
      if (bs >= 0) assign.emplace_back(v, bs);
    }
    for (const auto& [v, s] : assign) c.owner[v] = s;
    changed = !assign.empty();
  }
}

// Components without any seed (cut off from the grid's seeds) become their own supervoxels.
void seedLoneComponents(const RegionVoxels& r, RegionClustering& c) {
  for (int v = 0; v < r.count; ++v) {
    if (c.owner[v] >= 0) continue;
    const int s = static_cast<int>(c.seeds.size());
    c.seeds.push_back(v);
    c.owner[v] = s;
    std::vector<int> comp{v};
    for (std::size_t q = 0; q < comp.size(); ++q)
      for (int g : r.adj(comp[q]))
        if (c.owner[g - r.base] < 0) {
          c.owner[g - r.base] = s;
          comp.push_back(g - r.base);
        }
    std::sort(comp.begin(), comp.end());
    c.centre.push_back(r.mean(comp));
  }
}

// Members; drop supervoxels that lost everything; update centres to their mean feature.
void regroup(const RegionVoxels& r, RegionClustering& c) {
  std::vector<std::vector<int>> grouped(c.seeds.size());
  for (int v = 0; v < r.count; ++v) grouped[c.owner[v]].push_back(v);
  c.members.clear();
  std::vector<int> kept_seeds;
  std::vector<VoxelFeature> kept_centres;
  for (std::size_t s = 0; s < grouped.size(); ++s) {
    if (grouped[s].empty()) continue;
    kept_seeds.push_back(c.seeds[s]);
    kept_centres.push_back(r.mean(grouped[s]));
    c.members.push_back(std::move(grouped[s]));
  }
  c.seeds.swap(kept_seeds);
  c.centre.swap(kept_centres);
}

// Tiny supervoxels (under min_voxels) join their adjacent supervoxel nearest in D (smallest
// first); an isolated one stays.
void mergeTiny(const RegionVoxels& r, const SupervoxelParams& p, const detail::DistanceWeights& w,
               RegionClustering& c) {
  const int ns = static_cast<int>(c.members.size());
  for (int s = 0; s < ns; ++s)
    for (int v : c.members[s]) c.owner[v] = s;
  std::vector<int> order(ns);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return c.members[a].size() < c.members[b].size(); });
  for (int s : order) {
    const std::size_t size = c.members[s].size();
    if (size == 0 || static_cast<int>(size) >= p.min_voxels) continue;
    int bt = -1;
    float bd = std::numeric_limits<float>::max();
    for (int v : c.members[s])
      for (int g : r.adj(v)) {
        const int t = c.owner[g - r.base];
        if (t == s) continue;
        const float d = detail::featureDistanceSq(c.centre[s], c.centre[t], w);
        if (d < bd || (d == bd && t < bt)) {
          bd = d;
          bt = t;
        }
      }
    if (bt < 0) continue;  // an isolated component: nothing to join
    for (int v : c.members[s]) c.owner[v] = bt;
    std::vector<int>& into = c.members[bt];
    into.insert(into.end(), c.members[s].begin(), c.members[s].end());
    std::sort(into.begin(), into.end());
    c.members[s].clear();
    c.centre[bt] = r.mean(into);
  }
}

// Flow-constrained clustering of one region's voxels [base, base + count). Returns the members
// (local indices, ascending) of each supervoxel, in seed order.
std::vector<std::vector<int>> clusterRegion(const std::vector<Voxel>& voxels, int base, int count,
                                            const SupervoxelParams& p,
                                            const detail::DistanceWeights& w) {
  const RegionVoxels r{voxels, base, count};
  RegionClustering c;
  c.seeds = spacedSeeds(r, p);
  c.centre = initialCentres(r, c.seeds);
  c.owner.assign(count, -1);
  c.best.resize(count);
  const int rings = std::max(
      1, static_cast<int>(std::lround(p.search_factor * p.seed_resolution / p.voxel_resolution)));
  for (int pass = 0; pass <= p.refinement_passes; ++pass) {
    if (pass > 0) reseedNearCentres(r, w, c);
    growFromSeeds(r, w, rings, c);
    floodUnreached(r, w, c);
    seedLoneComponents(r, c);
    regroup(r, c);
  }
  mergeTiny(r, p, w, c);
  std::vector<std::vector<int>> out;
  for (auto& m : c.members)
    if (!m.empty()) out.push_back(std::move(m));
  return out;
}

void checkInputs(std::size_t n, const std::vector<Eigen::Vector3f>& normals,
                 const std::vector<std::vector<int>>& regions) {
  if (normals.size() != n) {
    throw Error("supervoxels: " + std::to_string(normals.size()) + " normals for " +
                std::to_string(n) + " points; pass one normal per point");
  }
  for (const auto& r : regions)
    for (int i : r)
      if (i < 0 || static_cast<std::size_t>(i) >= n) {
        throw Error("supervoxels: region index " + std::to_string(i) + " is outside the " +
                    std::to_string(n) + "-point cloud");
      }
}

// 1. Voxels and adjacency, one octree per region (regions in parallel), into out.voxels with
// global neighbour indices and out.point_voxel. Returns each region's first voxel (and the
// total last).
std::vector<int> voxelize(const Cloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                          const std::vector<std::vector<int>>& regions,
                          const SupervoxelParams& params, Supervoxels& out) {
  const int nr = static_cast<int>(regions.size());
  std::vector<std::vector<Voxel>> per_region(nr);
  detail::ParallelFailure failure;  // docs/architecture.md, "Exceptions and OpenMP regions"
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < nr; ++r)
    failure.run([&] {
      per_region[r] = voxelizeRegion(cloud, normals, regions[r], r, params.voxel_resolution);
    });
  failure.rethrow();
  std::vector<int> base(nr + 1, 0);
  for (int r = 0; r < nr; ++r) base[r + 1] = base[r] + static_cast<int>(per_region[r].size());
  out.voxels.reserve(base[nr]);
  for (int r = 0; r < nr; ++r) {
    for (Voxel& v : per_region[r]) {
      for (int& g : v.neighbours) g += base[r];
      out.voxels.push_back(std::move(v));
    }
  }
  const int nv = static_cast<int>(out.voxels.size());
  for (int v = 0; v < nv; ++v)
    for (int i : out.voxels[v].points) out.point_voxel[i] = v;
  return base;
}

// 2. FPFH on voxel centroids over the connected neighbours within 2 voxels, inside the radius.
void voxelFpfh(const SupervoxelParams& params, std::vector<Voxel>& voxels) {
  const int nv = static_cast<int>(voxels.size());
  const float radius = static_cast<float>(params.fpfh_radius > 0.0 ? params.fpfh_radius
                                                                   : 2.0 * params.voxel_resolution);
  const float r2 = radius * radius;
  std::vector<Eigen::Vector3f> centroids(nv), vnormals(nv);
  for (int v = 0; v < nv; ++v) {
    centroids[v] = voxels[v].feature.xyz;
    vnormals[v] = voxels[v].normal;
  }
  std::vector<std::vector<int>> hood(nv);
  detail::ParallelFailure failure;
#pragma omp parallel
  {
    // Stamps instead of sort + unique: 2-hop lists hold ~300 entries with repeats.
    std::vector<int> stamp;
    failure.run([&] { stamp.assign(nv, -1); });
#pragma omp for schedule(static)
    for (int v = 0; v < nv; ++v)
      failure.run([&] {
        if (static_cast<int>(stamp.size()) != nv) return;  // its allocation failed: rethrown below
        std::vector<int>& h = hood[v];
        stamp[v] = v;
        auto visit = [&](int u) {
          if (stamp[u] == v) return;
          stamp[u] = v;
          if ((centroids[u] - centroids[v]).squaredNorm() <= r2) h.push_back(u);
        };
        for (int g1 : voxels[v].neighbours) {
          visit(g1);
          for (int g2 : voxels[g1].neighbours) visit(g2);
        }
        std::sort(h.begin(), h.end());
      });
  }
  failure.rethrow();
  const std::vector<Fpfh> fpfh = computeFpfh(centroids, vnormals, hood);
  for (int v = 0; v < nv; ++v) voxels[v].feature.fpfh = fpfh[v];
}

// 3. Clustering, regions in parallel, into out.supervoxels (their voxels only); labels numbered
// by region, then seed order.
void clusterRegions(const std::vector<int>& base, const SupervoxelParams& params,
                    Supervoxels& out) {
  const int nr = static_cast<int>(base.size()) - 1;
  const detail::DistanceWeights w = detail::distanceWeights(params);
  std::vector<std::vector<std::vector<int>>> clusters(nr);
  detail::ParallelFailure failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < nr; ++r)
    failure.run([&] {
      if (base[r + 1] > base[r])
        clusters[r] = clusterRegion(out.voxels, base[r], base[r + 1] - base[r], params, w);
    });
  failure.rethrow();
  for (int r = 0; r < nr; ++r) {
    for (auto& m : clusters[r]) {
      Supervoxel sv;
      sv.label = static_cast<int>(out.supervoxels.size());
      sv.region = r;
      for (int v : m) sv.voxels.push_back(v + base[r]);
      out.supervoxels.push_back(std::move(sv));
    }
  }
  for (const Supervoxel& sv : out.supervoxels)
    for (int v : sv.voxels) out.voxels[v].supervoxel = sv.label;
}

// A supervoxel's points, adjacent supervoxels, centroid, normal (PCA, away from the object's
// centroid) and mean feature, from its voxels.
void describeSupervoxel(const Cloud& cloud, const std::vector<Voxel>& voxels,
                        const Eigen::Vector3d& object_centroid, Supervoxel& sv) {
  for (int v : sv.voxels) {
    const Voxel& vox = voxels[v];
    sv.points.insert(sv.points.end(), vox.points.begin(), vox.points.end());
    for (int g : vox.neighbours)
      if (voxels[g].supervoxel != sv.label) sv.adjacent.push_back(voxels[g].supervoxel);
  }
  std::sort(sv.points.begin(), sv.points.end());
  std::sort(sv.adjacent.begin(), sv.adjacent.end());
  sv.adjacent.erase(std::unique(sv.adjacent.begin(), sv.adjacent.end()), sv.adjacent.end());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : sv.points) c += cloud[i].getVector3fMap().cast<double>();
  sv.centroid = c / static_cast<double>(sv.points.size());
  sv.normal = pcaNormal(cloud, sv.points, object_centroid);
  if (!sv.normal.allFinite()) {
    // A supervoxel too thin for PCA (one row of points): use its voxels' mean normal.
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    for (int v : sv.voxels) nsum += voxels[v].normal.cast<double>();
    sv.normal = nsum.normalized();
    if (sv.normal.dot(sv.centroid - object_centroid) < 0) sv.normal = -sv.normal;
  }
  sv.feature = meanFeature(voxels, sv.voxels, 0);
}

}  // namespace

Supervoxels computeSupervoxels(const Cloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                               const std::vector<std::vector<int>>& regions,
                               const Eigen::Vector3d& object_centroid,
                               const SupervoxelParams& params) {
  checkParams(params);
  const std::size_t n = cloud.size();
  checkInputs(n, normals, regions);
  Supervoxels out;
  out.point_voxel.assign(n, -1);
  out.point_supervoxel.assign(n, -1);

  auto t0 = Clock::now();
  const std::vector<int> base = voxelize(cloud, normals, regions, params, out);
  out.voxels_ms = msSince(t0);

  t0 = Clock::now();
  voxelFpfh(params, out.voxels);
  out.fpfh_ms = msSince(t0);

  t0 = Clock::now();
  clusterRegions(base, params, out);
  const int nsv = static_cast<int>(out.supervoxels.size());
  detail::ParallelFailure failure;
#pragma omp parallel for schedule(dynamic, 16)
  for (int s = 0; s < nsv; ++s)
    failure.run(
        [&] { describeSupervoxel(cloud, out.voxels, object_centroid, out.supervoxels[s]); });
  failure.rethrow();
  for (const Supervoxel& sv : out.supervoxels)
    for (int i : sv.points) out.point_supervoxel[i] = sv.label;
  out.clustering_ms = msSince(t0);
  return out;
}

}  // namespace palpate

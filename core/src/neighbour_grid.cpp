#include "neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "palpate/core/error.h"
#include "voxel_key.h"

namespace palpate::detail {
namespace {

constexpr std::int64_t kMaxCells = std::int64_t{1} << 22;  // 4M cells: 16 MB of offsets

// (squared distance, index) packed so that integer order is lexicographic order: the bits of a
// non-negative float sort like the float.
std::uint64_t pack(float d2, int index) {
  std::uint32_t bits;
  std::memcpy(&bits, &d2, sizeof bits);
  return (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint32_t>(index);
}
float distOf(std::uint64_t key) {
  const auto bits = static_cast<std::uint32_t>(key >> 32);
  float d2;
  std::memcpy(&d2, &bits, sizeof d2);
  return d2;
}

}  // namespace

NeighbourGrid::NeighbourGrid(const Cloud& cloud, const std::vector<int>& indices,
                             double target_occupancy, double min_cell)
    : cloud_(cloud) {
  PALPATE_CHECK(!indices.empty(), "NeighbourGrid over no point");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (int i : indices) {
    const Eigen::Vector3d p = cloud[i].getVector3fMap().cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-6);
  lo_ = lo;
  // Tune the cell so occupied cells hold about target_occupancy points. Start from the volume
  // guess, then correct as for a surface (occupancy ~ cell^2), twice.
  const double n = static_cast<double>(indices.size());
  double cell = std::cbrt(extent.prod() * target_occupancy / n);
  cell = std::max(cell, extent.maxCoeff() / 4096.0);
  std::vector<std::uint64_t> keys(indices.size());
  for (int iter = 0; iter < 3; ++iter) {
    for (std::size_t j = 0; j < indices.size(); ++j) {
      const Eigen::Vector3d q = (cloud[indices[j]].getVector3fMap().cast<double>() - lo) / cell;
      keys[j] = detail::packVoxelKey(static_cast<std::int64_t>(q.x()),
                                     static_cast<std::int64_t>(q.y()),
                                     static_cast<std::int64_t>(q.z()));
    }
    std::sort(keys.begin(), keys.end());
    const double occupied =
        static_cast<double>(std::unique(keys.begin(), keys.end()) - keys.begin());
    const double occ = n / occupied;
    const double factor = std::sqrt(target_occupancy / occ);
    if (std::abs(factor - 1.0) < 0.15) break;
    cell *= std::clamp(factor, 0.25, 4.0);
  }
  cell = std::max(cell, min_cell);
  // Keep the dense cell table bounded.
  for (;;) {
    std::int64_t cells = 1;
    for (int a = 0; a < 3; ++a) cells *= static_cast<std::int64_t>(extent[a] / cell) + 1;
    if (cells <= kMaxCells) break;
    cell *= 1.25;
  }
  cell_ = cell;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<std::int64_t>(extent[a] / cell_) + 1;
  build(indices);
}

NeighbourGrid::NeighbourGrid(const Cloud& cloud, const std::vector<int>& indices,
                             const NeighbourGrid& like)
    : cloud_(cloud), cell_(like.cell_), lo_(like.lo_) {
  for (int a = 0; a < 3; ++a) dims_[a] = like.dims_[a];
  build(indices);
}

std::int64_t NeighbourGrid::cellOf(float v, int axis) const {
  const auto c = static_cast<std::int64_t>(std::floor((v - lo_[axis]) / cell_));
  return std::clamp<std::int64_t>(c, 0, dims_[axis] - 1);
}

void NeighbourGrid::build(const std::vector<int>& indices) {
  const std::size_t cells = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  std::vector<std::uint32_t> cell_of(indices.size());
  start_.assign(cells + 1, 0);
  for (std::size_t j = 0; j < indices.size(); ++j) {
    const PointT& p = cloud_[indices[j]];
    const std::size_t c = flat(cellOf(p.x, 0), cellOf(p.y, 1), cellOf(p.z, 2));
    cell_of[j] = static_cast<std::uint32_t>(c);
    ++start_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  pts_.resize(indices.size());
  ids_.resize(indices.size());
  // Stable within a cell (input order), so results never depend on threads.
  for (std::size_t j = 0; j < indices.size(); ++j) {
    const std::uint32_t at = fill[cell_of[j]]++;
    pts_[at] = cloud_[indices[j]].getVector3fMap();
    ids_[at] = indices[j];
  }
}

void NeighbourGrid::knn(const Eigen::Vector3f& p, int k, int split, std::vector<int>& out_idx,
                        std::vector<float>& out_d2, Scratch& scratch) const {
  const std::int64_t c[3] = {cellOf(p.x(), 0), cellOf(p.y(), 1), cellOf(p.z(), 2)};
  const int want = std::min<int>(k, static_cast<int>(ids_.size()));
  auto& cand = scratch.candidates;
  std::int64_t ring = std::max<std::int64_t>(1, scratch.ring_hint);
  for (bool first = true;; ++ring, first = false) {
    cand.clear();
    std::int64_t lo[3], hi[3];
    bool whole = true;
    float clearance = std::numeric_limits<float>::max();
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<std::int64_t>(0, c[a] - ring);
      hi[a] = std::min<std::int64_t>(dims_[a] - 1, c[a] + ring);
      // Distance from p to the block's faces; a face on the grid border has nothing beyond it.
      if (lo[a] > 0) {
        clearance = std::min(clearance, static_cast<float>(p[a] - (lo_[a] + lo[a] * cell_)));
        whole = false;
      }
      if (hi[a] < dims_[a] - 1) {
        clearance = std::min(clearance, static_cast<float>(lo_[a] + (hi[a] + 1) * cell_ - p[a]));
        whole = false;
      }
    }
    // Only points inside the clearance sphere are certain to be among the k nearest once there
    // are k of them; the block's corners need not be ranked.
    const float clear2 = whole ? std::numeric_limits<float>::max() : clearance * clearance;
    const float inner = clearance - static_cast<float>(cell_);  // clearance one ring smaller
    const float inner2 = inner > 0.f ? inner * inner : -1.f;
    int inside_inner = 0;
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        // A row of cells along x is one contiguous run of points.
        const std::size_t row = flat(0, y, z);
        const std::uint32_t b = start_[row + lo[0]], e = start_[row + hi[0] + 1];
        for (std::uint32_t j = b; j < e; ++j) {
          const float d2 = (pts_[j] - p).squaredNorm();
          if (d2 <= clear2) cand.push_back(pack(d2, ids_[j]));
          inside_inner += d2 <= inner2;
        }
      }
    if (static_cast<int>(cand.size()) >= want || whole) {
      // Learn the ring for the next (nearby) query; results are exact whatever the hint.
      if (!first) {
        scratch.ring_hint = ring;
      } else if (ring > 1 && inside_inner >= want && !whole) {
        scratch.ring_hint = ring - 1;
      }
      break;
    }
  }
  const int m = std::min<int>(want, static_cast<int>(cand.size()));
  // Selection, not sorting: sorting 50 entries per query cost more than the whole search.
  if (static_cast<int>(cand.size()) > m)
    std::nth_element(cand.begin(), cand.begin() + m, cand.end());
  if (split <= 0 || split >= m) {
    if (split <= 0) std::sort(cand.begin(), cand.begin() + m);
  } else {
    std::nth_element(cand.begin(), cand.begin() + split, cand.begin() + m);
  }
  out_idx.resize(m);
  out_d2.resize(m);
  for (int j = 0; j < m; ++j) {
    out_d2[j] = distOf(cand[j]);
    out_idx[j] = static_cast<int>(static_cast<std::uint32_t>(cand[j]));
  }
}

float NeighbourGrid::nearestSq(const Eigen::Vector3f& p, float max_dist) const {
  const std::int64_t c[3] = {cellOf(p.x(), 0), cellOf(p.y(), 1), cellOf(p.z(), 2)};
  float best = std::numeric_limits<float>::infinity();
  const float max2 = max_dist * max_dist;
  const std::int64_t rings = static_cast<std::int64_t>(std::ceil(max_dist / cell_)) + 1;
  for (std::int64_t ring = 0; ring <= rings; ++ring) {
    // Visit only the shell at Chebyshev distance `ring` from the centre cell.
    for (std::int64_t z = c[2] - ring; z <= c[2] + ring; ++z) {
      if (z < 0 || z >= dims_[2]) continue;
      for (std::int64_t y = c[1] - ring; y <= c[1] + ring; ++y) {
        if (y < 0 || y >= dims_[1]) continue;
        const bool inner = std::abs(z - c[2]) < ring && std::abs(y - c[1]) < ring;
        for (std::int64_t x = c[0] - ring; x <= c[0] + ring; x += (inner ? 2 * ring : 1)) {
          if (x < 0 || x >= dims_[0]) {
            if (inner && ring == 0) break;
            continue;
          }
          const std::size_t f = flat(x, y, z);
          for (std::uint32_t j = start_[f]; j < start_[f + 1]; ++j)
            best = std::min(best, (pts_[j] - p).squaredNorm());
          if (ring == 0) break;
        }
      }
    }
    // Any point in a farther shell is at least ring * cell away.
    const float reach = static_cast<float>(ring * cell_);
    if (best <= reach * reach || reach * reach > max2) break;
  }
  return best <= max2 ? best : std::numeric_limits<float>::infinity();
}

}  // namespace palpate::detail

#pragma once

// The one voxel key of core's grids (supervoxel seeding, the pool's point grid and voxel filter,
// the neighbour grid, the scene's clustering).

#include <cstdint>

namespace palpate::detail {

constexpr int kVoxelKeyBits = 21;
constexpr std::int64_t kVoxelKeyCells = std::int64_t{1} << kVoxelKeyBits;  // per axis

// Packs three voxel indices, each in [0, kVoxelKeyCells), into one key with x in the high bits,
// so that sorting keys sorts voxels by x, then y, then z. Callers offset signed indices into the
// range; bits outside it are dropped.
inline std::uint64_t packVoxelKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::uint64_t kMask = static_cast<std::uint64_t>(kVoxelKeyCells - 1);
  return ((static_cast<std::uint64_t>(x) & kMask) << (2 * kVoxelKeyBits)) |
         ((static_cast<std::uint64_t>(y) & kMask) << kVoxelKeyBits) |
         (static_cast<std::uint64_t>(z) & kMask);
}

}  // namespace palpate::detail

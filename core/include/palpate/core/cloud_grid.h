#pragma once

// Where each point of an object cloud sat in the organized capture it was cut from: the row and
// column of the camera's depth grid. The view draws such an object as a triangle surface over the
// grid (docs/architecture.md "The object's depth grid"); a cloud without a grid is drawn as
// splats.

#include <cstdint>
#include <string>
#include <vector>

#include "palpate/core/types.h"

namespace palpate {

struct CloudGrid {
  std::vector<std::int32_t> row;  // per point of the cloud; empty = no grid (unorganized)
  std::vector<std::int32_t> col;

  bool empty() const { return row.empty(); }
  std::size_t size() const { return row.size(); }
};

// The grid cells of the points `indices` of an organized cloud (height > 1): index i is row
// i / width, column i % width. Empty when `organized` is not organized. Throws palpate::Error for
// an index outside the cloud.
CloudGrid gridCells(const Cloud& organized, const std::vector<int>& indices);

// Throws palpate::Error (naming `what` and the remedy) when a non-empty grid does not have one
// cell per point of `cloud`, or a cell is negative.
void validateGrid(const Cloud& cloud, const CloudGrid& grid, const std::string& what);

}  // namespace palpate

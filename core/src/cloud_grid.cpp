#include "palpate/core/cloud_grid.h"

#include "palpate/core/error.h"

namespace palpate {

CloudGrid gridCells(const Cloud& organized, const std::vector<int>& indices) {
  CloudGrid grid;
  if (organized.height <= 1 || organized.width == 0) return grid;
  grid.row.reserve(indices.size());
  grid.col.reserve(indices.size());
  const auto width = static_cast<std::int64_t>(organized.width);
  for (int i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= organized.size()) {
      throw Error("grid cells: point index " + std::to_string(i) + " is outside the " +
                  std::to_string(organized.size()) + "-point capture");
    }
    grid.row.push_back(static_cast<std::int32_t>(i / width));
    grid.col.push_back(static_cast<std::int32_t>(i % width));
  }
  return grid;
}

void validateGrid(const Cloud& cloud, const CloudGrid& grid, const std::string& what) {
  if (grid.empty() && grid.col.empty()) return;
  if (grid.row.size() != cloud.size() || grid.col.size() != cloud.size()) {
    throw Error(what + ": the depth grid has " + std::to_string(grid.row.size()) + " rows and " +
                std::to_string(grid.col.size()) + " columns for " + std::to_string(cloud.size()) +
                " points; give one grid cell per point (or none)");
  }
  for (std::size_t i = 0; i < grid.row.size(); ++i) {
    if (grid.row[i] < 0 || grid.col[i] < 0) {
      throw Error(what + ": point " + std::to_string(i) +
                  " has a negative grid cell; the grid_row / grid_col fields are damaged");
    }
  }
}

}  // namespace palpate

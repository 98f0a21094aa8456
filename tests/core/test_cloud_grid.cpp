// The object's depth grid (core/cloud_grid.h): cells of an organized capture's indices, and their
// round trip through saveCloud / loadCloud (the study store keeps captures this way).

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "temp_dir.h"

namespace palpate {
namespace {

std::string tempPath(const std::string& name) {
  static const testing::TempDir dir("palpate-cloud-grid");
  return dir / name;
}

Cloud organized(std::uint32_t w, std::uint32_t h) {
  Cloud c(w, h);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i].x = 0.001f * static_cast<float>(i % w);
    c[i].y = 0.001f * static_cast<float>(i / w);
    c[i].z = 0.5f;
    c[i].r = c[i].g = c[i].b = 100;
  }
  return c;
}

TEST(CloudGrid, CellsOfAnOrganizedCloudsIndicesAreRowAndColumn) {
  const Cloud c = organized(7, 5);
  const CloudGrid g = gridCells(c, {0, 6, 7, 34});
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g.row, (std::vector<std::int32_t>{0, 0, 1, 4}));
  EXPECT_EQ(g.col, (std::vector<std::int32_t>{0, 6, 0, 6}));
  Cloud flat = c;
  flat.width = static_cast<std::uint32_t>(flat.size());
  flat.height = 1;
  EXPECT_TRUE(gridCells(flat, {0, 1}).empty());  // not organized: no grid
  EXPECT_THROW(gridCells(c, {35}), Error);
}

TEST(CloudGrid, SurvivesSaveAndLoadAsTwoPcdFields) {
  const Cloud c = organized(6, 4);
  Cloud object;
  std::vector<int> picked = {3, 4, 9, 10, 22};
  for (int i : picked) object.push_back(c[static_cast<std::size_t>(i)]);
  const CloudGrid grid = gridCells(c, picked);
  const std::string path = tempPath("object_with_grid.pcd");
  saveCloud(path, object, grid);
  const LoadedCloud loaded = loadCloud(path);
  ASSERT_EQ(loaded.cloud->size(), object.size());
  EXPECT_EQ(loaded.grid.row, grid.row);
  EXPECT_EQ(loaded.grid.col, grid.col);
  EXPECT_FLOAT_EQ((*loaded.cloud)[2].x, object[2].x);
  EXPECT_EQ((*loaded.cloud)[2].r, 100);
  // Without a grid the file has none.
  saveCloud(tempPath("object.pcd"), object);
  EXPECT_TRUE(loadCloud(tempPath("object.pcd")).grid.empty());
}

TEST(CloudGrid, AMismatchedGridOrAPlyWithAGridIsRefused) {
  const Cloud c = organized(6, 4);
  CloudGrid grid = gridCells(c, {0, 1, 2});
  Cloud three;
  for (int i = 0; i < 3; ++i) three.push_back(c[static_cast<std::size_t>(i)]);
  EXPECT_THROW(saveCloud(tempPath("grid.ply"), three, grid), Error);
  grid.row.pop_back();
  EXPECT_THROW(saveCloud(tempPath("bad.pcd"), three, grid), Error);
  CloudGrid negative = gridCells(c, {0, 1, 2});
  negative.col[1] = -1;
  EXPECT_THROW(validateGrid(three, negative, "test"), Error);
}

}  // namespace
}  // namespace palpate

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <string>

#include <Eigen/Eigenvalues>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/smooth_regions.h"
#include "saliency_shapes.h"

namespace palpate {
namespace {

// The region each part (face) of a shape mostly went to; fails when a part is split or merged.
std::map<int, int> partToRegion(const SmoothRegions& r, const std::vector<int>& part_of,
                                int parts) {
  std::map<int, int> out;
  for (int part = 0; part < parts; ++part) {
    std::map<int, int> votes;
    int total = 0;
    for (std::size_t i = 0; i < part_of.size(); ++i)
      if (part_of[i] == part && r.labels[i] >= 0) {
        ++votes[r.labels[i]];
        ++total;
      }
    int best = -1, count = 0;
    for (const auto& [label, n] : votes)
      if (n > count) {
        best = label;
        count = n;
      }
    // Strips along the edges (about 3 mm wide at 1 mm spacing) may form small regions of
    // their own or stay edge points; the rest of the face is one region.
    EXPECT_GE(count, 0.75 * total) << "part " << part << " is split between regions";
    out[part] = best;
  }
  return out;
}

TEST(SmoothRegions, BoxGivesSixLargeRegionsOnePerFace) {
  std::vector<int> face_of;
  const Cloud box = test::shapeBox({0.10, 0.08, 0.06}, 0.001, &face_of);
  const SmoothRegions r = computeSmoothRegions(box);
  EXPECT_EQ(r.large(), 6u);
  const auto face_region = partToRegion(r, face_of, 6);
  std::set<int> distinct;
  for (const auto& [face, region] : face_region) {
    distinct.insert(region);
    EXPECT_TRUE(r.regions[region].large);
  }
  EXPECT_EQ(distinct.size(), 6u) << "two faces share a region";
  // The other (small) regions are strips along the edges, where k = 50 normals bend.
  for (const auto& reg : r.regions) {
    if (reg.large) continue;
    for (int i : reg.indices)
      EXPECT_LT(test::distanceToBoxEdge(box[i].getVector3fMap().cast<double>(), {0.10, 0.08, 0.06}),
                0.006);
  }
  // Only a narrow band along the edges is left out of the faces.
  EXPECT_LT(r.edge_points, box.size() / 10);
}

TEST(SmoothRegions, CylinderWithCapsGivesSideAndCapsWithTheirAreas) {
  const double radius = 0.05, height = 0.12;
  std::vector<int> part_of;
  std::mt19937_64 rng(5);
  const Cloud cyl = test::transformed(test::shapeCylinder(radius, height, 0.001, true, &part_of),
                                      test::randomPose(rng));
  const SmoothRegions r = computeSmoothRegions(cyl);
  EXPECT_EQ(r.large(), 3u);  // plus thin strips along the two rims
  const auto part_region = partToRegion(r, part_of, 3);
  const double side = 2 * M_PI * radius * height, cap = M_PI * radius * radius;
  EXPECT_NEAR(r.regions[part_region.at(0)].area, side, 0.1 * side);
  EXPECT_NEAR(r.regions[part_region.at(1)].area, cap, 0.1 * cap);
  EXPECT_NEAR(r.regions[part_region.at(2)].area, cap, 0.1 * cap);
  for (const auto& [part, region] : part_region) EXPECT_TRUE(r.regions[region].large);
}

TEST(SmoothRegions, SphereIsOneRegionWithItsArea) {
  const double radius = 0.05;
  const Cloud sphere = test::shapeSphere(radius, 40000);
  const SmoothRegions r = computeSmoothRegions(sphere);
  ASSERT_EQ(r.regions.size(), 1u);
  const double area = 4 * M_PI * radius * radius;
  EXPECT_NEAR(r.regions[0].area, area, 0.1 * area);
  EXPECT_EQ(r.edge_points, 0u);
}

TEST(SmoothRegions, AreaEstimatorIsWithinTenPercentInAnyPose) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose pose = test::randomPose(rng);
    const Cloud plane = test::transformed(test::shapePlane(0.10, 0.05, 0.0008), pose);
    std::vector<Eigen::Vector3f> normals;
    std::vector<int> all;
    for (std::size_t i = 0; i < plane.size(); ++i) {
      normals.push_back(plane[i].getNormalVector3fMap());
      all.push_back(static_cast<int>(i));
    }
    EXPECT_NEAR(estimateSurfaceArea(plane, all, normals, 0.002), 0.005, 0.0005) << trial;
    const Cloud side = test::transformed(test::shapeCylinder(0.03, 0.08, 0.0008, false), pose);
    normals.clear();
    all.clear();
    for (std::size_t i = 0; i < side.size(); ++i) {
      normals.push_back(side[i].getNormalVector3fMap());
      all.push_back(static_cast<int>(i));
    }
    const double truth = 2 * M_PI * 0.03 * 0.08;
    EXPECT_NEAR(estimateSurfaceArea(side, all, normals, 0.002), truth, 0.1 * truth) << trial;
  }
}

TEST(SmoothRegions, SmallFacesAreSmallAgainstThePatchArea) {
  // A 3 cm cube: every face (9 cm^2) is smaller than the 55 x 30 mm pad (16.5 cm^2).
  const Cloud cube = test::shapeBox({0.03, 0.03, 0.03}, 0.0007);
  const SmoothRegions r = computeSmoothRegions(cube);
  ASSERT_EQ(r.regions.size(), 6u);
  EXPECT_EQ(r.large(), 0u);
  EXPECT_EQ(r.small(), 6u);
  RegionParams tiny_patch;
  tiny_patch.patch_area = 1e-4;
  EXPECT_EQ(computeSmoothRegions(cube, tiny_patch).large(), 6u);
}

TEST(SmoothRegions, MinPointsTurnsFragmentsIntoEdgePoints) {
  const Cloud box = test::shapeBox({0.10, 0.08, 0.06}, 0.001);
  RegionParams strict;
  strict.min_points = 1000000;
  const SmoothRegions r = computeSmoothRegions(box, strict);
  EXPECT_TRUE(r.regions.empty());
  EXPECT_EQ(r.edge_points, box.size());
  for (int l : r.labels) EXPECT_EQ(l, -1);
}

TEST(SmoothRegions, MilkCartonLargestRegionsAreItsVisibleFaces) {
  const LoadedCloud milk = loadCloud(std::string(PALPATE_TEST_DATA) + "/milk_color.pcd");
  const NeighbourTable table = nearestNeighbours(*milk.cloud, 50, 30);
  const Normals normals = computeNormals(*milk.cloud, table, NormalParams{});
  const SmoothRegions r = computeSmoothRegions(*milk.cloud, normals, table);
  int big = 0;
  std::vector<Eigen::Vector3d> face_normals;
  for (const auto& reg : r.regions)
    if (reg.indices.size() > 1000) {
      ++big;
      EXPECT_TRUE(reg.large);
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int i : reg.indices) n += normals.normal[i].cast<double>();
      face_normals.push_back(n.normalized());
    }
  // Distinct faces of a box: their mean normals are far apart (nominally 90 degrees).
  for (std::size_t a = 0; a < face_normals.size(); ++a)
    for (std::size_t b = a + 1; b < face_normals.size(); ++b)
      EXPECT_LT(std::abs(face_normals[a].dot(face_normals[b])), std::cos(M_PI / 4));
  EXPECT_GE(big, 2);
  EXPECT_LE(big, 4);
  // Measured (docs/method.md): 7 regions of >= 50 points, the faces 7,552 and 3,359 points.
  EXPECT_EQ(r.regions.size(), 7u);
  EXPECT_EQ(r.regions[0].indices.size(), 7552u);
  EXPECT_EQ(r.regions[1].indices.size(), 3359u);
}

TEST(SmoothRegions, MismatchedInputsAndBadParamsThrow) {
  const Cloud plane = test::shapePlane(0.05, 0.05, 0.002);
  const NeighbourTable table = nearestNeighbours(plane, 50, 30);
  const Normals normals = computeNormals(plane, table, NormalParams{});
  Cloud bigger = plane;
  bigger.push_back(plane[0]);
  EXPECT_THROW(computeSmoothRegions(bigger, normals, table), Error);
  RegionParams bad;
  bad.smoothness_angle = 0;
  EXPECT_THROW(computeSmoothRegions(plane, normals, table, bad), Error);
  bad = RegionParams{};
  bad.k = 60;  // more than the table holds
  EXPECT_THROW(computeSmoothRegions(plane, normals, table, bad), Error);
  bad = RegionParams{};
  bad.area_voxel = 0;
  EXPECT_THROW(computeSmoothRegions(plane, normals, table, bad), Error);
  EXPECT_THROW(computeSmoothRegions(Cloud{}), Error);
}

}  // namespace
}  // namespace palpate

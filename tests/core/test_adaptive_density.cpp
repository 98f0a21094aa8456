// Adaptive density (docs/method.md "Adaptive density"): the saliency stages run on one point per
// 1.25 mm cube and every input point takes its cube's results; the pool's pad coverage is
// measured on such a thinned cloud.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "palpate/core/cloud_io.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/pad_footprint.h"
#include "palpate/core/saliency.h"
#include "palpate/core/tactile_poses.h"

namespace palpate {
namespace {

// The YCB mug's side that faces -y (as a camera sees it), n points, resting on z = 0.
Cloud mugSide(std::size_t n) {
  static const Mesh mesh = loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply");
  MeshSampling ms;
  ms.points = 3 * n;  // about half the samples face -y
  ms.seed = 1;
  const CloudPtr all = sampleMesh(mesh, ms);
  float zmin = std::numeric_limits<float>::infinity();
  for (const auto& p : *all) zmin = std::min(zmin, p.z);
  Cloud side;
  for (auto p : *all) {
    if (p.normal_y < 0.0f || side.size() >= n) continue;
    p.z -= zmin;
    side.push_back(p);
  }
  return side;
}

SaliencyParams atFullDensity() {
  SaliencyParams p;
  p.thinning = 0.0;
  return p;
}

// Every per-point result is aligned with the input and the member lists agree with the labels.
void expectConsistent(const SaliencyMap& m, const Cloud& cloud) {
  const std::size_t n = cloud.size();
  ASSERT_EQ(m.points, n);
  ASSERT_EQ(m.labels.size(), n);
  ASSERT_EQ(m.salient.size(), n);
  ASSERT_EQ(m.saliency.size(), n);
  ASSERT_EQ(m.normals.normal.size(), n);
  ASSERT_EQ(m.regions.labels.size(), n);
  ASSERT_EQ(m.supervoxels.point_supervoxel.size(), n);
  std::size_t members = 0;
  for (std::size_t r = 0; r < m.regions.regions.size(); ++r) {
    const auto& idx = m.regions.regions[r].indices;
    EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
    for (int i : idx) EXPECT_EQ(m.regions.labels[i], static_cast<int>(r));
    members += idx.size();
  }
  std::size_t labelled = 0;
  for (int l : m.regions.labels) labelled += l >= 0;
  EXPECT_EQ(members, labelled);
  std::size_t in_supervoxels = 0;
  for (const Supervoxel& s : m.supervoxels.supervoxels) {
    for (int i : s.points) EXPECT_EQ(m.supervoxels.point_supervoxel[i], s.label);
    in_supervoxels += s.points.size();
  }
  std::size_t with_supervoxel = 0;
  for (int s : m.supervoxels.point_supervoxel) with_supervoxel += s >= 0;
  EXPECT_EQ(in_supervoxels, with_supervoxel);
  std::size_t salient = 0;
  for (std::size_t i = 0; i < n; ++i) {
    salient += m.salient[i];
    if (m.salient[i]) {
      EXPECT_EQ(m.saliency[i], 1.0f);
    }
  }
  EXPECT_EQ(salient, m.salient_points);
}

TEST(AdaptiveDensity, ACloudThatIsNotOversampledRunsUnchanged) {
  // Grids at 2 mm and 1 mm: 1 and about 1.6 points per occupied 1.25 mm cube, under the 4 that
  // mark an oversampled cloud, so nothing is thinned and the map is the full-density one.
  for (const float spacing : {0.002f, 0.001f}) {
    SCOPED_TRACE(spacing);
    Cloud plate;
    for (int x = 0; x < 60; ++x)
      for (int y = 0; y < 40; ++y) {
        PointT p;
        p.x = spacing * x;
        p.y = spacing * y;
        p.z = 0.0005f * std::sin(0.3f * x);
        plate.push_back(p);
      }
    const SaliencyMap thin = computeSaliency(plate);
    const SaliencyMap full = computeSaliency(plate, atFullDensity());
    EXPECT_EQ(thin.computed_points, plate.size());
    EXPECT_EQ(thin.labels, full.labels);
    EXPECT_EQ(thin.salient, full.salient);
    EXPECT_EQ(thin.saliency, full.saliency);
  }
}

TEST(AdaptiveDensity, EveryPointTakesItsCubesResults) {
  Cloud c = mugSide(160000);
  PointT nan_point;
  nan_point.x = nan_point.y = nan_point.z = std::numeric_limits<float>::quiet_NaN();
  c.insert(c.begin() + 100, nan_point);
  const SaliencyMap m = computeSaliency(c);
  EXPECT_LT(m.computed_points, c.size() / 4) << "a 160k-point mug side is oversampled";
  EXPECT_EQ(m.finite_points, c.size() - 1);
  expectConsistent(m, c);
  EXPECT_EQ(m.labels[100], -1);
  EXPECT_EQ(m.salient[100], 0);
  EXPECT_EQ(m.saliency[100], 0.0f);
  EXPECT_FALSE(m.normals.normal[100].allFinite());
  // Two points in one 1.25 mm cube share every discrete result: points closer than 0.1 mm are
  // in one cube unless a cube face passes between them, so nearly all such pairs agree.
  std::size_t pairs = 0, same = 0;
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const std::size_t j = i + 1;
    if (!std::isfinite(c[i].x) || !std::isfinite(c[j].x)) {
      continue;
    }
    if ((c[i].getVector3fMap() - c[j].getVector3fMap()).norm() > 1e-4f) continue;
    ++pairs;
    same += m.labels[i] == m.labels[j] && m.salient[i] == m.salient[j];
  }
  if (pairs > 0) {
    EXPECT_GE(same, 0.8 * pairs);
  }
  // The value of a point that is not salient is the Gaussian of its distance to the nearest
  // salient representative: between that of its distance d to the nearest salient point and that
  // of d plus one cube diagonal. Checked on every 500th point against a brute-force d.
  std::vector<Eigen::Vector3f> salient;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (m.salient[i]) salient.push_back(c[i].getVector3fMap());
  ASSERT_FALSE(salient.empty());
  const SaliencyParams defaults;
  const double sigma = defaults.sigma, reach = kSaliencyReach * defaults.sigma;
  const double diagonal = std::sqrt(3.0) * defaults.thinning;
  auto gauss = [&](double d) { return d >= reach ? 0.0 : std::exp(-d * d / (2 * sigma * sigma)); };
  std::size_t checked = 0, moved = 0;
  double shift = 0;  // mean |value - Gaussian of the exact distance|
  for (std::size_t i = 0; i < c.size(); i += 500) {
    if (m.salient[i] || !std::isfinite(c[i].x)) continue;
    float d2 = std::numeric_limits<float>::infinity();
    for (const auto& q : salient) d2 = std::min(d2, (q - c[i].getVector3fMap()).squaredNorm());
    const double d = std::sqrt(d2);
    EXPECT_LE(m.saliency[i], gauss(d) + 1e-5) << i;
    EXPECT_GE(m.saliency[i], gauss(d + diagonal) - 1e-5) << i;
    ++checked;
    moved += std::abs(m.saliency[i] - gauss(d)) > 1e-5;
    shift += std::abs(m.saliency[i] - gauss(d));
  }
  ASSERT_GT(checked, 100u);
  std::printf(
      "[ density  ] values of %zu points checked: %zu differ from the exact distance's, by %.4f "
      "on average\n",
      checked, moved, shift / static_cast<double>(checked));
}

// A random subset of `cloud` (sorted indices).
std::vector<int> randomSubset(std::size_t of, std::size_t n, std::uint64_t seed) {
  std::vector<int> idx(of);
  for (std::size_t i = 0; i < of; ++i) idx[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(n);
  std::sort(idx.begin(), idx.end());
  return idx;
}

Cloud pick(const Cloud& cloud, const std::vector<int>& idx) {
  Cloud out;
  for (int i : idx) out.push_back(cloud[i]);
  return out;
}

// How `dense`'s map agrees with `sub`'s on the points of `sub` (= dense[idx]).
struct Agreement {
  double salient = 0, value = 0;  // fraction with the same salient flag; mean |value difference|
};
Agreement agreeOn(const SaliencyMap& dense, const SaliencyMap& sub, const std::vector<int>& idx) {
  Agreement a;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    a.salient += dense.salient[idx[k]] == sub.salient[k];
    a.value += std::abs(dense.saliency[idx[k]] - sub.saliency[k]);
  }
  a.salient /= static_cast<double>(idx.size());
  a.value /= static_cast<double>(idx.size());
  return a;
}

// The check, with the figures printed: the 160k-point mug side against a denser cloud it
// is a subset of (both thinned), against its own 40k-point subset (at 40k the side is not
// oversampled, so that map is computed on every point) and against its full-density map.
TEST(AdaptiveDensity, A160kCloudAgreesWithDenserAndSparserSamplingsOfItsSurface) {
  const Cloud denser = mugSide(320000);
  ASSERT_EQ(denser.size(), 320000u);
  const std::vector<int> in_denser = randomSubset(denser.size(), 160000, 7);
  const Cloud dense = pick(denser, in_denser);
  const std::vector<int> in_dense = randomSubset(dense.size(), 40000, 8);
  const Cloud sparse = pick(dense, in_dense);

  const SaliencyMap m320 = computeSaliency(denser);
  const SaliencyMap m160 = computeSaliency(dense);
  const SaliencyMap m40 = computeSaliency(sparse);
  const SaliencyMap full = computeSaliency(dense, atFullDensity());
  expectConsistent(m160, dense);
  expectConsistent(m320, denser);
  const Agreement vs320 = agreeOn(m320, m160, in_denser);
  const Agreement vs40 = agreeOn(m160, m40, in_dense);
  std::vector<int> all(dense.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const Agreement vs_full = agreeOn(full, m160, all);
  const auto poses = [](const Cloud& c, const SaliencyMap& m) { return tactilePoses(c, m).size(); };
  const std::size_t p320 = poses(denser, m320), p160 = poses(dense, m160), p40 = poses(sparse, m40),
                    pfull = poses(dense, full);
  std::printf(
      "[ density  ] mug side, computed on: 320k -> %zu, 160k -> %zu, 40k -> %zu points\n"
      "[ density  ] 160k vs 320k (both thinned): salient flag agrees on %.1f%%, mean |value "
      "difference| %.3f\n"
      "[ density  ] 160k vs its 40k subset (full density there): %.1f%%, %.3f\n"
      "[ density  ] 160k thinned vs 160k at full density: %.1f%%, %.3f\n"
      "[ density  ] salient share 320k %.1f%%, 160k %.1f%%, 40k %.1f%%, 160k full %.1f%%; regions "
      "%zu / %zu / %zu / %zu; tactile poses %zu / %zu / %zu / %zu\n",
      m320.computed_points, m160.computed_points, m40.computed_points, 100 * vs320.salient,
      vs320.value, 100 * vs40.salient, vs40.value, 100 * vs_full.salient, vs_full.value,
      100.0 * m320.salient_points / denser.size(), 100.0 * m160.salient_points / dense.size(),
      100.0 * m40.salient_points / sparse.size(), 100.0 * full.salient_points / dense.size(),
      m320.regions.regions.size(), m160.regions.regions.size(), m40.regions.regions.size(),
      full.regions.regions.size(), p320, p160, p40, pfull);
  // Past the density the method needs, more points change neither the cost nor the map.
  EXPECT_LT(m160.computed_points, dense.size() / 4);
  EXPECT_NEAR(double(m320.computed_points), double(m160.computed_points),
              0.05 * m160.computed_points);
  EXPECT_GE(vs320.salient, 0.90);
  EXPECT_LE(vs320.value, 0.08);
  EXPECT_NEAR(double(p320), double(p160), 0.1 * p160 + 2);
  // Below it, the k = 50 neighbourhoods span less surface and the maps differ more: bounded
  // loosely here, the figures are in BENCHMARKS.md.
  EXPECT_GE(vs40.salient, 0.80);
  EXPECT_LE(vs40.value, 0.15);
  EXPECT_GE(vs_full.salient, 0.70);
}

// The grasp pool's side of adaptive density (docs/method.md "Adaptive density"): the grasps are
// generated on the pool's own 2 mm voxels at any density; only the pad coverage, measured on the
// input points, thins an oversampled cloud first.

// Two pools with the same grasps in the same order: frames, widths and every score but the
// coverage bit for bit.
void expectSameGrasps(const GraspPool& a, const GraspPool& b) {
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a.grasps[i].frame.matrix(), b.grasps[i].frame.matrix());
    EXPECT_EQ(a.grasps[i].width, b.grasps[i].width);
    EXPECT_EQ(a.grasps[i].scores.score, b.grasps[i].scores.score);
    EXPECT_EQ(a.grasps[i].scores.antipodal, b.grasps[i].scores.antipodal);
  }
}

PoolParams coverageAtFullDensity() {
  PoolParams p;
  p.coverage_thinning = 0.0;
  return p;
}

TEST(AdaptiveDensity, APoolOnACloudThatIsNotOversampledIsUnchanged) {
  // 40k points of the mug side: about 2 per occupied 1.25 mm cube, so the coverage is measured on
  // every point and the pool is the full-density one, coverage included.
  const Cloud side = mugSide(40000);
  PoolDiagnostics diag;
  const GraspPool pool = generateGraspPool(side, robotiqHandE(), PoolParams{}, {}, &diag);
  const GraspPool full = generateGraspPool(side, robotiqHandE(), coverageAtFullDensity());
  EXPECT_EQ(diag.coverage_points, side.size());
  ASSERT_GE(pool.grasps.size(), 200u);
  expectSameGrasps(pool, full);
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    const double on_every_point = padFootprint(side, pool.grasps[i], robotiqHandE()).coverage;
    EXPECT_EQ(pool.grasps[i].scores.pad_coverage, on_every_point) << i;
    EXPECT_EQ(full.grasps[i].scores.pad_coverage, on_every_point) << i;
  }
}

// How much of pool `a` pool `b` reproduces: the share of a's grasps with a grasp of b within
// 5 mm of its position (the point between the pads) and 15 degrees of its approach, and the mean
// |pad coverage difference| to the nearest such grasp.
struct PoolOverlap {
  double share = 0, coverage = 0;
};
PoolOverlap overlap(const GraspPool& a, const GraspPool& b) {
  const double cos_angle = std::cos(15.0 * M_PI / 180.0);
  PoolOverlap o;
  std::size_t close = 0;
  for (const Grasp& g : a.grasps) {
    double nearest = 0.005;
    const Grasp* match = nullptr;
    for (const Grasp& h : b.grasps) {
      const double d = (g.position() - h.position()).norm();
      if (d <= nearest && g.approach().dot(h.approach()) >= cos_angle) {
        nearest = d;
        match = &h;
      }
    }
    if (!match) continue;
    ++close;
    o.coverage += std::abs(match->scores.pad_coverage - g.scores.pad_coverage);
  }
  o.share =
      static_cast<double>(close) / static_cast<double>(std::max<std::size_t>(1, a.grasps.size()));
  o.coverage /= static_cast<double>(std::max<std::size_t>(1, close));
  return o;
}

// The check for the pool, figures printed: on the 160k-point side the grasps are those of
// the full-density pool and the coverage moves by a fraction of a pad cell's share; against the
// pool on its 40k subset (not oversampled, so measured on every point) the pool's size and its
// grasps' contact points and approach directions agree.
TEST(AdaptiveDensity, A160kPoolAgreesWithFullDensityAndWithItsSparserSubset) {
  const Cloud dense = mugSide(160000);
  const std::vector<int> in_dense = randomSubset(dense.size(), 40000, 8);
  const Cloud sparse = pick(dense, in_dense);
  PoolDiagnostics d160, d40;
  const GraspPool p160 = generateGraspPool(dense, robotiqHandE(), PoolParams{}, {}, &d160);
  const GraspPool full = generateGraspPool(dense, robotiqHandE(), coverageAtFullDensity());
  const GraspPool p40 = generateGraspPool(sparse, robotiqHandE(), PoolParams{}, {}, &d40);

  expectSameGrasps(p160, full);
  double mean_diff = 0, max_diff = 0;
  for (std::size_t i = 0; i < p160.grasps.size() && i < full.grasps.size(); ++i) {
    const double d =
        std::abs(p160.grasps[i].scores.pad_coverage - full.grasps[i].scores.pad_coverage);
    mean_diff += d;
    max_diff = std::max(max_diff, d);
  }
  mean_diff /= std::max<std::size_t>(1, p160.grasps.size());

  // The sampling alone moves a pool this much: the 40k pool against one drawn with another seed.
  PoolParams reseeded;
  reseeded.seed = 2;
  const GraspPool p40b = generateGraspPool(sparse, robotiqHandE(), reseeded);
  const PoolOverlap vs40 = overlap(p160, p40), resampled = overlap(p40b, p40);
  std::printf(
      "[ density  ] pool on the mug side: 160k points, coverage measured on %zu; 40k subset on "
      "%zu\n"
      "[ density  ] 160k thinned vs full-density coverage: mean |difference| %.4f, max %.4f "
      "(one pad cell = %.4f)\n"
      "[ density  ] pool sizes 160k %zu, 40k %zu (seed 2: %zu); grasps with a match within 5 mm "
      "and 15 degrees: 160k in 40k %.1f%% (mean |coverage difference| %.3f), 40k seed 2 in 40k "
      "%.1f%% (%.3f)\n",
      d160.coverage_points, d40.coverage_points, mean_diff, max_diff, 1.0 / 180.0,
      p160.grasps.size(), p40.grasps.size(), p40b.grasps.size(), 100.0 * vs40.share, vs40.coverage,
      100.0 * resampled.share, resampled.coverage);
  EXPECT_LT(d160.coverage_points, dense.size() / 4) << "a 160k-point mug side is oversampled";
  EXPECT_EQ(d40.coverage_points, sparse.size());
  EXPECT_LE(mean_diff, 0.02);
  EXPECT_LE(max_diff, 0.1);
  EXPECT_NEAR(double(p160.grasps.size()), double(p40.grasps.size()), 0.15 * p40.grasps.size());
  // Against the sparser subset the pool differs about as much as another seed makes it differ.
  EXPECT_GE(vs40.share, resampled.share - 0.1);
  EXPECT_LE(vs40.coverage, resampled.coverage + 0.02);
}

}  // namespace
}  // namespace palpate

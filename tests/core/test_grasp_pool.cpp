#include <atomic>
// Grasp pool (docs/method.md "Grasp pool"): known geometry, independent collision and table checks,
// >= 200 feasible grasps on the bundled objects, determinism, hooks, ranking and the cut.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

#include "grasp_test_shapes.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/pad_footprint.h"
#include "palpate/core/scene.h"

namespace palpate {
namespace {

using test::boxOnTable;

// Every grasp: no input point inside the gripper, nothing below the table, width in the stroke.
void expectAllSafe(const GraspPool& pool, const Cloud& cloud, const HandGeometry& hand,
                   const std::string& what) {
  int hits = 0, below = 0, wide = 0;
  for (const Grasp& g : pool.grasps) {
    const std::string hit = test::gripperHit(hand, g, cloud);
    if (!hit.empty() && hits++ < 3) {
      ADD_FAILURE() << what << ": grasp " << g.id << " hits the cloud with " << hit
                    << " at position " << g.position().transpose() << " approach "
                    << g.approach().transpose();
    }
    if (test::gripperLowestZ(hand, g) < -1e-9 && below++ < 3) {
      ADD_FAILURE() << what << ": grasp " << g.id << " reaches below the table";
    }
    if ((g.width > hand.max_width || g.width < hand.min_width) && wide++ < 3) {
      ADD_FAILURE() << what << ": grasp " << g.id << " width " << g.width << " outside the stroke";
    }
  }
  EXPECT_EQ(hits, 0) << what;
  EXPECT_EQ(below, 0) << what;
  EXPECT_EQ(wide, 0) << what;
}

CloudPtr krylonOnTable() {
  CloudPtr c = loadCloud(std::string(PALPATE_TEST_DATA) + "/krylon.pcd").cloud;
  test::placeOnTable(*c);
  return c;
}

bool samePools(const GraspPool& a, const GraspPool& b) {
  if (a.grasps.size() != b.grasps.size() || a.stats.sampled != b.stats.sampled ||
      a.stats.feasible != b.stats.feasible) {
    return false;
  }
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    const Grasp &x = a.grasps[i], &y = b.grasps[i];
    if (x.id != y.id || !(x.frame.matrix().array() == y.frame.matrix().array()).all() ||
        x.width != y.width || x.scores.score != y.scores.score ||
        x.scores.antipodal != y.scores.antipodal || x.reachable != y.reachable) {
      return false;
    }
  }
  return true;
}

std::string describe(const GraspPool& pool, const PoolDiagnostics& d) {
  std::ostringstream os;
  os << "sampled " << pool.stats.sampled << ", feasible " << pool.stats.feasible << ", kept "
     << pool.stats.kept << " (no placement " << d.no_placement << ", empty " << d.empty_closing
     << ", width " << d.too_wide << ", collision " << d.collision << ", table " << d.table
     << ", no contact " << d.no_contact << ", duplicates " << d.duplicates << "), "
     << pool.stats.time_ms << " ms";
  return os.str();
}

// The closing axis within `angle` of a base axis (either sign) and level.
bool closesAlong(const Grasp& g, const Eigen::Vector3d& axis, double angle) {
  return std::abs(g.closing().dot(axis)) > std::cos(angle);
}

TEST(GraspPool, FourCentimetreBoxIsGraspedAcrossItsFacesAtItsWidth) {
  const CloudPtr box = boxOnTable(0.04, 0.04, 0.10);
  const GraspPool pool = generateGraspPool(*box);
  ASSERT_GE(pool.grasps.size(), 200u);
  int across_x = 0, across_y = 0;
  for (const Grasp& g : pool.grasps) {
    EXPECT_LE(g.width, 0.05);
    // Square to a face pair the opening is the box width; the reported width is conservative by
    // at most the voxel radius on each side (2 mm voxels), never narrower than the box.
    if (closesAlong(g, Eigen::Vector3d::UnitX(), 0.03) ||
        closesAlong(g, Eigen::Vector3d::UnitY(), 0.03)) {
      EXPECT_GE(g.width, 0.04 - 1e-4) << "grasp " << g.id;
      EXPECT_LE(g.width, 0.04 + 0.004) << "grasp " << g.id;
      (std::abs(g.closing().x()) > std::abs(g.closing().y()) ? across_x : across_y)++;
    }
  }
  EXPECT_GT(across_x, 10);
  EXPECT_GT(across_y, 10);
  expectAllSafe(pool, *box, HandGeometry{}, "4 cm box");
}

TEST(GraspPool, BoxWiderThanTheStrokeIsNeverGraspedAcrossThatSide) {
  const CloudPtr box = boxOnTable(0.07, 0.04, 0.10);  // 7 cm along x > 50 mm stroke
  const GraspPool pool = generateGraspPool(*box);
  ASSERT_GE(pool.grasps.size(), 50u);
  int across_y = 0;
  for (const Grasp& g : pool.grasps) {
    // Closing within 30 deg of x would span more than 7 cm of box. (Closing near 45 deg can pinch
    // a vertical edge with the fingertips; those grasps exist, with antipodal quality 0.)
    EXPECT_LT(std::abs(g.closing().x()), std::cos(M_PI / 6)) << "grasp " << g.id;
    if (closesAlong(g, Eigen::Vector3d::UnitY(), 0.03)) {
      ++across_y;
      EXPECT_NEAR(g.width, 0.042, 0.0025);
    }
  }
  EXPECT_GT(across_y, 10);
  expectAllSafe(pool, *box, HandGeometry{}, "7 x 4 cm box");

  // No side of a 7 x 6 cm box fits in the stroke: what is left are fingertip pinches of its
  // edges and corners, whose contact normals lie outside the friction cone.
  const CloudPtr big = boxOnTable(0.07, 0.06, 0.10);
  const GraspPool edges = generateGraspPool(*big);
  for (const Grasp& g : edges.grasps) {
    EXPECT_LT(std::abs(g.closing().x()), std::cos(M_PI / 6)) << "grasp " << g.id;
    EXPECT_LT(std::abs(g.closing().y()), std::cos(M_PI / 6)) << "grasp " << g.id;
    EXPECT_EQ(g.scores.antipodal, 0.0) << "grasp " << g.id;
  }
  expectAllSafe(edges, *big, HandGeometry{}, "7 x 6 cm box");
  // Demanding antipodal contacts leaves nothing.
  PoolParams antipodal;
  antipodal.min_antipodal_contacts = 1;
  PoolDiagnostics d;
  const GraspPool none = generateGraspPool(*big, {}, antipodal, {}, &d);
  EXPECT_TRUE(none.grasps.empty()) << describe(none, d);
  EXPECT_GT(d.not_antipodal, 0u);
  // ... while the 7 x 4 cm box keeps its grasps across the 4 cm side.
  int square = 0;
  for (const Grasp& g : generateGraspPool(*box, {}, antipodal).grasps) {
    square += closesAlong(g, Eigen::Vector3d::UnitY(), 0.2);
  }
  EXPECT_GT(square, 10);
}

TEST(GraspPool, WiderStrokeGraspsTheWideSideToo) {
  HandGeometry wide;
  wide.max_width = 0.085;  // e.g. a 2F-85: the same box now fits across x
  const CloudPtr box = boxOnTable(0.07, 0.04, 0.10);
  const GraspPool pool = generateGraspPool(*box, wide);
  int across_x = 0;
  for (const Grasp& g : pool.grasps) {
    if (closesAlong(g, Eigen::Vector3d::UnitX(), 0.05)) {
      ++across_x;
      EXPECT_NEAR(g.width, 0.072, 0.004);
    }
  }
  EXPECT_GE(across_x, 5);
  expectAllSafe(pool, *box, wide, "7 x 4 cm box, 85 mm stroke");
}

TEST(GraspPool, LowBoxCannotBeGraspedFromTheSideBecauseTheBodyHitsTheTable) {
  // 4 cm cube: a level side grasp puts the 75 mm Hand-E body below the table top.
  const CloudPtr cube = boxOnTable(0.04, 0.04, 0.04);
  PoolDiagnostics d;
  const GraspPool pool = generateGraspPool(*cube, {}, {}, {}, &d);
  ASSERT_FALSE(pool.grasps.empty()) << describe(pool, d);
  EXPECT_GT(d.table, 0u);
  for (const Grasp& g : pool.grasps) {
    EXPECT_LT(g.approach().z(), -0.1) << "grasp " << g.id << " approaches level from the side";
  }
  expectAllSafe(pool, *cube, HandGeometry{}, "4 cm cube");
  // Without the table the side grasps come back.
  PoolParams no_table;
  no_table.use_table = false;
  const GraspPool free = generateGraspPool(*cube, {}, no_table);
  int side = 0;
  for (const Grasp& g : free.grasps) side += std::abs(g.approach().z()) < 0.3;
  EXPECT_GT(side, 10);
}

TEST(GraspPool, KrylonHasAtLeast200SafeGrasps) {
  const CloudPtr krylon = krylonOnTable();
  PoolDiagnostics d;
  const GraspPool pool = generateGraspPool(*krylon, {}, {}, {}, &d);
  std::cout << "krylon.pcd: " << describe(pool, d) << "\n";
  EXPECT_TRUE(d.normals_computed);
  EXPECT_GE(pool.grasps.size(), 200u) << describe(pool, d);
  expectAllSafe(pool, *krylon, HandGeometry{}, "krylon");
}

// The study's wrist camera sees one side of the object (docs/method.md data flow).
const Eigen::Vector3d kEye(0.0, -0.35, 0.35);

TEST(GraspPool, EveryYcbObjectAsTheWristCameraSeesItHasSafeGrasps) {
  for (const std::string& file : test::ycbFiles()) {
    const CloudPtr full = test::ycbOnTable(file);
    const CloudPtr view = test::singleView(*full, kEye, Eigen::Vector3d(0, 0, 0.05));
    PoolDiagnostics d;
    const GraspPool pool = generateGraspPool(*view, {}, {}, {}, &d);
    std::cout << file << " (view, " << view->size() << " points): " << describe(pool, d) << "\n";
    // The mini soccer ball (12.8 cm) and the tuna can (8.6 cm disc, 3.4 cm tall, lying on the
    // table) have no part that fits a 50 mm stroke except the can's rim and a few edges: fewer
    // than 200 distinct grasps exist for the Hand-E. Every other object reaches 200.
    const bool too_big = file == "053_mini_soccer_ball.ply" || file == "007_tuna_fish_can.ply";
    if (!too_big) {
      EXPECT_GE(pool.grasps.size(), 200u) << file << ": " << describe(pool, d);
    }
    expectAllSafe(pool, *view, HandGeometry{}, file + " view");
  }
}

TEST(GraspPool, CompleteYcbCloudsGetOnlySafeGraspsAndSmallFeaturesReach200) {
  for (const std::string& file : test::ycbFiles()) {
    const CloudPtr full = test::ycbOnTable(file);
    PoolDiagnostics d;
    const GraspPool pool = generateGraspPool(*full, {}, {}, {}, &d);
    std::cout << file << " (complete): " << describe(pool, d) << "\n";
    // Caps, handle and rims fit the stroke: these four reach 200 on the full 360 degree cloud.
    if (file == "006_mustard_bottle.ply" || file == "021_bleach_cleanser.ply" ||
        file == "025_mug.ply" || file == "065-a_cups.ply") {
      EXPECT_GE(pool.grasps.size(), 200u) << file << ": " << describe(pool, d);
    }
    expectAllSafe(pool, *full, HandGeometry{}, file);
  }
}

TEST(GraspPool, SegmentedRealCapturesHaveAtLeast200SafeGrasps) {
  for (const std::string file : {"realsense/mustard.pcd", "realsense/red_mug.pcd",
                                 "pcl/table_scene_mug_stereo_textured.pcd"}) {
    const Scene scene =
        prepareScene(*loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/" + file).cloud);
    ASSERT_GE(scene.object_of_interest, 0) << file;
    const Cloud& object = *scene.objects[scene.object_of_interest].cloud;
    PoolParams params;
    params.table_plane = scene.table_plane;
    PoolDiagnostics d;
    const GraspPool pool = generateGraspPool(object, {}, params, {}, &d);
    std::cout << file << " (" << object.size() << " points): " << describe(pool, d) << "\n";
    EXPECT_GE(pool.grasps.size(), 200u) << file << ": " << describe(pool, d);
    expectAllSafe(pool, object, HandGeometry{}, file);
    // The table is removed from the object cloud; check it against the plane z = 0 as well.
    for (const Grasp& g : pool.grasps) ASSERT_GE(test::gripperLowestZ(HandGeometry{}, g), 0.0);
  }
}

TEST(GraspPool, SameSeedGivesTheSamePoolForAnyThreadCount) {
  const CloudPtr krylon = krylonOnTable();
  PoolParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  const GraspPool a = generateGraspPool(*krylon, {}, p1);
  const GraspPool b = generateGraspPool(*krylon, {}, p2);
  const GraspPool c = generateGraspPool(*krylon, {}, p2);
  ASSERT_FALSE(a.grasps.empty());
  EXPECT_TRUE(samePools(a, b));
  EXPECT_TRUE(samePools(b, c));
  PoolParams other = p2;
  other.seed = 7;
  EXPECT_FALSE(samePools(a, generateGraspPool(*krylon, {}, other)));
  // A reachability hook runs in parallel; its verdicts land on the same grasps either way.
  const ReachabilityFn hook = [](const Pose& pose) {
    Reachability r;
    r.reachable = pose.translation().x() > -0.01;
    r.config_distance = std::abs(pose.translation().y());
    return r;
  };
  EXPECT_TRUE(samePools(generateGraspPool(*krylon, {}, p1, hook),
                        generateGraspPool(*krylon, {}, p2, hook)));
}

// The footprints of a whole pool (the grasps command's summary) are each grasp's own, in order,
// whatever the thread count; bad params throw from the workers as from one call.
TEST(GraspPool, EveryGraspsPadFootprintInParallelIsItsOwn) {
  const CloudPtr krylon = krylonOnTable();
  const GraspPool pool = generateGraspPool(*krylon, {}, {});
  ASSERT_GT(pool.grasps.size(), 100u);
  const HandGeometry hand = robotiqHandE();
  for (int threads : {1, 2, 3}) {
    const std::vector<PadFootprint> all = padFootprints(*krylon, pool.grasps, hand, threads);
    ASSERT_EQ(all.size(), pool.grasps.size());
    for (std::size_t i = 0; i < all.size(); ++i) {
      const PadFootprint one = padFootprint(*krylon, pool.grasps[i], hand);
      EXPECT_EQ(all[i].coverage, one.coverage) << i;
      EXPECT_EQ(all[i].points, one.points) << i;
      EXPECT_TRUE(all[i].offset_m == one.offset_m ||
                  (std::isnan(all[i].offset_m) && std::isnan(one.offset_m)))
          << i;
    }
  }
  EXPECT_THROW(padFootprints(*krylon, pool.grasps, hand, 2, {0, 10, 0.002}), Error);
}

TEST(GraspPool, CloudWithoutNormalsGetsThemComputedOutward) {
  const CloudPtr bare = boxOnTable(0.04, 0.04, 0.10, 0.002, /*with_normals=*/false);
  PoolDiagnostics d;
  const GraspPool pool = generateGraspPool(*bare, {}, {}, {}, &d);
  EXPECT_TRUE(d.normals_computed);
  EXPECT_GE(pool.grasps.size(), 200u);
  // Approaches point into the box: towards its axis, never away from it.
  for (const Grasp& g : pool.grasps) {
    const Eigen::Vector3d to_axis = Eigen::Vector3d(0, 0, g.position().z()) - g.position();
    if (to_axis.norm() > 0.015) {
      EXPECT_GT(g.approach().dot(to_axis), 0.0) << "grasp " << g.id;
    }
  }
  expectAllSafe(pool, *bare, HandGeometry{}, "box without normals");
}

TEST(GraspPool, ReachabilityHookFiltersAndItsConfigDistanceRanks) {
  const CloudPtr box = boxOnTable(0.04, 0.04, 0.10);
  std::atomic<int> calls{0};  // the hook runs on the pool's threads
  // Reachable only from above; config distance grows with x so that it dominates the ranking.
  const ReachabilityFn hook = [&calls](const Pose& pose) {
    ++calls;
    Reachability r;
    r.reachable = pose.linear().col(0).z() < -0.5;
    r.config_distance = 100.0 * (pose.translation().x() + 1.0);
    return r;
  };
  PoolParams params;
  params.max_grasps = 0;
  const GraspPool pool = generateGraspPool(*box, {}, params, hook);
  ASSERT_FALSE(pool.grasps.empty());
  EXPECT_GT(calls.load(), 0);
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    const Grasp& g = pool.grasps[i];
    EXPECT_TRUE(g.reachable);
    EXPECT_LT(g.approach().z(), -0.5);
    EXPECT_NEAR(g.scores.config_distance, 100.0 * (g.position().x() + 1.0), 1e-9);
    if (i > 0) {
      EXPECT_GE(g.scores.score, pool.grasps[i - 1].scores.score);
    }
  }
  EXPECT_LE(pool.grasps.front().position().x(), pool.grasps.back().position().x());
  // Kept but flagged when asked.
  params.keep_unreachable = true;
  const GraspPool flagged = generateGraspPool(
      *box, {}, params,
      reachabilityFromPredicate([](const Pose& pose) { return pose.linear().col(0).z() < -0.5; }));
  int unreachable = 0;
  for (const Grasp& g : flagged.grasps) unreachable += !g.reachable;
  EXPECT_GT(unreachable, 0);
  EXPECT_GT(flagged.grasps.size(), pool.grasps.size());
}

TEST(GraspPool, WithoutAHookAllGraspsAreReachableAndRankedByApproachAngle) {
  const GraspPool pool = generateGraspPool(*boxOnTable(0.04, 0.04, 0.10));
  ASSERT_GE(pool.grasps.size(), 2u);
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    const Grasp& g = pool.grasps[i];
    EXPECT_TRUE(g.reachable);
    EXPECT_EQ(g.id, static_cast<int>(i));
    EXPECT_NEAR(g.scores.approach_angle, std::acos(-g.approach().z()), 1e-9);
    EXPECT_NEAR(g.scores.score, g.scores.approach_angle + 0.5 * (1.0 - g.scores.antipodal), 1e-9);
    if (i > 0) {
      EXPECT_GE(g.scores.score, pool.grasps[i - 1].scores.score);
    }
  }
  EXPECT_LT(pool.grasps.front().scores.approach_angle, 0.2);  // the best is close to top-down
}

TEST(GraspPool, NoTwoGraspsShareAPoseBin) {
  const GraspPool pool = generateGraspPool(*krylonOnTable());
  PoolParams p;
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    for (std::size_t j = i + 1; j < pool.grasps.size(); ++j) {
      const Grasp &a = pool.grasps[i], &b = pool.grasps[j];
      const bool same_cell = ((a.position() / p.position_bin).array().floor() ==
                              (b.position() / p.position_bin).array().floor())
                                 .all();
      const double angle = a.quaternion().angularDistance(b.quaternion());
      EXPECT_FALSE(same_cell && angle < 1e-9) << "grasps " << i << " and " << j << " are equal";
    }
  }
}

TEST(GraspPool, CutKeepsTheBestAndSpreadsTheRest) {
  const CloudPtr box = boxOnTable(0.04, 0.04, 0.10);
  PoolParams all;
  all.max_grasps = 0;
  const GraspPool full = generateGraspPool(*box, {}, all);
  PoolParams cut = all;
  cut.max_grasps = 40;
  PoolDiagnostics d;
  const GraspPool small = generateGraspPool(*box, {}, cut, {}, &d);
  ASSERT_GT(full.grasps.size(), 40u);
  ASSERT_EQ(small.grasps.size(), 40u);
  EXPECT_EQ(d.cut, full.grasps.size() - 40);
  EXPECT_EQ(small.grasps.front().frame.matrix(), full.grasps.front().frame.matrix());
  // Spread: the cut's mean nearest-neighbour distance beats the 40 best-ranked grasps'.
  auto spread = [](const std::vector<Grasp>& gs) {
    double sum = 0;
    for (std::size_t i = 0; i < gs.size(); ++i) {
      double best = INFINITY;
      for (std::size_t j = 0; j < gs.size(); ++j) {
        if (i != j) best = std::min(best, (gs[i].position() - gs[j].position()).norm());
      }
      sum += best;
    }
    return sum / gs.size();
  };
  const std::vector<Grasp> top(full.grasps.begin(), full.grasps.begin() + 40);
  EXPECT_GT(spread(small.grasps), spread(top));
}

TEST(GraspPool, KeepsSamplingUntilTheMinimumIsReached) {
  const CloudPtr krylon = krylonOnTable();
  PoolParams p;
  p.samples = 50;
  p.min_grasps = 200;
  PoolDiagnostics d;
  const GraspPool pool = generateGraspPool(*krylon, {}, p, {}, &d);
  EXPECT_GT(d.batches, 1u);
  EXPECT_GE(pool.grasps.size(), 200u);
  EXPECT_EQ(pool.stats.sampled, d.batches * 50 * 8);
  p.min_grasps = 0;
  EXPECT_EQ(generateGraspPool(*krylon, {}, p).stats.sampled, 400u);
}

TEST(GraspPool, BadInputThrowsAClearError) {
  Cloud empty;
  EXPECT_THROW(generateGraspPool(empty), Error);
  Cloud nan_cloud;
  for (int i = 0; i < 100; ++i) nan_cloud.push_back(test::makePoint({NAN, 0, 0}, {0, 0, 1}));
  EXPECT_THROW(generateGraspPool(nan_cloud), Error);
  // Fewer than 10 points, or all in one spot: an error, or an empty pool, never a crash.
  Cloud few;
  for (int i = 0; i < 5; ++i) few.push_back(test::makePoint({0.01 * i, 0, 0.05}, {0, 0, 1}));
  EXPECT_THROW(generateGraspPool(few), Error);
  Cloud same;
  for (int i = 0; i < 50; ++i) {
    PointT p = test::makePoint({0, 0, 0.05}, {0, 0, 1});
    p.normal_x = p.normal_y = p.normal_z = NAN;
    same.push_back(p);
  }
  EXPECT_TRUE(generateGraspPool(same).grasps.empty());
  // A cloud centred on the origin (camera frame, not levelled) lies half below the table.
  CloudPtr krylon = loadCloud(std::string(PALPATE_TEST_DATA) + "/krylon.pcd").cloud;
  try {
    generateGraspPool(*krylon);
    ADD_FAILURE() << "a cloud below the table was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("below the table"), std::string::npos) << e.what();
  }
  PoolParams no_table;
  no_table.use_table = false;
  EXPECT_NO_THROW(generateGraspPool(*krylon, {}, no_table));
  PoolParams bad;
  bad.samples = 0;
  EXPECT_THROW(generateGraspPool(*krylonOnTable(), {}, bad), Error);
  bad = {};
  bad.friction_cone = 2.0;
  EXPECT_THROW(generateGraspPool(*krylonOnTable(), {}, bad), Error);
  for (const double cube : {-0.001, 0.02, double(NAN)}) {
    bad = {};
    bad.coverage_thinning = cube;
    EXPECT_THROW(generateGraspPool(*krylonOnTable(), {}, bad), Error) << cube;
  }
  HandGeometry bad_hand;
  bad_hand.max_width = -1;
  EXPECT_THROW(generateGraspPool(*krylonOnTable(), bad_hand), Error);
}

}  // namespace
}  // namespace palpate

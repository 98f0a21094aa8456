#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/core/rotation_metrics.h"
#include "palpate/core/selection.h"

namespace palpate {
namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

Pose yawPose(double x, double y, double z, double yaw_deg) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(deg(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

Grasp grasp(int id, double x, double y, double z, double yaw_deg, bool reachable = true) {
  Grasp g;
  g.id = id;
  g.frame = yawPose(x, y, z, yaw_deg);
  g.reachable = reachable;
  return g;
}

TactilePose tactile(int id, double x, double y, double z, double yaw_deg, double radius) {
  TactilePose t;
  t.id = id;
  t.frame = yawPose(x, y, z, yaw_deg);
  t.radius = radius;
  return t;
}

// Three tactile poses: A at the origin (r = 2 cm), B 10 cm along x turned 90 degrees
// (r = 1.5 cm), C 5 mm from A (r = 1 cm), so that C re-chooses two of A's grasps.
struct Fixture {
  std::vector<TactilePose> poses = {tactile(1, 0, 0, 0, 0, 0.02), tactile(2, 0.1, 0, 0, 90, 0.015),
                                    tactile(3, 0.005, 0, 0, 0, 0.01)};
  GraspPool pool;
  Fixture() {
    pool.grasps = {
        grasp(10, 0.005, 0, 0, 5),                           // A: phi 5, C: phi 5 at 0 mm
        grasp(11, 0, 0.01, 0, 20),                           // A: phi 20
        grasp(12, 0, 0, 0.019, 2),                           // A: phi 2
        grasp(13, 0.021, 0, 0, 0),                           // 1 mm outside A's radius
        grasp(14, 0.01, 0, 0, 10),                           // A: phi 10, C: phi 10
        grasp(15, 0.005, 0.005, 0, 3, /*reachable=*/false),  // best for A, but unreachable
        grasp(16, 0.1, 0.01, 0, 91),                         // B: phi 1
        grasp(17, 0.095, 0, 0, 80),                          // B: phi 10
        grasp(18, 0.1, 0, 0.014, 90),                        // B: phi 0
        grasp(19, 0.1, 0, 0, -90),                           // B: phi 180
        grasp(20, 0.09, 0, 0, 88),                           // B: phi 2
        grasp(22, 0, -0.02, 0, 50),   // exactly on A's radius: included, phi 50
        grasp(23, 0.3, 0.3, 0.3, 0),  // far from everything
        grasp(24, 0.105, 0, 0, 90),   // B's fingers swapped, then 0.5 degrees of yaw (below)
    };
    pool.grasps.back().frame.linear() *=
        Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).matrix() *
        Eigen::AngleAxisd(deg(0.5), Eigen::Vector3d::UnitZ()).matrix();
  }
};

std::vector<int> ids(const Selection& s) { return s.graspIds(); }

TEST(Selection, HandBuiltPoolSelectsTheExpectedGraspsInOrder) {
  Fixture f;
  const Selection s = selectTactileGrasps(f.poses, f.pool);
  EXPECT_EQ(ids(s), (std::vector<int>{12, 10, 14, 18, 16, 20}));
  EXPECT_EQ(s.n_a(), 6u);
  ASSERT_EQ(s.poses.size(), 3u);
  EXPECT_EQ(s.poses[0].candidates, 5u);  // 10, 11, 12, 14, 22 (13 outside, 15 unreachable)
  EXPECT_EQ(s.poses[0].chosen_ids, (std::vector<int>{12, 10, 14}));
  EXPECT_EQ(s.poses[1].candidates, 6u);  // 16, 17, 18, 19, 20, 24
  EXPECT_EQ(s.poses[1].chosen_ids, (std::vector<int>{18, 16, 20}));
  EXPECT_EQ(s.poses[2].candidates, 2u);  // 10, 14
  EXPECT_EQ(s.poses[2].chosen_ids, (std::vector<int>{10, 14}));
  EXPECT_DOUBLE_EQ(s.poses[1].radius, 0.015);

  // Grasp 10 was chosen by A (rank 1) and by C (rank 0): one entry, two votes.
  const SelectedGrasp& g10 = s.grasps[1];
  ASSERT_EQ(g10.grasp_id, 10);
  EXPECT_EQ(g10.pool_index, 0u);
  ASSERT_EQ(g10.votes.size(), 2u);
  EXPECT_EQ(g10.votes[0].tactile_pose_id, 1);
  EXPECT_EQ(g10.votes[0].rank, 1);
  EXPECT_NEAR(g10.votes[0].phi, deg(5), 1e-9);
  EXPECT_NEAR(g10.votes[0].geodesic, deg(5), 1e-9);
  EXPECT_NEAR(g10.votes[0].distance, 0.005, 1e-12);
  EXPECT_EQ(g10.votes[1].tactile_pose_id, 3);
  EXPECT_EQ(g10.votes[1].rank, 0);
  EXPECT_NEAR(g10.votes[1].distance, 0.0, 1e-12);
  const SelectedGrasp& g18 = s.grasps[3];
  ASSERT_EQ(g18.votes.size(), 1u);
  EXPECT_NEAR(g18.votes[0].phi, 0.0, 1e-9);
  EXPECT_NEAR(g18.votes[0].distance, 0.014, 1e-12);
}

TEST(Selection, ParamsChangeTheSelectionAsDocumented) {
  Fixture f;
  SelectionParams one;
  one.per_pose = 1;
  EXPECT_EQ(ids(selectTactileGrasps(f.poses, f.pool, one)), (std::vector<int>{12, 18, 10}));

  SelectionParams all;
  all.reachable_only = false;
  EXPECT_EQ(ids(selectTactileGrasps(f.poses, f.pool, all)),
            (std::vector<int>{12, 15, 10, 18, 16, 20, 14}));

  SelectionParams wide;
  wide.radius_override = 1.0;  // every grasp near every pose
  wide.per_pose = 100;
  const Selection w = selectTactileGrasps(f.poses, f.pool, wide);
  EXPECT_EQ(w.n_a(), f.pool.grasps.size() - 1);  // all but the unreachable one
  EXPECT_EQ(w.poses[0].candidates, f.pool.grasps.size() - 1);

  // Ranking by the jaw-symmetric angle: grasp 24 is B's frame with the fingers swapped and
  // 0.5 degrees off (phi near 180 degrees, jaw-symmetric 0.5), so it moves up to second. Grasp 19
  // (yaw -90 vs 90) reverses the approach: pi either way.
  SelectionParams jaw;
  jaw.ranking = OrientationRanking::kJawSymmetric;
  const Selection j = selectTactileGrasps(f.poses, f.pool, jaw);
  EXPECT_EQ(j.poses[1].chosen_ids, (std::vector<int>{18, 24, 16}));
  SelectionParams geo;
  geo.ranking = OrientationRanking::kGeodesic;
  EXPECT_EQ(selectTactileGrasps(f.poses, f.pool, geo).poses[1].chosen_ids,
            (std::vector<int>{18, 16, 20}));
}

// The fixture's set {12, 10, 14, 18, 16, 20} ranked by the cap's rule: 10 and 14 have two votes
// (10 the smaller phi, 5 vs 10 degrees); then by best phi 18 (0), 16 (1), then 12 and 20 (both
// 2 degrees up to rounding, so the fifth place is not asserted here; see the next test).
TEST(Selection, CapKeepsTheBestByVotesPhiDistanceInSetOrder) {
  Fixture f;
  const Selection full = selectTactileGrasps(f.poses, f.pool);
  EXPECT_EQ(full.n_a_before_cap, 6u);
  EXPECT_FALSE(full.capped());
  const std::pair<int, std::vector<int>> cases[] = {
      {1, {10}},
      {3, {10, 14, 18}},
      {4, {10, 14, 18, 16}},
      {6, {12, 10, 14, 18, 16, 20}},
      {20, {12, 10, 14, 18, 16, 20}},
  };
  for (const auto& [cap, want] : cases) {
    SelectionParams p;
    p.max_grasps = cap;
    const Selection s = selectTactileGrasps(f.poses, f.pool, p);
    EXPECT_EQ(ids(s), want) << "max_grasps " << cap;
    EXPECT_EQ(s.n_a_before_cap, 6u);
    EXPECT_EQ(s.capped(), cap < 6);
    EXPECT_EQ(s.poses[0].chosen_ids, full.poses[0].chosen_ids);  // provenance unchanged
    for (const SelectedGrasp& g : s.grasps) {
      const auto it =
          std::find_if(full.grasps.begin(), full.grasps.end(),
                       [&](const SelectedGrasp& h) { return h.grasp_id == g.grasp_id; });
      ASSERT_NE(it, full.grasps.end());
      EXPECT_EQ(g.votes.size(), it->votes.size());  // kept grasps keep their votes
      EXPECT_EQ(g.pool_index, it->pool_index);
    }
  }
}

TEST(Selection, CapBreaksPhiTiesByDistanceThenId) {
  // (id, votes, phi, distance): equal phi and distance for 9, 4, 7, 5; 3 nearer; 8 a smaller phi;
  // 6 two votes.
  const std::vector<std::tuple<int, int, double, double>> rows = {
      {9, 1, 0.2, 0.01}, {4, 1, 0.2, 0.01}, {7, 1, 0.2, 0.01}, {3, 1, 0.2, 0.005},
      {5, 1, 0.2, 0.01}, {8, 1, 0.1, 0.02}, {6, 2, 0.9, 0.03}};
  Selection s;
  for (const auto& [id, votes, phi, distance] : rows) {
    SelectedGrasp g;
    g.grasp_id = id;
    for (int v = 0; v < votes; ++v) {
      g.votes.push_back(SelectionVote{v, v, distance + 0.01 * v, phi + 0.1 * v, 0.0, 0.0});
    }
    s.grasps.push_back(g);
  }
  const Selection all = s;
  // Rank: 6 (two votes), 8 (phi 0.1), 3 (phi 0.2, 5 mm), then 4, 5, 7, 9 by id.
  const std::pair<int, std::vector<int>> cases[] = {
      {1, {6}},          {2, {8, 6}},          {3, {3, 8, 6}},
      {4, {4, 3, 8, 6}}, {5, {4, 3, 5, 8, 6}}, {6, {4, 7, 3, 5, 8, 6}}};
  for (const auto& [cap, want] : cases) {
    Selection c = all;
    capSelection(c, cap);
    EXPECT_EQ(ids(c), want) << "cap " << cap;  // in the set's order
    EXPECT_EQ(c.n_a_before_cap, 7u);
    EXPECT_TRUE(c.capped());
  }
}

TEST(Selection, PoseWithoutCandidatesChoosesNothing) {
  Fixture f;
  f.poses.push_back(tactile(4, -0.5, 0, 0, 0, 0.05));
  const Selection s = selectTactileGrasps(f.poses, f.pool);
  EXPECT_EQ(s.n_a(), 6u);
  EXPECT_EQ(s.poses[3].candidates, 0u);
  EXPECT_TRUE(s.poses[3].chosen_ids.empty());
}

TEST(Selection, ResultDoesNotDependOnPoolOrder) {
  Fixture f;
  const Selection a = selectTactileGrasps(f.poses, f.pool);
  std::mt19937_64 rng(3);
  std::shuffle(f.pool.grasps.begin(), f.pool.grasps.end(), rng);
  const Selection b = selectTactileGrasps(f.poses, f.pool);
  EXPECT_EQ(ids(a), ids(b));
}

// The kd-tree radius search against an exhaustive one on a random pool.
TEST(Selection, MatchesBruteForceOnRandomPool) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::uniform_real_distribution<double> q(-1.0, 1.0);
  auto randomPose = [&] {
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond(q(rng), q(rng), q(rng), q(rng)).normalized().toRotationMatrix();
    p.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    return p;
  };
  GraspPool pool;
  for (int i = 0; i < 600; ++i) {
    Grasp g;
    g.id = 1000 + i;
    g.frame = randomPose();
    pool.grasps.push_back(g);
  }
  std::vector<TactilePose> poses;
  for (int i = 0; i < 30; ++i) {
    TactilePose t;
    t.id = i;
    t.frame = randomPose();
    t.radius = 0.01 + 0.04 * (i % 5) / 4.0;
    poses.push_back(t);
  }
  const Selection s = selectTactileGrasps(poses, pool);
  for (std::size_t p = 0; p < poses.size(); ++p) {
    std::vector<std::pair<double, int>> expected;
    for (const Grasp& g : pool.grasps) {
      if ((g.position() - poses[p].frame.translation()).norm() <= poses[p].radius) {
        expected.emplace_back(orientationDistance(poses[p].frame, g.frame).phi, g.id);
      }
    }
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(s.poses[p].candidates, expected.size()) << "pose " << p;
    std::vector<int> want;
    for (std::size_t k = 0; k < std::min<std::size_t>(3, expected.size()); ++k)
      want.push_back(expected[k].second);
    EXPECT_EQ(s.poses[p].chosen_ids, want) << "pose " << p;
  }
}

TEST(Selection, BadInputThrows) {
  Fixture f;
  EXPECT_THROW(selectTactileGrasps({}, f.pool), Error);
  EXPECT_THROW(selectTactileGrasps(f.poses, GraspPool{}), Error);
  auto nan_poses = f.poses;
  nan_poses[1].frame.translation().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(selectTactileGrasps(nan_poses, f.pool), Error);
  auto bad_radius = f.poses;
  bad_radius[0].radius = -0.01;
  EXPECT_THROW(selectTactileGrasps(bad_radius, f.pool), Error);
  auto dup = f.pool;
  dup.grasps.push_back(grasp(10, 0, 0, 0, 0));
  EXPECT_THROW(selectTactileGrasps(f.poses, dup), Error);
  auto nan_grasp = f.pool;
  nan_grasp.grasps[3].frame.linear()(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(selectTactileGrasps(f.poses, nan_grasp), Error);
  SelectionParams zero;
  zero.per_pose = 0;
  EXPECT_THROW(selectTactileGrasps(f.poses, f.pool, zero), Error);
  SelectionParams neg;
  neg.radius_override = -1;
  EXPECT_THROW(selectTactileGrasps(f.poses, f.pool, neg), Error);
  SelectionParams negative_cap;
  negative_cap.max_grasps = -1;
  EXPECT_THROW(selectTactileGrasps(f.poses, f.pool, negative_cap), Error);
  Selection s;
  EXPECT_THROW(capSelection(s, 0), Error);
  EXPECT_THROW(orientationRankingFromString("euler"), Error);
  EXPECT_EQ(orientationRankingFromString("geodesic"), OrientationRanking::kGeodesic);
}

}  // namespace
}  // namespace palpate

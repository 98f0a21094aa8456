#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/reachability_map.h"

namespace palpate::hw {
namespace {

namespace fs = std::filesystem;

// A coarse map that builds in a fraction of a second.
ReachabilityMapParams coarse() {
  ReachabilityMapParams p;
  p.cell = 0.05;
  p.direction_divisions = 4;
  p.samples = 300000;
  return p;
}

JointVector randomConfiguration(const Gen3Kinematics& kin, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  JointVector q;
  for (int i = 0; i < kGen3Joints; ++i) {
    const double lim = std::isfinite(kin.params().upper[i]) ? kin.params().upper[i] : M_PI;
    q[i] = 0.95 * lim * unit(rng);
  }
  return q;
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("palpate_reach_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(ReachabilityMap, AcceptsThePosesOfRandomConfigurationsAndRejectsFarOnes) {
  const Gen3Kinematics kin;
  const ReachabilityMap map = ReachabilityMap::build(kin, coarse());
  EXPECT_GT(map.markedBins(), 0u);
  EXPECT_LT(map.markedBins(), map.bins());
  std::mt19937_64 rng(7);
  int accepted = 0;
  for (int k = 0; k < 500; ++k)
    accepted += map.mayReach(kin.baseFromTcp(randomConfiguration(kin, rng)));
  EXPECT_EQ(accepted, 500);  // none of them was a build sample (other seed, J1 anywhere)
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(1.2, 0.9, 0.3);  // 1.5 m from the base
  EXPECT_FALSE(map.mayReach(far));
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(map.mayReach(bad), Error);
}

TEST(ReachabilityMap, RejectsApproachesTheArmCannotTake) {
  // 0.85 m in front of the base at shoulder height: approaching away from the base puts the wrist
  // centre (0.30 m behind the TCP) 0.55 m from the shoulder, within the 0.735 m of the upper arm
  // and forearm; approaching towards the base puts it 1.15 m away. The map must tell them apart.
  const Gen3Kinematics kin;
  const ReachabilityMap map = ReachabilityMap::build(kin, coarse());
  const Eigen::Vector3d at(0.85, 0.0, 0.3);
  Grasp away, towards;
  away.frame = graspFrame(at, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  towards.frame = graspFrame(at, -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  EXPECT_TRUE(map.mayReach(away.frame));
  EXPECT_FALSE(map.mayReach(towards.frame));
  EXPECT_TRUE(kin.reach(away).reachable);
  EXPECT_FALSE(kin.reach(towards).reachable);
}

TEST(ReachabilityMap, WarmStartLeadsExactIkToTheSamplesPose) {
  const Gen3Kinematics kin;
  const ReachabilityMap map = ReachabilityMap::build(kin, coarse());
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Pose target = kin.baseFromTcp(randomConfiguration(kin, rng));
    const auto warm = map.warmStart(target);
    if (!warm) continue;  // near the axis or an empty face
    const Pose seeded = kin.baseFromTcp(*warm);
    // The stored configuration lies within a neighbouring cell (its corner is 1.5 cells away in
    // radius and height, at any azimuth the turn of J1 puts it at the target's).
    EXPECT_LT(std::abs(std::hypot(seeded.translation().x(), seeded.translation().y()) -
                       std::hypot(target.translation().x(), target.translation().y())),
              2.0 * coarse().cell + 1e-9);
    EXPECT_LT(std::abs(seeded.translation().z() - target.translation().z()),
              2.0 * coarse().cell + 1e-9);
    const double azimuth_error =
        std::remainder(std::atan2(seeded.translation().y(), seeded.translation().x()) -
                           std::atan2(target.translation().y(), target.translation().x()),
                       2 * M_PI);
    EXPECT_LT(std::abs(azimuth_error), 1e-4) << k;
  }
}

TEST(ReachabilityMap, SameMapForAnyThreadCountAndAfterSaveAndLoad) {
  const Gen3Kinematics kin;
  ReachabilityMapParams one = coarse(), two = coarse();
  one.threads = 1;
  two.threads = 2;
  const ReachabilityMap a = ReachabilityMap::build(kin, one);
  const ReachabilityMap b = ReachabilityMap::build(kin, two);
  TempDir dir;
  fs::create_directories(dir.path);
  const std::string pa = (dir.path / "a.bin").string(), pb = (dir.path / "b.bin").string();
  a.save(pa);
  b.save(pb);
  EXPECT_EQ(readAll(pa), readAll(pb));
  std::string why;
  const auto c = ReachabilityMap::load(pa, a.key(), &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->markedBins(), a.markedBins());
  std::mt19937_64 rng(11);
  for (int k = 0; k < 200; ++k) {
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    p.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    EXPECT_EQ(c->mayReach(p), a.mayReach(p)) << k;
  }
  EXPECT_FALSE(ReachabilityMap::load(pa, a.key() + 1, &why));
  EXPECT_NE(why.find("another configuration"), std::string::npos) << why;
}

TEST(ReachabilityMap, ACorruptOrForeignCacheFileIsRebuiltWithANote) {
  const Gen3Kinematics kin;
  TempDir dir;
  const ReachabilityMapLoad first = loadOrBuildReachabilityMap(kin, coarse(), dir.path.string());
  EXPECT_TRUE(first.built);
  EXPECT_TRUE(first.note.empty()) << first.note;
  ASSERT_TRUE(fs::exists(first.path));
  const std::string good = readAll(first.path);

  const ReachabilityMapLoad second = loadOrBuildReachabilityMap(kin, coarse(), dir.path.string());
  EXPECT_FALSE(second.built);  // read from the file
  EXPECT_EQ(second.map->markedBins(), first.map->markedBins());

  // One flipped byte in the bins: the checksum catches it, the map is rebuilt and the file
  // replaced.
  std::string bad = good;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x5a);
  std::ofstream(first.path, std::ios::binary | std::ios::trunc) << bad;
  const ReachabilityMapLoad third = loadOrBuildReachabilityMap(kin, coarse(), dir.path.string());
  EXPECT_TRUE(third.built);
  EXPECT_NE(third.note.find("corrupt"), std::string::npos) << third.note;
  EXPECT_NE(third.note.find(first.path), std::string::npos) << third.note;
  EXPECT_EQ(readAll(first.path), good);

  // Truncated, and another configuration's map under this name: rebuilt too.
  std::ofstream(first.path, std::ios::binary | std::ios::trunc) << good.substr(0, 100);
  EXPECT_TRUE(loadOrBuildReachabilityMap(kin, coarse(), dir.path.string()).built);
  Gen3Params other;
  other.flange_from_tcp = handEFlangeFromTcp(0.2);
  const Gen3Kinematics other_kin(other);
  ReachabilityMap::build(other_kin, coarse()).save(first.path);
  const ReachabilityMapLoad foreign = loadOrBuildReachabilityMap(kin, coarse(), dir.path.string());
  EXPECT_TRUE(foreign.built);
  EXPECT_NE(foreign.note.find("another configuration"), std::string::npos) << foreign.note;
  EXPECT_EQ(readAll(first.path), good);
}

TEST(ReachabilityMap, ConfigurationsGetTheirOwnKeyAndAMapIsNotUsedForOtherKinematics) {
  Gen3Params a, b;
  b.upper[1] = 2.0;
  EXPECT_NE(ReachabilityMap::key(a, coarse()), ReachabilityMap::key(b, coarse()));
  ReachabilityMapParams finer = coarse();
  finer.cell = 0.04;
  EXPECT_NE(ReachabilityMap::key(a, coarse()), ReachabilityMap::key(a, finer));
  ReachabilityMapParams threads = coarse();
  threads.threads = 2;
  EXPECT_EQ(ReachabilityMap::key(a, coarse()), ReachabilityMap::key(a, threads));
  Gen3Params moved = a;  // the base's placement does not change the map
  moved.world_from_base.translation() = Eigen::Vector3d(0, -0.5, 0);
  EXPECT_EQ(ReachabilityMap::key(a, coarse()), ReachabilityMap::key(moved, coarse()));

  auto kin_a = std::make_shared<const Gen3Kinematics>(a);
  auto kin_b = std::make_shared<const Gen3Kinematics>(b);
  auto map = std::make_shared<const ReachabilityMap>(ReachabilityMap::build(*kin_a, coarse()));
  EXPECT_NO_THROW(reachabilityPredicate(kin_a, map));
  EXPECT_THROW(reachabilityPredicate(kin_b, map), Error);

  Gen3Params limited;
  limited.lower[0] = -3.0;
  limited.upper[0] = 3.0;
  const Gen3Kinematics kin_limited(limited);
  EXPECT_THROW(ReachabilityMap::build(kin_limited, coarse()), Error);
  EXPECT_EQ(sharedReachabilityMap(kin_limited, coarse(), ""), nullptr);
}

TEST(ReachabilityMap, ReachWithTheMapCarriesExactSolutionsAndAgreesWithReach) {
  Gen3Params params;
  params.world_from_base.translation() = Eigen::Vector3d(0, -0.5, 0);
  const Gen3Kinematics kin(params);
  const ReachabilityMap map = ReachabilityMap::build(kin, coarse());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int agree = 0, reachable = 0;
  const int n = 60;
  for (int k = 0; k < n; ++k) {
    Grasp g;
    const Eigen::Vector3d approach = Eigen::Vector3d(u(rng), u(rng), -1.0).normalized();
    g.frame = graspFrame(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.05 + 0.1 * std::abs(u(rng))),
                         approach, approach.unitOrthogonal());
    const GraspReach exact = kin.reach(g);
    const GraspReach fast = reachWithMap(kin, map, g);
    agree += exact.reachable == fast.reachable;
    if (!fast.reachable) continue;
    ++reachable;
    EXPECT_TRUE(kin.withinLimits(fast.pre_grasp) && kin.withinLimits(fast.grasp));
    EXPECT_LT(positionError(kin.worldFromTcp(fast.grasp), g.frame), 2e-4);
    EXPECT_LT(rotationError(kin.worldFromTcp(fast.grasp), g.frame), 2e-3);
    const Pose pre = preGraspPose(g.frame, ReachParams{}.pre_grasp_distance);
    EXPECT_LT(positionError(kin.worldFromTcp(fast.pre_grasp), pre), 2e-4);
  }
  EXPECT_GT(reachable, 0);
  EXPECT_GE(agree, n - 3);  // the warm start may find a solution the plain search misses
}

}  // namespace
}  // namespace palpate::hw

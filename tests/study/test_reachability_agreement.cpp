// The reachability map in front of exact IK against exact IK alone, on the candidates of the
// simulated mug trial that tests/bench/bench_trial.cpp (BM_TrialSimRobot) times.
#include <iostream>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>

#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/reachability_map.h"
#include "palpate/study/method_steps.h"
#include "palpate/study/sim/sim_backend.h"
#include "palpate/study/study_definition.h"

namespace palpate::study {
namespace {

StudyDefinition mugStudy() {
  StudyDefinition def;
  def.title = "reachability agreement";
  def.trials_per_object = 1;
  ObjectSpec mug;
  mug.name = "mug";
  mug.abbreviation = "mug";
  mug.mesh = std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply";
  def.objects.push_back(mug);
  return def;
}

TEST(ReachabilityMapAgreement, TheMugTrialsCandidatesGetExactIksVerdicts) {
  const StudyDefinition def = mugStudy();
  const SimBackendParams params = simBackendParams(def);
  ASSERT_TRUE(params.method.reachability);
  SimTrialBackend backend(def, params);
  CaptureRequest req;
  req.object = &def.objects[0];
  req.base_from_object = objectPose(def, 0, 0);
  req.seed = 3;
  const CaptureResult cap = backend.capture(req);

  // The predicate methodPool used before the map (study/src/method_steps.cpp).
  auto kin = std::make_shared<const hw::Gen3Kinematics>(hw::Gen3Params{});
  const hw::ReachParams rp = methodReachParams(params.probe.pre_grasp_distance);
  // Every candidate the pool asks about, with exact IK's verdict (the pool then draws the same
  // batches as the trial without the map did).
  std::mutex mutex;
  std::vector<Grasp> candidates;
  std::vector<bool> exact;
  const ReachabilityFn recorder = [&](const Pose& base_from_grasp) {
    Grasp g;
    g.frame = base_from_grasp;
    Reachability r;
    r.reachable = kin->reach(g, rp).reachable;
    std::lock_guard<std::mutex> lock(mutex);
    candidates.push_back(g);
    exact.push_back(r.reachable);
    return r;
  };
  methodPoolWith(cap, params.method, params.hand, 5, recorder);
  ASSERT_GT(candidates.size(), 100u);

  const auto map = hw::sharedReachabilityMap(*kin, hw::ReachabilityMapParams{},
                                             hw::defaultReachabilityCacheDir());
  ASSERT_TRUE(map);
  std::size_t agree = 0, exact_reachable = 0, map_reachable = 0, wrongly_rejected = 0,
              found_by_warm_start = 0, rejected_without_ik = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Grasp& g = candidates[i];
    const Pose pre = hw::preGraspPose(g.frame, rp.pre_grasp_distance);
    const bool passes = map->mayReach(g.frame) && map->mayReach(pre);
    rejected_without_ik += !passes;
    const hw::GraspReach fast = hw::reachWithMap(*kin, *map, g, rp);
    exact_reachable += exact[i];
    map_reachable += fast.reachable;
    agree += fast.reachable == exact[i];
    if (exact[i] && !passes) ++wrongly_rejected;
    if (fast.reachable && !exact[i]) ++found_by_warm_start;
    if (!fast.reachable) continue;
    // Never reachable without exact solutions within the limits (the FK check of inverse).
    EXPECT_TRUE(kin->withinLimits(fast.pre_grasp) && kin->withinLimits(fast.grasp)) << i;
    EXPECT_LE(hw::positionError(kin->baseFromTcp(fast.grasp), g.frame), rp.ik.position_tolerance);
    EXPECT_LE(hw::rotationError(kin->baseFromTcp(fast.grasp), g.frame),
              rp.ik.orientation_tolerance);
    EXPECT_LE(hw::positionError(kin->baseFromTcp(fast.pre_grasp), pre), rp.ik.position_tolerance);
    EXPECT_LE(hw::rotationError(kin->baseFromTcp(fast.pre_grasp), pre),
              rp.ik.orientation_tolerance);
  }
  const std::size_t n = candidates.size();
  std::cout << "candidates " << n << ", exact IK reachable " << exact_reachable
            << ", with the map reachable " << map_reachable << ", agreement " << agree
            << ", rejected by the map without IK " << rejected_without_ik
            << ", wrongly rejected by the map " << wrongly_rejected
            << ", reachable only with the warm start " << found_by_warm_start << "\n";
  EXPECT_GE(static_cast<double>(agree), 0.99 * static_cast<double>(n));
  EXPECT_LE(static_cast<double>(wrongly_rejected), 0.01 * static_cast<double>(exact_reachable));
  // The map earns its place: it turns away most of what exact IK would have to fail on.
  EXPECT_GT(rejected_without_ik, (n - exact_reachable) / 2);
}

}  // namespace
}  // namespace palpate::study

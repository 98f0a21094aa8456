// One trial from capture to "ready for the subject" (docs/method.md "Budgets": <= 0.5 s on a 640 x
// 480 scene), stage by stage, on the bundled real scenes and on the simulated robot, and the whole
// chain's cost at 10k / 40k / 160k object points. Each run reports its stage times as counters;
// BENCHMARKS.md puts them beside the budgets.
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/saliency.h"
#include "palpate/core/scene.h"
#include "palpate/core/selection.h"
#include "palpate/core/tactile_poses.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/reachability_map.h"
#include "palpate/study/method_steps.h"
#include "palpate/study/sim/sim_backend.h"
#include "palpate/study/study_definition.h"

namespace {

using namespace palpate;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Saliency + poses + pool + selection on an object cloud in the base frame; returns n_a.
struct ChainTimes {
  double saliency = 0, pool = 0, selection = 0;
  std::size_t pool_size = 0, n_a = 0;
  // The points saliency ran on (docs/method.md "Adaptive density").
  std::size_t computed_points = 0;
  PoolDiagnostics pool_diag;  // the pool's own stage times and counts
};

ChainTimes methodChain(const Cloud& object, const PoolParams& pool_params,
                       const ReachabilityFn& reach = {}) {
  ChainTimes t;
  auto t0 = Clock::now();
  const SaliencyMap map = computeSaliency(object);
  const auto poses = tactilePoses(object, map);
  t.saliency = msSince(t0);
  t.computed_points = map.computed_points;
  t0 = Clock::now();
  const GraspPool pool =
      generateGraspPool(object, robotiqHandE(), pool_params, reach, &t.pool_diag);
  t.pool = msSince(t0);
  t.pool_size = pool.grasps.size();
  t0 = Clock::now();
  if (!poses.empty() && !pool.grasps.empty()) t.n_a = selectTactileGrasps(poses, pool).n_a();
  t.selection = msSince(t0);
  return t;
}

// A real 640 x 480 capture: scene preparation (table, crop, outliers, clusters), then the chain
// on the object of interest, levelled by its table plane (no camera pose is known for these).
void BM_TrialRealScene(benchmark::State& state, const std::string& file) {
  const LoadedCloud loaded = loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/" + file);
  double scene_ms = 0;
  ChainTimes c;
  std::size_t object_points = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const Scene scene = prepareScene(*loaded.cloud);
    scene_ms = msSince(t0);
    const Cloud& object = *scene.objects.at(scene.object_of_interest).cloud;
    object_points = object.size();
    PoolParams pp;
    pp.table_plane = scene.table_plane;
    c = methodChain(object, pp);
    benchmark::DoNotOptimize(c.n_a);
  }
  state.counters["scene_ms"] = scene_ms;
  state.counters["saliency_ms"] = c.saliency;
  state.counters["pool_ms"] = c.pool;
  state.counters["selection_ms"] = c.selection;
  state.counters["object_points"] = static_cast<double>(object_points);
  state.counters["pool"] = static_cast<double>(c.pool_size);
  state.counters["n_a"] = static_cast<double>(c.n_a);
}
BENCHMARK_CAPTURE(BM_TrialRealScene, pcl_mug,
                  std::string("pcl/table_scene_mug_stereo_textured.pcd"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrialRealScene, mosd_test0, std::string("mosd/test0.pcd"))
    ->Unit(benchmark::kMillisecond);

// The simulated robot's trial as the study runs it: ray-cast capture + scene, pool with Gen3
// reachability (the reachability map, then IK on the candidates it lets through), saliency +
// selection.
study::StudyDefinition mugStudy() {
  study::StudyDefinition def;
  def.title = "bench";
  def.trials_per_object = 1;
  study::ObjectSpec mug;
  mug.name = "mug";
  mug.abbreviation = "mug";
  mug.mesh = std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply";
  def.objects.push_back(mug);
  return def;
}

void BM_TrialSimRobot(benchmark::State& state) {
  const study::StudyDefinition def = mugStudy();
  auto params = study::simBackendParams(def);
  params.method.reachability = state.range(0) != 0;
  study::SimTrialBackend backend(def, params);
  study::CaptureRequest req;
  req.object = &def.objects[0];
  req.base_from_object = study::objectPose(def, 0, 0);
  req.seed = 3;
  if (params.method.reachability) {
    // The reachability map is built once per process (read from the cache folder after the
    // first process): obtained here, as the study's first trial does, so that the timed trials
    // are the ones after it. map_load_ms says what that first trial paid on top.
    const auto t0 = Clock::now();
    const hw::Gen3Kinematics kin;
    hw::sharedReachabilityMap(kin, hw::ReachabilityMapParams{}, hw::defaultReachabilityCacheDir());
    state.counters["map_load_ms"] = msSince(t0);
  }
  double capture_ms = 0, pool_ms = 0, select_ms = 0;
  std::size_t pool_size = 0, n_a = 0, points = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    const study::CaptureResult cap = backend.capture(req);
    capture_ms = msSince(t0);
    t0 = Clock::now();
    const GraspPool pool = backend.computePool(cap, 5);
    pool_ms = msSince(t0);
    t0 = Clock::now();
    const study::AlgorithmSelection sel = backend.selectAlgorithm(cap, pool);
    select_ms = msSince(t0);
    pool_size = pool.grasps.size();
    n_a = sel.grasp_ids.size();
    points = cap.cloud->size();
  }
  state.counters["capture_scene_ms"] = capture_ms;
  state.counters["pool_ms"] = pool_ms;
  state.counters["saliency_selection_ms"] = select_ms;
  state.counters["object_points"] = static_cast<double>(points);
  // Whether adaptive density thinned the simulated capture (outside the timed loop).
  const study::CaptureResult cap = backend.capture(req);
  state.counters["computed_points"] =
      static_cast<double>(computeSaliency(*cap.cloud).computed_points);
  state.counters["pool"] = static_cast<double>(pool_size);
  state.counters["n_a"] = static_cast<double>(n_a);
}
BENCHMARK(BM_TrialSimRobot)->ArgName("reachability")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The pool stage of BM_TrialSimRobot/reachability:1 alone, on the same capture: exact IK on every
// candidate (map:0, the predicate before the reachability map) against the map in front of it
// (map:1, what methodPool runs). candidates = the reachability calls, passed = those the map
// sent to IK.
void BM_PoolReachability(benchmark::State& state) {
  const study::StudyDefinition def = mugStudy();
  const auto params = study::simBackendParams(def);
  study::SimTrialBackend backend(def, params);
  study::CaptureRequest req;
  req.object = &def.objects[0];
  req.base_from_object = study::objectPose(def, 0, 0);
  req.seed = 3;
  const study::CaptureResult cap = backend.capture(req);
  auto kin = std::make_shared<const hw::Gen3Kinematics>();
  const hw::ReachParams rp = study::methodReachParams(params.probe.pre_grasp_distance);
  const auto map = hw::sharedReachabilityMap(*kin, hw::ReachabilityMapParams{},
                                             hw::defaultReachabilityCacheDir());
  const bool with_map = state.range(0) != 0;
  std::atomic<std::size_t> calls{0}, passed{0};
  const ReachabilityFn reach = [&](const Pose& base_from_grasp) {
    Grasp g;
    g.frame = base_from_grasp;
    ++calls;
    Reachability r;
    if (with_map) {
      passed +=
          map->mayReach(g.frame) && map->mayReach(hw::preGraspPose(g.frame, rp.pre_grasp_distance));
      r.reachable = hw::reachWithMap(*kin, *map, g, rp).reachable;
    } else {
      r.reachable = kin->reach(g, rp).reachable;
    }
    return r;
  };
  std::size_t pool_size = 0;
  for (auto _ : state) {
    calls = 0;
    passed = 0;
    pool_size = study::methodPoolWith(cap, params.method, params.hand, 5, reach).grasps.size();
  }
  state.counters["candidates"] = static_cast<double>(calls.load());
  state.counters["passed"] = static_cast<double>(with_map ? passed.load() : calls.load());
  state.counters["pool"] = static_cast<double>(pool_size);
}
BENCHMARK(BM_PoolReachability)
    ->ArgName("map")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The chain on the mug model sampled at n points (one side culled away, as a camera sees it).
void BM_ChainScaling(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  MeshSampling ms;
  ms.points = 2 * n;
  ms.seed = 1;
  const Mesh mesh = loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply");
  const CloudPtr all = sampleMesh(mesh, ms);
  Cloud object;
  float zmin = 1e9f;
  for (const auto& p : *all) zmin = std::min(zmin, p.z);
  for (auto p : *all) {
    if (p.normal_y < 0.0f || object.size() >= n) continue;  // the side facing -y
    p.z -= zmin;
    object.push_back(p);
  }
  ChainTimes c;
  for (auto _ : state) {
    c = methodChain(object, PoolParams{});
    benchmark::DoNotOptimize(c.n_a);
  }
  state.counters["points"] = static_cast<double>(object.size());
  state.counters["computed_points"] = static_cast<double>(c.computed_points);
  state.counters["saliency_ms"] = c.saliency;
  state.counters["pool_ms"] = c.pool;
  state.counters["selection_ms"] = c.selection;
  // The pool's stages (docs/method.md "Adaptive density": the coverage thins an oversampled cloud).
  state.counters["pool_prepare_ms"] = c.pool_diag.prepare_ms;
  state.counters["pool_candidates_ms"] = c.pool_diag.candidates_ms;
  state.counters["pool_ranking_ms"] = c.pool_diag.ranking_ms;
  state.counters["pool_coverage_ms"] = c.pool_diag.coverage_ms;
  state.counters["coverage_points"] = static_cast<double>(c.pool_diag.coverage_points);
  state.counters["pool_voxels"] = static_cast<double>(c.pool_diag.voxels);
  state.counters["pool"] = static_cast<double>(c.pool_size);
  state.counters["n_a"] = static_cast<double>(c.n_a);
}
BENCHMARK(BM_ChainScaling)->Arg(10000)->Arg(40000)->Arg(160000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

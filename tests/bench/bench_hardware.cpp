// Benchmarks of the hardware layer: the simulated camera's render, Gen3 IK, grasp reachability
// and one simulated probe.

#include <chrono>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "palpate/core/cloud_io.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/reachability_map.h"
#include "palpate/hardware/sim/sim_camera.h"
#include "palpate/hardware/sim/sim_rig.h"

namespace palpate::hw {
namespace {

std::shared_ptr<const MeshBvh> soupCan() {
  static const auto bvh = std::make_shared<const MeshBvh>(
      loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/005_tomato_soup_can.ply"));
  return bvh;
}

void BM_SimCameraSoupCan480x270(benchmark::State& state) {
  SimDepthCamera cam(soupCan(), makeManualClock());
  cam.bringUp();
  Capture cap;
  for (auto _ : state) {
    cam.capture(cap);
    benchmark::DoNotOptimize(cap.cloud->points.data());
  }
  state.counters["pixels"] = 480 * 270;
}
BENCHMARK(BM_SimCameraSoupCan480x270)->Unit(benchmark::kMillisecond);

void BM_MeshBvhBuildSoupCan(benchmark::State& state) {
  const Mesh mesh = soupCan()->mesh();
  for (auto _ : state) {
    MeshBvh bvh(mesh);
    benchmark::DoNotOptimize(bvh.triangles());
  }
}
BENCHMARK(BM_MeshBvhBuildSoupCan)->Unit(benchmark::kMillisecond);

void BM_Gen3InverseKinematics(benchmark::State& state) {
  const Gen3Kinematics kin;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Pose> targets;
  for (int i = 0; i < 64; ++i) {
    JointVector q;
    for (int j = 0; j < kGen3Joints; ++j) q[j] = 0.9 * u(rng) * (j % 2 ? 2.0 : M_PI);
    targets.push_back(kin.baseFromTcp(q));
  }
  std::size_t i = 0, solved = 0;
  for (auto _ : state) {
    solved += kin.inverse(targets[i++ % targets.size()], Gen3Kinematics::home()).has_value();
  }
  state.counters["solved"] = benchmark::Counter(static_cast<double>(solved) / state.iterations());
}
BENCHMARK(BM_Gen3InverseKinematics)->Unit(benchmark::kMicrosecond);

void BM_GraspReachTopDown(benchmark::State& state) {
  const Gen3Kinematics kin(SimRigParams::defaultKinematics());
  Grasp g;
  g.frame = graspFrame(Eigen::Vector3d(0.05, 0.02, 0.06), -Eigen::Vector3d::UnitZ(),
                       Eigen::Vector3d::UnitX());
  for (auto _ : state) benchmark::DoNotOptimize(kin.reach(g).reachable);
}
BENCHMARK(BM_GraspReachTopDown)->Unit(benchmark::kMicrosecond);

// The reachability map with its default parameters: the build (once per configuration), its file
// and reading it back (every later process).
void BM_ReachabilityMapBuild(benchmark::State& state) {
  const Gen3Kinematics kin;
  const std::string path =
      (std::filesystem::temp_directory_path() / "palpate_bench_reach_map.bin").string();
  std::size_t marked = 0, bins = 0;
  for (auto _ : state) {
    const ReachabilityMap map = ReachabilityMap::build(kin);
    marked = map.markedBins();
    bins = map.bins();
    map.save(path);
  }
  state.counters["bins"] = static_cast<double>(bins);
  state.counters["marked"] = static_cast<double>(marked);
  state.counters["file_bytes"] = static_cast<double>(std::filesystem::file_size(path));
  const auto t0 = std::chrono::steady_clock::now();
  const auto loaded = ReachabilityMap::load(path, ReachabilityMap::key(kin.params(), {}));
  state.counters["load_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  state.counters["loaded"] = loaded.has_value();
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReachabilityMapBuild)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GraspReachTopDownWithMap(benchmark::State& state) {
  const Gen3Kinematics kin(SimRigParams::defaultKinematics());
  const auto map = sharedReachabilityMap(kin, {}, defaultReachabilityCacheDir());
  Grasp g;
  g.frame = graspFrame(Eigen::Vector3d(0.05, 0.02, 0.06), -Eigen::Vector3d::UnitZ(),
                       Eigen::Vector3d::UnitX());
  for (auto _ : state) benchmark::DoNotOptimize(reachWithMap(kin, *map, g).reachable);
}
BENCHMARK(BM_GraspReachTopDownWithMap)->Unit(benchmark::kMicrosecond);

Mesh box() {
  Mesh m;
  m.vertices = {{-0.02f, -0.03f, 0},  {0.02f, -0.03f, 0},     {0.02f, 0.03f, 0},
                {-0.02f, 0.03f, 0},   {-0.02f, -0.03f, 0.1f}, {0.02f, -0.03f, 0.1f},
                {0.02f, 0.03f, 0.1f}, {-0.02f, 0.03f, 0.1f}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

void BM_SimProbeBox(benchmark::State& state) {
  const auto bvh = std::make_shared<const MeshBvh>(box());
  Grasp g;
  g.width = 0.04;
  g.frame =
      graspFrame(Eigen::Vector3d(0, 0, 0.075), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  for (auto _ : state) {
    SimRig rig = makeSimRig(bvh);
    benchmark::DoNotOptimize(probeGrasp(rig.devices(), g).outcome);
  }
}
BENCHMARK(BM_SimProbeBox)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace palpate::hw

BENCHMARK_MAIN();

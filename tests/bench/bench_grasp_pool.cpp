// Grasp pool speed (docs/method.md "Budgets"): GPD's krylon.pcd with 500 samples x 8 orientations on
// 2 threads (budget 0.2 s with all checks; GPD's candidate stage took 1.18 s here), every bundled
// object, and 10k / 40k / 160k points with the growth exponent.
//
//   build/default/tests/bench/bench_grasp_pool
//   /usr/bin/time -v build/default/tests/bench/bench_grasp_pool --benchmark_filter=Krylon  (memory)

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "palpate/core/cloud_io.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/scene.h"

namespace {

using namespace palpate;

void placeOnTable(Cloud& cloud) {
  float zmin = INFINITY;
  for (const PointT& p : cloud) zmin = std::min(zmin, p.z);
  for (PointT& p : cloud) p.z -= zmin;
}

PoolParams benchParams() {
  PoolParams p;
  p.samples = 500;  // GPD's tutorial setting
  p.orientations = 8;
  p.min_grasps = 0;  // one batch: the same work as GPD's candidate stage
  p.threads = 2;
  return p;
}

void report(benchmark::State& state, const GraspPool& pool, std::size_t points) {
  state.counters["points"] = static_cast<double>(points);
  state.counters["sampled"] = static_cast<double>(pool.stats.sampled);
  state.counters["feasible"] = static_cast<double>(pool.stats.feasible);
  state.counters["kept"] = static_cast<double>(pool.stats.kept);
}

// Arg: OpenMP threads (2 = the budget's setting; 1 shows the single-core cost as CPU time).
void BM_KrylonPool(benchmark::State& state) {
  CloudPtr cloud = loadCloud(std::string(PALPATE_TEST_DATA) + "/krylon.pcd").cloud;
  placeOnTable(*cloud);
  PoolParams params = benchParams();
  params.threads = static_cast<int>(state.range(0));
  GraspPool pool;
  for (auto _ : state) {
    pool = generateGraspPool(*cloud, {}, params);
    benchmark::DoNotOptimize(pool.grasps.data());
  }
  report(state, pool, cloud->size());
}
BENCHMARK(BM_KrylonPool)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

const char* kYcb[] = {"002_master_chef_can", "003_cracker_box",   "005_tomato_soup_can",
                      "006_mustard_bottle",  "007_tuna_fish_can", "013_apple",
                      "021_bleach_cleanser", "025_mug",           "053_mini_soccer_ball",
                      "056_tennis_ball",     "061_foam_brick",    "065-a_cups"};

void BM_YcbObject(benchmark::State& state) {
  const std::string name = kYcb[state.range(0)];
  CloudPtr cloud = loadCloud(std::string(PALPATE_SAMPLES) + "/objects/ycb/" + name + ".ply").cloud;
  placeOnTable(*cloud);
  GraspPool pool;
  for (auto _ : state) {
    pool = generateGraspPool(*cloud, {}, benchParams());
    benchmark::DoNotOptimize(pool.grasps.data());
  }
  state.SetLabel(name);
  report(state, pool, cloud->size());
}
BENCHMARK(BM_YcbObject)->DenseRange(0, 11)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SceneObject(benchmark::State& state) {
  const char* files[] = {"realsense/mustard.pcd", "realsense/red_mug.pcd",
                         "pcl/table_scene_mug_stereo_textured.pcd"};
  const std::string file = files[state.range(0)];
  const Scene scene =
      prepareScene(*loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/" + file).cloud);
  const Cloud& object = *scene.objects.at(scene.object_of_interest).cloud;
  GraspPool pool;
  for (auto _ : state) {
    pool = generateGraspPool(object, {}, benchParams());
    benchmark::DoNotOptimize(pool.grasps.data());
  }
  state.SetLabel(file);
  report(state, pool, object.size());
}
BENCHMARK(BM_SceneObject)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

std::map<long, double>& scalingTimes() {
  static std::map<long, double> times;
  return times;
}

// The mustard bottle sampled at 10k, 40k and 160k points (the same surface, denser).
void BM_Points(benchmark::State& state) {
  const Mesh mesh = loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/006_mustard_bottle.ply");
  MeshSampling sampling;
  sampling.points = static_cast<std::size_t>(state.range(0));
  CloudPtr cloud = sampleMesh(mesh, sampling);
  placeOnTable(*cloud);
  GraspPool pool;
  double best = INFINITY;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    pool = generateGraspPool(*cloud, {}, benchParams());
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(pool.grasps.data());
  }
  scalingTimes()[state.range(0)] = best;
  report(state, pool, cloud->size());
}
BENCHMARK(BM_Points)
    ->Arg(10000)
    ->Arg(40000)
    ->Arg(160000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const auto& t = scalingTimes();
  if (t.count(10000) && t.count(160000)) {
    // Growth exponent k in time ~ points^k, from the fastest run at each size.
    const double k = std::log(t.at(160000) / t.at(10000)) / std::log(16.0);
    std::printf("grasp pool growth exponent 10k -> 160k points: %.3f (%.1f ms -> %.1f ms)\n", k,
                1e3 * t.at(10000), 1e3 * t.at(160000));
    if (t.count(40000)) {
      std::printf("  10k -> 40k: %.3f, 40k -> 160k: %.3f\n",
                  std::log(t.at(40000) / t.at(10000)) / std::log(4.0),
                  std::log(t.at(160000) / t.at(40000)) / std::log(4.0));
    }
  }
  return 0;
}

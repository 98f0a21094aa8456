// Scene preparation on the bundled captures (docs/method.md budget: capture -> ready for the subject
// <= 0.5 s on a 640 x 480 scene, of which segmentation is the first stage).

#include <iterator>
#include <string>

#include <benchmark/benchmark.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/scene.h"

namespace {

const char* kScenes[] = {"mosd/test0.pcd",        "mosd/test31.pcd",
                         "mosd/test34.pcd",       "mosd/test43.pcd",
                         "pcl/table_scene_mug_stereo_textured.pcd",
                         "realsense/mustard.pcd", "realsense/red_mug.pcd"};
constexpr int kLastScene = static_cast<int>(std::size(kScenes)) - 1;

std::string scenePath(int i) { return std::string(PALPATE_SAMPLES) + "/scenes/" + kScenes[i]; }

void BM_LoadScene(benchmark::State& state) {
  const std::string path = scenePath(static_cast<int>(state.range(0)));
  state.SetLabel(kScenes[state.range(0)]);
  for (auto _ : state) benchmark::DoNotOptimize(palpate::loadCloud(path));
}

// Second argument: 1 = the default convexity cut, 0 = Euclidean clusters only.
void BM_PrepareScene(benchmark::State& state) {
  const auto loaded = palpate::loadCloud(scenePath(static_cast<int>(state.range(0))));
  palpate::ScenePrep params;
  if (state.range(1) == 0) params.segmentation = palpate::ScenePrep::Segmentation::kEuclidean;
  state.SetLabel(std::string(kScenes[state.range(0)]) +
                 (state.range(1) == 0 ? " euclidean" : " convexity"));
  palpate::Scene scene;
  for (auto _ : state) {
    scene = palpate::prepareScene(*loaded.cloud, params);
    benchmark::DoNotOptimize(scene);
  }
  state.counters["objects"] = static_cast<double>(scene.objects.size());
  state.counters["plane_ms"] = scene.timings.plane_ms;
  state.counters["crop_ms"] = scene.timings.crop_ms;
  state.counters["sor_ms"] = scene.timings.outliers_ms;
  state.counters["cluster_ms"] = scene.timings.clustering_ms;
  state.counters["convexity_ms"] = scene.timings.convexity_ms;
}

BENCHMARK(BM_LoadScene)->DenseRange(0, kLastScene)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrepareScene)
    ->ArgsProduct({benchmark::CreateDenseRange(0, kLastScene, 1), {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

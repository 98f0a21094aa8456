// Scene preparation on the bundled captures (docs/method.md budget: capture -> ready for the subject
// <= 0.5 s on a 640 x 480 scene, of which segmentation is the first stage).

#include <benchmark/benchmark.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/scene.h"

namespace {

const char* kScenes[] = {"mosd/test0.pcd", "mosd/test34.pcd",
                         "pcl/table_scene_mug_stereo_textured.pcd", "realsense/mustard.pcd",
                         "realsense/red_mug.pcd"};

std::string scenePath(int i) { return std::string(PALPATE_SAMPLES) + "/scenes/" + kScenes[i]; }

void BM_LoadScene(benchmark::State& state) {
  const std::string path = scenePath(static_cast<int>(state.range(0)));
  state.SetLabel(kScenes[state.range(0)]);
  for (auto _ : state) benchmark::DoNotOptimize(palpate::loadCloud(path));
}

void BM_PrepareScene(benchmark::State& state) {
  const auto loaded = palpate::loadCloud(scenePath(static_cast<int>(state.range(0))));
  state.SetLabel(kScenes[state.range(0)]);
  palpate::Scene scene;
  for (auto _ : state) {
    scene = palpate::prepareScene(*loaded.cloud);
    benchmark::DoNotOptimize(scene);
  }
  state.counters["objects"] = static_cast<double>(scene.objects.size());
  state.counters["plane_ms"] = scene.timings.plane_ms;
  state.counters["crop_ms"] = scene.timings.crop_ms;
  state.counters["sor_ms"] = scene.timings.outliers_ms;
  state.counters["cluster_ms"] = scene.timings.clustering_ms;
}

BENCHMARK(BM_LoadScene)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrepareScene)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

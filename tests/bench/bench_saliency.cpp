// Saliency stage benchmarks (docs/method.md "Budgets"): the whole stage on a 20k-point object, our
// supervoxels against PCL's SupervoxelClustering on the same points and resolutions, and the
// growth of the cost from 10k to 160k points.
//
//   build/default/tests/bench/bench_saliency --benchmark_min_time=0.5
//
// After the runs it prints the supervoxel ratio (ours / PCL) and the scaling exponent.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/saliency.h"
#include "palpate/core/supervoxels.h"
#include "palpate/core/tactile_poses.h"

namespace {

using palpate::Cloud;
using palpate::CloudPtr;

// The YCB cracker box (a real scan with texture colours), sampled by area to n points.
CloudPtr boxCloud(std::size_t n) {
  static std::map<std::size_t, CloudPtr> cache;
  auto& c = cache[n];
  if (!c) {
    palpate::LoadOptions opt;
    opt.mesh_samples = n;
    opt.seed = 7;
    c = palpate::loadCloud(std::string(PALPATE_SAMPLES) + "/objects/ycb/003_cracker_box.ply", opt)
            .cloud;
  }
  return c;
}

CloudPtr milkCloud() {
  static CloudPtr c = palpate::loadCloud(std::string(PALPATE_TEST_DATA) + "/milk_color.pcd").cloud;
  return c;
}

std::map<std::string, double> g_best_ms;  // best time per named run, for the summary

void record(const std::string& name, double ms) {
  auto it = g_best_ms.find(name);
  if (it == g_best_ms.end() || ms < it->second) g_best_ms[name] = ms;
}

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

void runStage(benchmark::State& state, const Cloud& cloud, const std::string& name) {
  palpate::SaliencyMap map;
  std::size_t poses = 0;
  palpate::SaliencyTimings best;
  best.total = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    map = palpate::computeSaliency(cloud);
    poses = palpate::tactilePoses(cloud, map).size();
    const double ms = msSince(t0);
    record(name, ms);
    if (map.timings.total < best.total) best = map.timings;
    benchmark::DoNotOptimize(poses);
  }
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["regions"] = static_cast<double>(map.regions.regions.size());
  state.counters["supervoxels"] = static_cast<double>(map.supervoxels.supervoxels.size());
  state.counters["poses"] = static_cast<double>(poses);
  state.counters["knn_ms"] = best.neighbours;
  state.counters["normals_ms"] = best.normals;
  state.counters["grow_ms"] = best.regions + best.areas;
  state.counters["voxels_ms"] = best.voxels;
  state.counters["fpfh_ms"] = best.fpfh;
  state.counters["cluster_ms"] = best.supervoxels;
  state.counters["saliency_ms"] = best.saliency;
}

void BM_SaliencyStage_Box20k(benchmark::State& state) {
  runStage(state, *boxCloud(20000), "stage20k");
}
BENCHMARK(BM_SaliencyStage_Box20k)->Unit(benchmark::kMillisecond);

void BM_SaliencyStage_Milk(benchmark::State& state) { runStage(state, *milkCloud(), "milk"); }
BENCHMARK(BM_SaliencyStage_Milk)->Unit(benchmark::kMillisecond);

// The shared k = 50 neighbour table alone (our grid search) against PCL's k-d tree.
void BM_NeighbourTable_Milk(benchmark::State& state) {
  const Cloud& cloud = *milkCloud();
  for (auto _ : state) benchmark::DoNotOptimize(palpate::nearestNeighbours(cloud, 50, 30).k);
}
BENCHMARK(BM_NeighbourTable_Milk)->Unit(benchmark::kMillisecond);

void BM_KdTreeFlann50_Milk(benchmark::State& state) {
  const CloudPtr cloud = milkCloud();
  for (auto _ : state) {
    pcl::KdTreeFLANN<palpate::PointT> tree;
    tree.setInputCloud(cloud);
    pcl::Indices idx;
    std::vector<float> d2;
    std::size_t sum = 0;
    for (const auto& p : *cloud) sum += tree.nearestKSearch(p, 50, idx, d2);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_KdTreeFlann50_Milk)->Unit(benchmark::kMillisecond);

void BM_SaliencyScaling(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  runStage(state, *boxCloud(n), "scale" + std::to_string(n));
}
BENCHMARK(BM_SaliencyScaling)->Arg(10000)->Arg(40000)->Arg(160000)->Unit(benchmark::kMillisecond);

// Supervoxels only, on the large regions of the same cloud: ours (voxels + FPFH + clustering +
// 2 refinements) and PCL's SupervoxelClustering (voxels + its normals + clustering + 2
// refinements) on exactly those points, with the same voxel and seed resolutions.
struct SupervoxelInput {
  CloudPtr cloud;
  palpate::SaliencyMap map;
  std::vector<std::vector<int>> large;
  pcl::PointCloud<pcl::PointXYZRGBA>::Ptr pcl_points;
};

const SupervoxelInput& supervoxelInput(const std::string& which) {
  static std::map<std::string, SupervoxelInput> cache;
  SupervoxelInput& in = cache[which];
  if (!in.cloud) {
    in.cloud = which == "milk" ? milkCloud() : boxCloud(20000);
    in.map = palpate::computeSaliency(*in.cloud);
    in.pcl_points.reset(new pcl::PointCloud<pcl::PointXYZRGBA>);
    for (const auto& r : in.map.regions.regions) {
      if (!r.large) continue;
      in.large.push_back(r.indices);
      for (int i : r.indices) {
        const auto& p = (*in.cloud)[i];
        pcl::PointXYZRGBA q;
        q.x = p.x;
        q.y = p.y;
        q.z = p.z;
        q.r = p.r;
        q.g = p.g;
        q.b = p.b;
        q.a = 255;
        in.pcl_points->push_back(q);
      }
    }
  }
  return in;
}

void BM_Supervoxels_Ours(benchmark::State& state, const std::string& which) {
  const SupervoxelInput& in = supervoxelInput(which);
  std::size_t count = 0;
  double vox = 1e30, fpfh = 1e30, clu = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const palpate::Supervoxels sv = palpate::computeSupervoxels(*in.cloud, in.map.normals.normal,
                                                                in.large, in.map.normals.centroid);
    record("ours_" + which, msSince(t0));
    count = sv.supervoxels.size();
    vox = std::min(vox, sv.voxels_ms);
    fpfh = std::min(fpfh, sv.fpfh_ms);
    clu = std::min(clu, sv.clustering_ms);
    benchmark::DoNotOptimize(count);
  }
  state.counters["voxels_ms"] = vox;
  state.counters["fpfh_ms"] = fpfh;
  state.counters["cluster_ms"] = clu;
  state.counters["supervoxels"] = static_cast<double>(count);
  state.counters["points"] = static_cast<double>(in.pcl_points->size());
}
BENCHMARK_CAPTURE(BM_Supervoxels_Ours, box20k, std::string("box"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Supervoxels_Ours, milk, std::string("milk"))->Unit(benchmark::kMillisecond);

void BM_Supervoxels_Pcl(benchmark::State& state, const std::string& which) {
  const SupervoxelInput& in = supervoxelInput(which);
  const palpate::SupervoxelParams p;
  std::size_t count = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    pcl::SupervoxelClustering<pcl::PointXYZRGBA> svc(static_cast<float>(p.voxel_resolution),
                                                     static_cast<float>(p.seed_resolution));
    svc.setUseSingleCameraTransform(false);  // base-frame clouds: no depth-dependent voxels
    svc.setInputCloud(in.pcl_points);
    svc.setColorImportance(static_cast<float>(p.color_weight));
    svc.setSpatialImportance(static_cast<float>(p.spatial_weight));
    svc.setNormalImportance(static_cast<float>(p.fpfh_weight));
    std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZRGBA>::Ptr> clusters;
    svc.extract(clusters);
    svc.refineSupervoxels(p.refinement_passes, clusters);
    record("pcl_" + which, msSince(t0));
    count = clusters.size();
    benchmark::DoNotOptimize(count);
  }
  state.counters["supervoxels"] = static_cast<double>(count);
  state.counters["points"] = static_cast<double>(in.pcl_points->size());
}
BENCHMARK_CAPTURE(BM_Supervoxels_Pcl, box20k, std::string("box"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Supervoxels_Pcl, milk, std::string("milk"))->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  auto has = [](const char* k) { return g_best_ms.count(k) > 0; };
  std::printf("\nsummary (best wall time per run, ms):\n");
  if (has("stage20k"))
    std::printf("  saliency + poses, 20k-point box: %.1f ms (budget 100)\n", g_best_ms["stage20k"]);
  for (const char* w : {"box", "milk"}) {
    const std::string o = std::string("ours_") + w, q = std::string("pcl_") + w;
    if (g_best_ms.count(o) && g_best_ms.count(q)) {
      std::printf("  supervoxels on %s: ours %.2f ms, PCL %.2f ms, ratio %.2fx (budget <= 1.0x)\n",
                  w, g_best_ms[o], g_best_ms[q], g_best_ms[o] / g_best_ms[q]);
    }
  }
  if (has("scale10000") && has("scale160000")) {
    const double e = std::log(g_best_ms["scale160000"] / g_best_ms["scale10000"]) / std::log(16.0);
    std::printf("  scaling 10k -> 40k -> 160k: %.1f, %.1f, %.1f ms; exponent %.2f\n",
                g_best_ms["scale10000"], has("scale40000") ? g_best_ms["scale40000"] : NAN,
                g_best_ms["scale160000"], e);
  }
  return 0;
}

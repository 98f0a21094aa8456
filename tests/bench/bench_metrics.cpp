// Selection, tactile descriptor and GLCM entropy costs.
// Run: build/default/tests/bench/bench_metrics

#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "palpate/core/glcm.h"
#include "palpate/core/selection.h"
#include "palpate/core/tactile_descriptor.h"

namespace {

using namespace palpate;

Pose randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1), q(-1.0, 1.0);
  Pose p = Pose::Identity();
  p.linear() = Eigen::Quaterniond(q(rng), q(rng), q(rng), q(rng)).normalized().toRotationMatrix();
  p.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

void BM_Selection(benchmark::State& state) {
  std::mt19937_64 rng(1);
  GraspPool pool;
  for (int i = 0; i < state.range(0); ++i) {
    Grasp g;
    g.id = i;
    g.frame = randomPose(rng);
    pool.grasps.push_back(g);
  }
  std::vector<TactilePose> poses;
  for (int i = 0; i < 60; ++i) {
    TactilePose t;
    t.id = i;
    t.frame = randomPose(rng);
    t.radius = 0.03;
    poses.push_back(t);
  }
  for (auto _ : state) benchmark::DoNotOptimize(selectTactileGrasps(poses, pool));
  state.SetLabel("60 tactile poses");
}
BENCHMARK(BM_Selection)->Arg(250)->Arg(1000)->Arg(4000)->Unit(benchmark::kMicrosecond);

ProbeObservation ridgedProbe() {
  const PadGeometry g;
  ProbeObservation p;
  for (auto& pad : p.pads) {
    pad.pressure_kpa = Eigen::MatrixXd::Zero(g.rows, g.cols);
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const Eigen::Vector2d xy = g.taxelCentre(r, c);
        const double z = 0.0005 + 0.0005 * std::cos(2 * M_PI * xy.x() / 0.015);
        pad.contact_points.emplace_back(xy.x(), xy.y(), z);
        pad.pressure_kpa(r, c) = 20000.0 * z;
      }
  }
  return p;
}

void BM_TactileDescriptor(benchmark::State& state) {
  const ProbeObservation p = ridgedProbe();
  for (auto _ : state) benchmark::DoNotOptimize(computeTactileDescriptor(p));
  state.SetLabel("2 pads x 180 contact points, fit + 20x20 grid + VFH");
}
BENCHMARK(BM_TactileDescriptor)->Unit(benchmark::kMicrosecond);

void BM_ProbeEntropy(benchmark::State& state) {
  const ProbeObservation p = ridgedProbe();
  for (auto _ : state) benchmark::DoNotOptimize(probeEntropy(p));
}
BENCHMARK(BM_ProbeEntropy)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// The annotation brush's feedback per mouse move (docs/method.md "Annotation task"): on a 20k-point
// cloud, the points under the brush (projection, facing and depth test) and the label update, as
// AnnotationBrush does on every move; and the occluder it tests against, rebuilt when the camera
// moves. Drawing the recoloured points is the 3D view's cost, measured by bench_picking's frames.
// Run: build/default/tests/bench/bench_annotation_brush

#include <benchmark/benchmark.h>

#include "../common/saliency_shapes.h"
#include "palpate/widgets/annotation_brush.h"

namespace {

using namespace palpate;
using namespace palpate::widgets;

// A perspective camera 0.4 m in front of a 60 mm sphere, 1280 x 1024 px (the Xvfb screen).
ViewProjection view() {
  ViewProjection v;
  v.width = 1280;
  v.height = 1024;
  const double f = 1.0 / std::tan(0.5 * 30.0 * M_PI / 180.0), n = 0.05, far = 2.0;
  Eigen::Matrix4d proj = Eigen::Matrix4d::Zero();
  proj(0, 0) = f * v.height / v.width;
  proj(1, 1) = f;
  proj(2, 2) = (far + n) / (n - far);
  proj(2, 3) = 2 * far * n / (n - far);
  proj(3, 2) = -1;
  Eigen::Matrix4d eye = Eigen::Matrix4d::Identity();
  eye(2, 3) = -0.4;  // the camera at z = +0.4 looking down -z
  v.world_to_eye = eye;
  v.world_to_ndc = proj * eye;
  return v;
}

void BM_BrushMove(benchmark::State& state) {
  const Cloud cloud = test::shapeSphere(0.06, static_cast<int>(state.range(0)));
  const ViewProjection v = view();
  const DepthOccluder occluder(cloud, v, 3.0, 0.003);
  AnnotationBrush brush(cloud.size());
  double x = 560;
  for (auto _ : state) {
    const std::vector<int> under =
        pointsUnderBrush(cloud, v, occluder, Eigen::Vector2d(x, 512), 25.0);
    benchmark::DoNotOptimize(brush.apply(under));
    x = x > 720 ? 560 : x + 3;  // a stroke across the object
  }
}
BENCHMARK(BM_BrushMove)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_BrushOccluder(benchmark::State& state) {
  const Cloud cloud = test::shapeSphere(0.06, static_cast<int>(state.range(0)));
  const ViewProjection v = view();
  for (auto _ : state) {
    DepthOccluder occluder(cloud, v, 3.0, 0.003);
    benchmark::DoNotOptimize(occluder.empty());
  }
}
BENCHMARK(BM_BrushOccluder)->Arg(20000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// The annotation brush's feedback per mouse move (docs/method.md "Annotation task"): on a 20k-point
// cloud, the points under the brush (projection, facing and depth test) and the label update, as
// AnnotationBrush does on every move; and the occluder it tests against, rebuilt when the camera
// moves. BM_LiveBrushMove is the whole feedback in the live widget: one mouse move with the left
// button held over a 20k-point object in a 1280 x 800 CloudView with the AnnotationTool (the
// points under the brush's segment, the painted points' actor rebuilt, the brush circle moved and
// the frame rendered), arg 0 a sphere drawn as splats, 1 an organized dome drawn as a surface.
// Run: xvfb-run -a -s "-screen 0 1280x1024x24" build/default/tests/bench/bench_annotation_brush

#include <chrono>

#include <benchmark/benchmark.h>
#include <QApplication>
#include <QMouseEvent>
#include <QTest>

#include "../common/saliency_shapes.h"
#include "palpate/widgets/annotation_brush.h"
#include "palpate/widgets/annotation_tool.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/grasp_list_model.h"
#include "qt_bench.h"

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

void BM_LiveBrushMove(benchmark::State& state) {
  if (palpate::bench::skippedWithoutGl(state)) return;
  GraspListModel model;
  CloudView view(&model);
  view.resize(1280, 800);
  view.show();
  (void)QTest::qWaitForWindowExposed(&view);
  const CloudPtr cloud = state.range(0) == 0
                             ? std::make_shared<Cloud>(test::shapeSphere(0.06, 20000))
                             : test::organizedDome(142, 142);
  view.setCloud(cloud);
  view.setStandardView(StandardView::kTop);
  AnnotationTool tool(&view);
  tool.begin();
  tool.setRadius(25.0);
  QWidget* w = view.renderWidget();
  const QPointF centre(w->width() / 2.0, w->height() / 2.0);
  QMouseEvent press(QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton, {});
  QApplication::sendEvent(w, &press);
  double dx = 0;
  for (auto _ : state) {
    // A stroke back and forth across the object, 3 px per move; the frame is rendered in it.
    dx = dx > 240 ? -240 : dx + 3;
    QMouseEvent move(QEvent::MouseMove, centre + QPointF(dx, 0.3 * dx), Qt::NoButton,
                     Qt::LeftButton, {});
    QApplication::sendEvent(w, &move);
  }
  QMouseEvent release(QEvent::MouseButtonRelease, centre, Qt::LeftButton, Qt::NoButton, {});
  QApplication::sendEvent(w, &release);
  // The frame alone (what the move costs beyond the brush): the mean of 50 renders.
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 50; ++k) view.render();
  state.counters["frame_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      50.0;
  state.counters["points"] = static_cast<double>(cloud->size());
  state.counters["painted"] = static_cast<double>(tool.painted());
  state.counters["triangles"] = static_cast<double>(view.scene()->surfaceTriangles());
}
BENCHMARK(BM_LiveBrushMove)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(200)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) { return palpate::bench::runQtBenchmarks(argc, argv); }

// Pick latency and frame time with 500 grasp markers in view (docs/subject_view.md; budgets: a
// pick answers in <= 50 ms, a frame of the subject view with 20k points and 500 grasps <= 33 ms).
//   BM_PickSearch: the screen-space nearest-marker search alone (every marker sampled and
//     projected), no GL; /1 with the z-test against the object's depth buffer.
//   BM_OccluderBuild: the object's depth buffer for the z-test (done once per camera change).
//   BM_SubjectFrame: one frame of the subject view while rotating (the camera turns 1 degree per
//     frame; 20 grasps picked, so 20 outlines); /0 without, /1 with eye-dome lighting.
//   BM_ClickToModel: a synthetic click on the 3D view -> pick -> QUndoCommand on the model ->
//     glyph layer rebuilt (no frame drawn).
//   BM_ClickToFrame: the same plus rendering the new frame (needs an X display, e.g. Xvfb;
//     Mesa's software renderer here, so this measures the CPU rasterizer, not a GPU).
//   BM_SubjectDrag: the live widget while the subject rotates the object: one iteration is one
//     drag (press, 12 mouse moves, release, each move waited on until its frame is drawn); the
//     counters are the median interval between frames over all drags and its frames/s. A 20k-point
//     object with 500 grasps and 20 picks: /0 an unorganized sphere (splats), /1 an organized
//     capture (triangles over its grid). Budget: >= 30 frames/s (docs/subject_view.md).

#include <algorithm>
#include <chrono>

#include <benchmark/benchmark.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <QApplication>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QTest>

#include "../common/saliency_shapes.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/subject_selection.h"
#include "qt_bench.h"

namespace {

using namespace palpate;
using namespace palpate::widgets;

CloudPtr sphere(std::size_t n) {
  auto cloud = std::make_shared<Cloud>();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1.0 - z * z), t = golden * static_cast<double>(i);
    PointT p;
    p.x = static_cast<float>(0.05 * r * std::cos(t));
    p.y = static_cast<float>(0.05 * r * std::sin(t));
    p.z = static_cast<float>(0.05 + 0.05 * z);
    p.normal_x = p.x / 0.05f;
    p.normal_y = p.y / 0.05f;
    p.normal_z = (p.z - 0.05f) / 0.05f;
    p.r = p.g = p.b = 180;
    cloud->push_back(p);
  }
  return cloud;
}

void BM_PickSearch(benchmark::State& state) {
  const CloudPtr cloud = sphere(20000);
  const GraspPool pool = syntheticGlyphPool(*cloud, 500, 1);
  ScreenPicker picker;
  std::vector<GlyphShape> shapes;
  for (const Grasp& g : pool.grasps) shapes.push_back(gripperGlyph(g));
  picker.setGlyphs(shapes);
  // A perspective camera 0.4 m away looking at the sphere, 1280 x 800 px.
  ViewProjection view;
  view.width = 1280;
  view.height = 800;
  const double f = 1.0 / std::tan(15.0 * M_PI / 180.0), aspect = 1.6, n = 0.1, fa = 1.0;
  Eigen::Matrix4d proj;
  proj << f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa), 0, 0,
      -1, 0;
  // Camera at +y 0.4 m looking along -y, Z up: rows are the camera's right (-x), up (z) and
  // back (+y) axes; OpenGL cameras look along their -z, so the sphere is in front.
  Eigen::Matrix4d look = Eigen::Matrix4d::Identity();
  look.block<3, 3>(0, 0) << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  look.block<3, 1>(0, 3) = -look.block<3, 3>(0, 0) * Eigen::Vector3d(0, 0.4, 0.05);
  view.world_to_ndc = proj * look;
  view.world_to_eye = look;
  const DepthOccluder occ(*cloud, view, 3.0, 0.004);
  const bool occluded = state.range(0) != 0;
  std::vector<Eigen::Vector2d> centres;
  for (const auto& c : picker.visibleAnchors(view, occluded ? &occ : nullptr)) {
    if (c.allFinite()) centres.push_back(c);
  }
  if (centres.size() < 150) {  // a click on nothing would measure an early exit
    state.SkipWithError("the benchmark's camera does not see the markers");
    return;
  }
  std::size_t k = 0, hits = 0;
  for (auto _ : state) {
    const PickResult r =
        picker.pick(view, centres[k++ % centres.size()], {}, occluded ? &occ : nullptr);
    hits += r.index >= 0;
    benchmark::DoNotOptimize(r);
  }
  state.counters["glyphs"] = 500;
  state.counters["visible"] = static_cast<double>(centres.size());
  state.counters["hit_rate"] = static_cast<double>(hits) / static_cast<double>(k);
}
BENCHMARK(BM_PickSearch)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_OccluderBuild(benchmark::State& state) {
  const CloudPtr cloud = sphere(20000);
  ViewProjection view;
  view.width = 1280;
  view.height = 800;
  const double f = 1.0 / std::tan(15.0 * M_PI / 180.0), aspect = 1.6, n = 0.1, fa = 1.0;
  Eigen::Matrix4d proj;
  proj << f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa), 0, 0,
      -1, 0;
  Eigen::Matrix4d look = Eigen::Matrix4d::Identity();
  look.block<3, 3>(0, 0) << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  look.block<3, 1>(0, 3) = -look.block<3, 3>(0, 0) * Eigen::Vector3d(0, 0.4, 0.05);
  view.world_to_ndc = proj * look;
  view.world_to_eye = look;
  for (auto _ : state) {
    const DepthOccluder occ(*cloud, view, 3.0, 0.004);
    benchmark::DoNotOptimize(occ.coverage());
  }
}
BENCHMARK(BM_OccluderBuild)->Unit(benchmark::kMillisecond);

struct ViewFixture {
  GraspListModel model;
  SubjectSelection selection{&model};
  std::unique_ptr<CloudView> view;
  std::vector<Eigen::Vector2d> centres;
  ViewFixture() {
    view = std::make_unique<CloudView>(&model);
    QObject::connect(view.get(), &CloudView::glyphClicked, &selection, &SubjectSelection::toggle);
    view->resize(1280, 800);
    view->show();
    (void)QTest::qWaitForWindowExposed(view.get());
    const CloudPtr cloud = sphere(20000);
    view->setCloud(cloud);
    model.setGrasps(syntheticGlyphPool(*cloud, 500, 1).grasps);
    selection.begin(500);
    view->render();
    for (const auto& c : view->visibleAnchors()) {
      if (c.allFinite()) centres.push_back(c);
    }
  }
  void click(std::size_t k) {
    const Eigen::Vector2d& c = centres[k % centres.size()];
    const QPointF p(c.x(), c.y());
    QMouseEvent press(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton, {});
    QApplication::sendEvent(view->renderWidget(), &press);
    QMouseEvent release(QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton, {});
    QApplication::sendEvent(view->renderWidget(), &release);
  }
};

void BM_ClickToModel(benchmark::State& state) {
  if (palpate::bench::skippedWithoutGl(state)) return;
  ViewFixture f;
  f.view->hide();  // no frame is drawn: pick + command + model + glyph rebuild only
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& c = f.centres[k++ % f.centres.size()];
    const PickResult r = f.view->pickAt(QPointF(c.x(), c.y()));
    f.selection.toggle(r.index);  // pick or unpick through the undo stack
  }
}
BENCHMARK(BM_ClickToModel)->Unit(benchmark::kMillisecond);

void BM_ClickToFrame(benchmark::State& state) {
  if (palpate::bench::skippedWithoutGl(state)) return;
  ViewFixture f;
  std::size_t k = 0;
  for (auto _ : state) f.click(k++);  // press, release, pick, command, rebuild, Render()
  state.counters["picks"] = static_cast<double>(f.selection.pickedCount());
}
BENCHMARK(BM_ClickToFrame)->Unit(benchmark::kMillisecond)->Iterations(40);

void BM_SubjectFrame(benchmark::State& state) {
  if (palpate::bench::skippedWithoutGl(state)) return;
  ViewFixture f;
  f.view->setOverlayVisible(Overlay::kAlgorithmPicks, false);  // subject mode
  f.view->scene()->setDepthShading(state.range(0) != 0);
  for (int r = 0; r < 20; ++r) f.model.setSubjectPicked(r, true);
  f.view->render();
  CameraPose pose = f.view->cameraPose();
  const Eigen::AngleAxisd turn(M_PI / 180.0, Eigen::Vector3d::UnitZ());
  for (auto _ : state) {
    pose.position = pose.focal_point + turn * (pose.position - pose.focal_point);
    f.view->setCameraPose(pose);  // renders the new frame (point size, dimming, draw)
  }
  state.counters["point_px"] = f.view->scene()->pointSize();
}
BENCHMARK(BM_SubjectFrame)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(60)
    ->UseRealTime();

// Times of the frames the render window finishes.
struct FrameClock {
  std::vector<std::chrono::steady_clock::time_point> ends;
  vtkNew<vtkCallbackCommand> cb;
  explicit FrameClock(vtkRenderWindow* w) {
    cb->SetClientData(this);
    cb->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      static_cast<FrameClock*>(self)->ends.push_back(std::chrono::steady_clock::now());
    });
    w->AddObserver(vtkCommand::EndEvent, cb);
  }
};

void BM_SubjectDrag(benchmark::State& state) {
  if (palpate::bench::skippedWithoutGl(state)) return;
  GraspListModel model;
  CloudView view(&model);
  view.resize(1280, 800);
  view.show();
  (void)QTest::qWaitForWindowExposed(&view);
  const CloudPtr cloud = state.range(0) == 0 ? sphere(20000) : test::organizedDome(142, 142);
  view.setCloud(cloud);
  model.setGrasps(syntheticGlyphPool(*cloud, 500, 1).grasps);
  for (int r = 0; r < 20; ++r) model.setSubjectPicked(r, true);
  view.setOverlayVisible(Overlay::kAlgorithmPicks, false);  // subject mode
  view.render();
  QWidget* w = view.renderWidget();
  FrameClock clock(view.scene()->renderer()->GetRenderWindow());
  std::vector<double> intervals;
  const QPointF centre(640, 400);
  int drag = 0;
  for (auto _ : state) {
    const double dir = (drag++ % 2) ? -1.0 : 1.0;  // back and forth
    QMouseEvent press(QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton, {});
    QApplication::sendEvent(w, &press);
    QApplication::processEvents();
    for (int k = 1; k <= 12; ++k) {
      const std::size_t before = clock.ends.size();
      const QPointF at = centre + QPointF(dir * 15.0 * k, 4.0 * k);
      QMouseEvent move(QEvent::MouseMove, at, Qt::NoButton, Qt::LeftButton, {});
      QApplication::sendEvent(w, &move);
      QElapsedTimer waited;
      waited.start();
      while (clock.ends.size() == before && waited.elapsed() < 500) {
        QApplication::processEvents(QEventLoop::AllEvents, 5);
      }
      if (k > 1 && clock.ends.size() > before && before > 0) {
        intervals.push_back(
            std::chrono::duration<double, std::milli>(clock.ends.back() - clock.ends[before - 1])
                .count());
      }
    }
    QMouseEvent release(QEvent::MouseButtonRelease, centre, Qt::LeftButton, Qt::NoButton, {});
    QApplication::sendEvent(w, &release);
    QApplication::processEvents();
  }
  if (intervals.empty()) {
    state.SkipWithError("no frame was drawn while dragging");
    return;
  }
  std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
  const double median = intervals[intervals.size() / 2];
  state.counters["median_frame_ms"] = median;
  state.counters["fps"] = 1000.0 / median;
  state.counters["frames"] = static_cast<double>(intervals.size());
  state.counters["triangles"] = static_cast<double>(view.scene()->surfaceTriangles());
}
BENCHMARK(BM_SubjectDrag)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) { return palpate::bench::runQtBenchmarks(argc, argv); }

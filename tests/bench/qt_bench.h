#pragma once

// What the benchmarks of the live Qt/VTK widgets share (bench_picking, bench_annotation_brush):
// the check that a display with OpenGL is there, and a main that starts Qt before Google
// Benchmark runs. Header-only: each benchmark is one source file (tests/bench/CMakeLists.txt).

#include <string>

#include <benchmark/benchmark.h>
#include <QApplication>

#include "palpate/widgets/gl_support.h"
#include "palpate/widgets/offscreen_render.h"

namespace palpate::bench {

// True (and the benchmark marked skipped, with the reason) without an X display with OpenGL.
inline bool skippedWithoutGl(benchmark::State& state) {
  std::string why;
  if (widgets::xDisplayAvailable(&why) && widgets::probeOpenGl().available) return false;
  state.SkipWithError(("needs an X display with OpenGL: " + why).c_str());
  return true;
}

// main() of a widget benchmark: offscreen Qt unless QT_QPA_PLATFORM says otherwise (xcb for the
// live widget's frame timing), VTK's surface format, then the benchmarks.
inline int runQtBenchmarks(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  widgets::setVtkDefaultSurfaceFormat();
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace palpate::bench

// Measures of the subject view from screenshots (docs/subject_view.md "How it is measured"):
//   view_metrics gaps [--neighbour-ratio R] A.png B.png [SAMPLES.json [MASK.png]]
//       A, B: the same view with two backgrounds (palpate gui --view-background); the share of
//       the object's outline (closed by a 12 px disc) where the background shows between
//       neighbouring samples (SAMPLES.json: palpate gui --samples-out; without it, all the
//       background inside the outline). MASK.png: A with the gaps in magenta and the other
//       background inside the outline in cyan. R: GapParams::neighbour_ratio (default 6), to
//       see how the figure depends on it.
//   view_metrics cover ALONE.png MARKED.png
//       share of the object's pixels (in ALONE, the object without marks) that MARKED (same
//       camera, with marks) still shows
// Exit 2 on bad input, with the reason.

#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "palpate/core/error.h"
#include "palpate/widgets/view_metrics.h"

namespace {

using namespace palpate::widgets;

int gaps(int argc, char** argv, const GapParams& params) {
  RenderedImage a = readPng(argv[2]);
  const std::vector<ScreenSample> samples =
      argc >= 5 ? readScreenSamples(argv[4]) : std::vector<ScreenSample>();
  const GapMeasure m = measureGaps(a, readPng(argv[3]), samples, params);
  if (argc == 6) {
    for (std::size_t i = 0; i < m.gaps.size(); ++i) {
      if (!m.gaps[i]) continue;
      const bool gap = m.gaps[i] == 1;
      a.rgb[3 * i] = gap ? 255 : 0;
      a.rgb[3 * i + 1] = gap ? 0 : 255;
      a.rgb[3 * i + 2] = 255;
    }
    writePng(a, argv[5]);
  }
  std::printf("background inside the outline: %.2f%% (%zu of %zu px)\n",
              100.0 * m.backgroundShare(), m.background_px, m.outline_px);
  std::printf("gaps: %.2f%% of the object's outline (%zu of %zu px) in %s%s\n", 100.0 * m.share(),
              m.gap_px, m.outline_px, argv[2],
              samples.empty() ? " (no samples given: all background inside the outline)" : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  try {
    GapParams params;
    if (what == "gaps" && argc > 3 && std::string(argv[2]) == "--neighbour-ratio") {
      params.neighbour_ratio = std::stod(argv[3]);
      argv[3] = argv[1];  // drop the option: argv + 2 is "gaps" and its files
      argv += 2;
      argc -= 2;
    }
    if (what == "gaps" && argc >= 4 && argc <= 6) return gaps(argc, argv, params);
    if (what == "cover" && argc == 4) {
      const CoverMeasure m = measureCover(readPng(argv[2]), readPng(argv[3]));
      std::printf("object still shown: %.1f%% of its pixels (%zu of %zu px) in %s\n",
                  100.0 * m.share(), m.shown_px, m.object_px, argv[3]);
      return 0;
    }
  } catch (const palpate::Error& e) {
    std::cerr << "view_metrics: " << e.what() << "\n";
    return 2;
  } catch (const std::logic_error&) {  // std::stod
    std::cerr << "view_metrics: --neighbour-ratio takes a number, e.g. 6\n";
    return 2;
  }
  std::cerr << "usage: view_metrics gaps [--neighbour-ratio R] A.png B.png [SAMPLES.json "
               "[MASK.png]] | view_metrics cover ALONE.png MARKED.png\n";
  return 2;
}

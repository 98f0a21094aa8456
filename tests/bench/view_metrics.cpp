// Measures of the subject view from screenshots (docs/subject_view.md "How it is measured"):
//   view_metrics gaps VIEW.png        background through gaps inside the object's outline
//                                     (closed over 12 px), as a share of the outline
//   view_metrics gaps VIEW.png MASK.png  also writes VIEW with the counted gaps in magenta
//   view_metrics cover ALONE.png MARKED.png
//                                     share of the object's pixels (in ALONE, the object without
//                                     marks) that MARKED (same camera, with marks) still shows
// Exit 2 on bad input, with the reason.

#include <cstdio>
#include <iostream>
#include <string>

#include "palpate/core/error.h"
#include "palpate/widgets/view_metrics.h"

int main(int argc, char** argv) {
  using namespace palpate::widgets;
  const std::string what = argc > 1 ? argv[1] : "";
  try {
    if (what == "gaps" && (argc == 3 || argc == 4)) {
      RenderedImage view = readPng(argv[2]);
      const GapMeasure m = measureGaps(view);
      if (argc == 4) {
        for (std::size_t i = 0; i < m.gaps.size(); ++i) {
          if (!m.gaps[i]) continue;
          view.rgb[3 * i] = 255;
          view.rgb[3 * i + 1] = 0;
          view.rgb[3 * i + 2] = 255;
        }
        writePng(view, argv[3]);
      }
      std::printf("gaps: %.2f%% of the object's outline (%zu of %zu px) in %s\n", 100.0 * m.share(),
                  m.gap_px, m.outline_px, argv[2]);
      return 0;
    }
    if (what == "cover" && argc == 4) {
      const CoverMeasure m = measureCover(readPng(argv[2]), readPng(argv[3]));
      std::printf("object still shown: %.1f%% of its pixels (%zu of %zu px) in %s\n",
                  100.0 * m.share(), m.shown_px, m.object_px, argv[3]);
      return 0;
    }
  } catch (const palpate::Error& e) {
    std::cerr << "view_metrics: " << e.what() << "\n";
    return 2;
  }
  std::cerr
      << "usage: view_metrics gaps VIEW.png [MASK.png] | view_metrics cover ALONE.png MARKED.png\n";
  return 2;
}

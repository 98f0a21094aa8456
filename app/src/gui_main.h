#pragma once

#include <string>
#include <vector>

namespace palpate::app {

// What the desktop tool opens with (`palpate gui ...`; `palpate` alone uses the defaults).
struct GuiOptions {
  // Study mode (the default): the operator and subject views of a study file. `palpate` alone
  // opens the bundled sample study; any of cloud, layers, pool, poses, selection or
  // synthetic_pool switches to file mode (one object, no study).
  std::string study;    // study YAML; empty = resources/studies/sample_study.yaml
  std::string store;    // session store folder; empty = <app data>/studies/<stem>.study
  std::string backend;  // trial backend; empty = the study file's (sim | real)
  // Study mode: run the first open trial's pipeline at start; with mode "subject", hand the view
  // to the subject when it is ready (demos, screenshots).
  bool auto_run = false;
  std::string color_layer;  // operator's colour layer once a scene is shown ("" = rgb)
  std::string cloud;        // object cloud; empty = the bundled sample object
  std::string layers_from;  // PLY with per-vertex label/saliency (palpate saliency's output folder
                            // or one of its PLY files); empty = none
  std::string pool;         // pool.json
  std::string poses;        // tactile_poses.json
  std::string selection;    // selection.json (algorithm picks, blue; hidden in subject mode)
  std::size_t synthetic_pool = 0;  // > 0: demo glyphs (not a pool) when no pool.json is given
  int n_a = 0;                     // picks the subject must make; 0 = the selection's size
  std::string mode = "operator";   // operator | subject
  bool fullscreen = false;
  std::string script_picks;     // ids the scripted participant picks (demos, tests)
  std::string events_out;       // JSON lines of the subject's events, written as they happen
  std::string screenshot;       // grab the window to this PNG once shown
  std::string view_screenshot;  // grab the 3D view's frame to this PNG once shown
  // JSON of every visible pool mark's grasp id and where a click picks it (in the pixels of
  // view_screenshot's image), written once the view is shown and again after each view change.
  std::string markers_out;
  // JSON of every grid sample's cell and pixel in view_screenshot's image (the gap measure:
  // docs/subject_view.md "How it is measured"), written when markers_out is.
  std::string samples_out;
  std::string view_background;           // "#RRGGBB": the 3D view's background; empty = the default
  std::string object_style = "surface";  // surface | points (CloudView::setObjectStyle)
  int quit_after_ms = -1;                // >= 0: close by itself (tests, screenshots)
  // `--annotate`: paint `cloud` and write the labels to `annotate_out` on Confirm (gui_annotate.h).
  bool annotate = false;
  std::string annotate_out;

  bool fileMode() const {
    return annotate || !cloud.empty() || !layers_from.empty() || !pool.empty() || !poses.empty() ||
           !selection.empty() || synthetic_pool > 0;
  }
};

// Runs the Qt event loop; returns the exit code. Prints a clear message and returns 1 (never
// aborts) when no display platform can start.
int runGui(const GuiOptions& options, const char* argv0);

}  // namespace palpate::app

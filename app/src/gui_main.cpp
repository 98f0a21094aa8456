// The desktop tool's entry: `palpate gui [options]`, and `palpate` with no arguments.

#include "gui_main.h"

#include <cstdlib>
#include <iostream>

#include <QApplication>
#include <QColor>
#include <QTimer>

#include "command_registry.h"
#include "gui_annotate.h"
#include "gui_commands.h"
#include "gui_inputs.h"
#include "gui_main_window.h"
#include "palpate/core/error.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/gl_support.h"
#include "palpate/widgets/offscreen_render.h"

namespace palpate::app {
namespace {

// Qt's xcb platform aborts the process when it cannot reach a display; say so instead.
bool platformCanStart(std::string* why) {
  const QByteArray platform = qgetenv("QT_QPA_PLATFORM");
  if (!platform.isEmpty() && !platform.startsWith("xcb")) return true;  // offscreen, wayland...
  if (platform.isEmpty() && !qgetenv("WAYLAND_DISPLAY").isEmpty()) return true;
  return widgets::xDisplayAvailable(why);
}

// --markers-out and --samples-out: a failure to write is said on stderr once per call, never
// fatal.
void writeMarkers(const MainWindow& window, const GuiOptions& options) {
  try {
    if (!options.markers_out.empty()) writeMarkTargets(*window.view(), options.markers_out);
    if (!options.samples_out.empty()) writeSampleTargets(*window.view(), options.samples_out);
  } catch (const Error& e) {
    std::cerr << "palpate: " << e.what() << "\n";
  }
}

}  // namespace

int runGui(const GuiOptions& options, const char* argv0) {
  std::string why;
  if (!platformCanStart(&why)) {
    std::cerr << "palpate: the desktop tool needs a display (" << why
              << "). Run it on a desktop, under Xvfb (xvfb-run -a palpate), or headless with "
                 "QT_QPA_PLATFORM=offscreen; the subcommands need no display (palpate --help).\n";
    return 1;
  }
  widgets::setVtkDefaultSurfaceFormat();
  static int argc = 1;
  static char* argv[] = {const_cast<char*>(argv0), nullptr};
  QApplication app(argc, argv);
  QApplication::setApplicationName("Palpate");
  MainWindow window(options);
  if (options.fullscreen) {
    window.showFullScreen();
  } else {
    window.resize(1280, 800);
    window.show();
  }
  window.view()->setObjectStyle(widgets::objectStyleFromString(options.object_style));
  if (!options.view_background.empty()) {
    window.view()->setBackground(QColor(QString::fromStdString(options.view_background)));
  }
  window.start();  // loads files; errors are shown in the window, never fatal
  const bool listing = !options.markers_out.empty() || !options.samples_out.empty();
  if (!options.screenshot.empty() || !options.view_screenshot.empty() || listing) {
    auto shoot = [&window, &options] {
      window.saveScreenshots(options.screenshot, options.view_screenshot);
      writeMarkers(window, options);
    };
    if (listing) {
      QObject::connect(window.view(), &widgets::CloudView::viewChanged, &window,
                       [&window, &options] { writeMarkers(window, options); });
    }
    if (window.autoRunning()) {
      // Once the trial's scene is shown (and the subject has the view, in subject mode).
      QObject::connect(&window, &MainWindow::autoRunDone, &window,
                       [&window, shoot] { QTimer::singleShot(800, &window, shoot); });
    } else {
      QTimer::singleShot(600, &window, shoot);
    }
  }
  if (options.quit_after_ms >= 0) {
    if (window.autoRunning()) {
      // Counted from when the trial is ready: the pipeline's time depends on the backend.
      QObject::connect(&window, &MainWindow::autoRunDone, &app, [&options, &app] {
        QTimer::singleShot(options.quit_after_ms, &app, &QApplication::quit);
      });
    } else {
      QTimer::singleShot(options.quit_after_ms, &app, &QApplication::quit);
    }
  }
  return app.exec();
}

namespace {
const RegisterCommand kRegister("gui", [](CLI::App& parent) {
  auto o = std::make_shared<GuiOptions>();
  CLI::App* cmd = parent.add_subcommand("gui", guiCommandDescription("gui"));
  cmd->add_option("study,--study", o->study,
                  "Study definition (YAML); default: the bundled sample study. Ignored in file "
                  "mode (--cloud, --pool, ...)");
  cmd->add_option("--store", o->store,
                  "Session store folder (default: the application data folder, "
                  "studies/STUDY.study)");
  cmd->add_option("--backend", o->backend, "Trial backend (default: the study file's)");
  cmd->add_flag("--auto-run", o->auto_run,
                "Study mode: run the first open trial's pipeline at start (with --mode subject, "
                "then hand the view to the subject)");
  cmd->add_option("--layer", o->color_layer,
                  "Operator's colour layer once a trial is shown: rgb | regions | supervoxels | "
                  "saliency")
      ->check(CLI::IsMember({"rgb", "regions", "supervoxels", "saliency"}));
  cmd->add_option("--cloud", o->cloud,
                  "File mode: object cloud (PCD/PLY/mesh); default: a bundled sample");
  cmd->add_option("--layers", o->layers_from,
                  "palpate saliency's output folder (regions.ply, supervoxels.ply, saliency.ply) "
                  "or a PLY with per-vertex label/saliency, same points as --cloud");
  cmd->add_option("--pool", o->pool, "pool.json (palpate grasps)");
  cmd->add_option("--poses", o->poses, "tactile_poses.json (palpate saliency)");
  cmd->add_option("--selection", o->selection, "selection.json: the algorithm's picks");
  cmd->add_option("--synthetic-pool", o->synthetic_pool,
                  "Without --pool: N demo gripper poses on the surface (NOT feasibility-checked)");
  cmd->add_option("--n-a", o->n_a, "Grasps the subject picks (default: the selection's size)");
  cmd->add_option("--mode", o->mode, "operator | subject")
      ->check(CLI::IsMember({"operator", "subject"}));
  cmd->add_flag("--fullscreen", o->fullscreen, "Full screen (subject mode)");
  cmd->add_option("--script-picks", o->script_picks,
                  "Scripted participant: pick these grasp ids (3,7,12) at start");
  cmd->add_option("--events-out", o->events_out,
                  "Append the subject's events as JSON lines to this file as they happen");
  cmd->add_option("--screenshot", o->screenshot, "Save the window to this PNG once shown");
  cmd->add_option("--view-screenshot", o->view_screenshot,
                  "Save the 3D view's frame to this PNG once shown");
  cmd->add_option("--markers-out", o->markers_out,
                  "Write JSON of every visible pool mark's grasp id and the pixel of the "
                  "--view-screenshot image where a click picks it, once shown and after each "
                  "view change (automated usability tests)");
  cmd->add_option("--samples-out", o->samples_out,
                  "Write JSON of every grid sample of the object (cell, position) and its pixel "
                  "in the --view-screenshot image, when --markers-out would be (the gap measure, "
                  "docs/subject_view.md)");
  cmd->add_option("--view-background", o->view_background,
                  "The 3D view's background colour, #RRGGBB (default: dark blue-grey); two "
                  "screenshots with two backgrounds tell the background from the object")
      ->check([](const std::string& v) {
        return v.size() == 7 && QColor(QString::fromStdString(v)).isValid()
                   ? std::string()
                   : "'" + v + "' is not a colour; give it as #RRGGBB, e.g. #000000";
      });
  cmd->add_option("--object", o->object_style,
                  "How the object is drawn: surface (triangles over the capture's depth grid, "
                  "else splats) | points (supervoxel debugging)")
      ->check(CLI::IsMember({"surface", "points"}));
  cmd->add_option("--quit-after", o->quit_after_ms,
                  "Quit after this many ms (tests); with --auto-run, counted from when the trial "
                  "is ready");
  cmd->add_flag("--annotate", o->annotate,
                "File mode: paint --cloud's points where touching would tell the most; Confirm "
                "writes --out (a PLY with a per-vertex label; an existing one is continued)");
  cmd->add_option("--out", o->annotate_out, "With --annotate: the labels PLY to write");
  cmd->callback([o] {
    if (!o->annotate_out.empty() && !o->annotate) {
      std::cerr << "palpate gui: --out is the labels file of --annotate; add --annotate\n";
      std::exit(2);
    }
    if (o->annotate) {
      try {
        loadAnnotationInput(o->cloud, o->annotate_out);  // refused before any window opens
      } catch (const Error& e) {
        std::cerr << "palpate gui --annotate: " << e.what() << "\n";
        std::exit(2);
      }
    }
    const int code = runGui(*o, "palpate");
    if (code != 0) std::exit(code);
  });
});
}  // namespace

}  // namespace palpate::app

// palpate: the command-line client of the Palpate libraries, headless. The commands that draw
// (gui, render, figures, and `palpate` alone) are in palpate-gui, which this program runs with
// the same arguments, so that the others load no Qt and no VTK rendering (docs/architecture.md
// "The two executables").

#include <iostream>

#include <CLI/CLI.hpp>

#include "command_line.h"
#include "command_registry.h"
#include "launch_gui.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#ifdef PALPATE_WITH_GUI
#include "gui_commands.h"
#endif

namespace palpate::app {
namespace {
#ifdef PALPATE_WITH_GUI
// The drawing commands in --help; main() hands them to palpate-gui before anything parses them.
const bool kGuiCommandsListed = [] {
  for (const GuiCommand& c : kGuiCommands) {
    commandRegistry().push_back({c.name, [c](CLI::App& parent) {
                                   parent.add_subcommand(c.name, c.description)->allow_extras();
                                 }});
  }
  return true;
}();
#endif
}  // namespace
}  // namespace palpate::app

int main(int argc, char** argv) {
#ifdef PALPATE_WITH_GUI
  if (palpate::app::wantsGuiPart(argc, argv)) return palpate::app::execGuiPart(argc, argv);
#endif
  // The trial backends this program offers: the simulated robot, the dry run, and the external
  // runner's (docs/external_runner.md).
  palpate::study::registerSimulationBackends();
  palpate::study::registerExternalBackend();
  return palpate::app::runCommandLine(argc, argv, [](const CLI::App& app) {
    std::cout << app.help();  // no subcommand, in a build without the GUI part
    return 0;
  });
}

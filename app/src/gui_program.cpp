// palpate-gui: the part of palpate that draws (Qt, VTK): `palpate gui|render|figures` and
// `palpate` alone run it with their arguments (docs/architecture.md "The two executables"). It
// also writes the Fig. 7 plots of `palpate study report` (the hidden study-plots command).

#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "command_line.h"
#include "command_registry.h"
#include "gui_commands.h"
#include "gui_main.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/session_store.h"
#include "palpate/study/sim/simulation_backends.h"
#include "palpate/study/sweep_report.h"
#include "palpate/widgets/study_results.h"
#include "palpate/widgets/sweep_plots.h"

namespace palpate::app {
namespace {

struct StudyPlotsOptions {
  std::string store;
  std::string out;
  study::AnalysisOptions analysis;
};

// Prints the number of plot files written (the headless `study report` reads it).
const RegisterCommand kRegisterStudyPlots(kStudyPlotsCommand, [](CLI::App& parent) {
  auto o = std::make_shared<StudyPlotsOptions>();
  CLI::App* cmd = parent.add_subcommand(kStudyPlotsCommand, "Fig. 7 plots of a study's report");
  cmd->group("");  // run by `palpate study report`, not listed
  cmd->add_option("--store", o->store, "Session store folder")->required();
  cmd->add_option("--out", o->out, "Report folder")->required();
  cmd->add_flag("--include-scripted", o->analysis.include_scripted, "Scripted participants too");
  cmd->add_flag("--include-pilot", o->analysis.include_pilot, "Pilot participants too");
  cmd->callback([o] {
    study::StoreOptions so;
    so.read_only = true;
    const study::SessionStore store(o->store, so);
    std::cout << widgets::writeStudyPlots(store, o->out, o->analysis).size() << "\n";
  });
});

struct SweepPlotsOptions {
  std::string dir;
  std::string out;
};

// The sweep report's plots: the report is computed again from the sweep folder (the same bytes
// as the headless run's tables) and its plot data drawn. Prints the number of plot files.
const RegisterCommand kRegisterSweepPlots(kSweepPlotsCommand, [](CLI::App& parent) {
  auto o = std::make_shared<SweepPlotsOptions>();
  CLI::App* cmd = parent.add_subcommand(kSweepPlotsCommand, "Plots of a sweep report");
  cmd->group("");  // run by `palpate study sweep-report`, not listed
  cmd->add_option("--dir", o->dir, "Sweep folder")->required();
  cmd->add_option("--out", o->out, "Report folder")->required();
  cmd->callback([o] {
    const study::SweepReport r = study::writeSweepReport(o->dir, o->out);
    std::cout << widgets::writeSweepPlots(r.plots, o->out).size() << "\n";
  });
});

}  // namespace
}  // namespace palpate::app

int main(int argc, char** argv) {
  palpate::study::registerSimulationBackends();
  palpate::study::registerExternalBackend();
  return palpate::app::runCommandLine(argc, argv, [argv](const CLI::App&) {
    // No subcommand: the desktop tool.
    try {
      return palpate::app::runGui(palpate::app::GuiOptions{}, argv[0]);
    } catch (const std::exception& e) {
      std::cerr << "palpate: the desktop tool failed: " << e.what() << "\n";
      return 3;
    }
  });
}

// palpate: the command-line client of the Palpate libraries (the GUI is the other client).

#include <iostream>
#include <string>

#include <sys/resource.h>
#include <new>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "palpate/core/error.h"
#include "palpate/core/system_limits.h"
#include "palpate/core/version.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#ifdef PALPATE_WITH_GUI
#include "gui_main.h"
#endif

namespace palpate::app {
std::vector<CommandRegistration>& commandRegistry() {
  static std::vector<CommandRegistration> registry;
  return registry;
}
}  // namespace palpate::app

int main(int argc, char** argv) {
  // The trial backends this program offers: the simulated robot, the dry run, and the external
  // runner's (docs/external_runner.md).
  palpate::study::registerSimulationBackends();
  palpate::study::registerExternalBackend();
  CLI::App app{
      "Palpate: tactile saliency, tactile grasp poses and human-baseline pilot studies of robotic "
      "tactile data acquisition (Jain, Corcodel, van Baar, MERL)."};
  app.set_version_flag("--version", std::string("palpate ") + palpate::kVersion);
  app.require_subcommand(0, 1);
  auto& registry = palpate::app::commandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& reg : registry) reg.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a command's own exit code (batch: 1 = some failed)
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    // Bad command line (unknown flag, missing option, a value of the wrong type or out of range,
    // a missing file): exit code 2 like every other bad input, with the remedy.
    std::string where = "palpate";
    for (const CLI::App* sub = &app; sub && !sub->get_subcommands().empty();) {
      sub = sub->get_subcommands().front();
      where += " " + sub->get_name();
    }
    std::cerr << "palpate: " << e.what() << "\n"
              << "  (`" << where << " --help` lists the options and their ranges)\n";
    return 2;
  } catch (const palpate::TryAgainLater& e) {  // waiting for an input, e.g. a runner's probes
    std::cerr << "palpate: " << e.what() << "\n";
    return palpate::kExitTryAgainLater;
  } catch (const palpate::Error& e) {
    std::cerr << "palpate: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // Too large an input for this machine (the size checks of the readers catch most before).
    // A process address-space limit (ulimit -v) can be far below the machine's free memory.
    rlimit as{};
    const bool limited = getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY;
    std::cerr << "palpate: out of memory (" << palpate::bytesText(palpate::availableMemoryBytes())
              << " available now"
              << (limited ? "; this process may map at most " +
                                palpate::bytesText(static_cast<std::uint64_t>(as.rlim_cur)) +
                                " (ulimit -v)"
                          : std::string())
              << "); the input is too large for this machine: downsample or crop "
                 "the cloud, ask for fewer samples, or free memory"
              << (limited ? " (or raise the ulimit)" : "") << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "palpate: unexpected failure: " << e.what() << "\n";
    return 3;
  }
  if (app.get_subcommands().empty()) {
#ifdef PALPATE_WITH_GUI
    // No subcommand: the desktop tool (built with PALPATE_BUILD_GUI).
    try {
      return palpate::app::runGui(palpate::app::GuiOptions{}, argv[0]);
    } catch (const std::exception& e) {
      std::cerr << "palpate: the desktop tool failed: " << e.what() << "\n";
      return 3;
    }
#else
    std::cout << app.help();
#endif
  }
  return 0;
}

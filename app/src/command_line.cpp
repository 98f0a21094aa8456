#include "command_line.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "palpate/core/error.h"
#include "palpate/core/system_limits.h"
#include "palpate/core/version.h"

namespace palpate::app {

std::vector<CommandRegistration>& commandRegistry() {
  static std::vector<CommandRegistration> registry;
  return registry;
}

namespace {

// Too large an input for this machine (the size checks of the readers catch most before). A
// process address-space limit (ulimit -v) can be far below the machine's free memory.
int outOfMemory() {
  rlimit as{};
  const bool limited = getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY;
  std::cerr << "palpate: out of memory (" << bytesText(availableMemoryBytes()) << " available now"
            << (limited ? "; this process may map at most " +
                              bytesText(static_cast<std::uint64_t>(as.rlim_cur)) + " (ulimit -v)"
                        : std::string())
            << "); the input is too large for this machine: downsample or crop "
               "the cloud, ask for fewer samples, or free memory"
            << (limited ? " (or raise the ulimit)" : "") << "\n";
  return 2;
}

// An out-of-memory that no handler caught: thrown inside a parallel region before its failure
// guard, or while another exception unwound. It ends the process with the same message (exit 2)
// instead of "terminate called after throwing std::bad_alloc"; written without allocating.
[[noreturn]] void terminateHandler() {
  bool bad_alloc = false;
  if (const std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
      bad_alloc = true;
    } catch (...) {
    }
  }
  if (!bad_alloc) std::abort();
  rlimit as{};
  const bool limited = getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY;
  char text[400];
  const int n = std::snprintf(
      text, sizeof text,
      "palpate: out of memory%s%llu MB%s; the input is too large for this machine: downsample "
      "or crop the cloud, ask for fewer samples, or free memory%s\n",
      limited ? " (this process may map at most " : "",
      limited ? static_cast<unsigned long long>(as.rlim_cur / 1000000) : 0ULL,
      limited ? " (ulimit -v))" : "", limited ? " (or raise the ulimit)" : "");
  if (n > 0) {
    const ssize_t ignored = ::write(2, text, std::min(static_cast<std::size_t>(n), sizeof text));
    (void)ignored;
  }
  std::_Exit(2);
}

// Bad command line (unknown flag, missing option, a value of the wrong type or out of range, a
// missing file): exit code 2 like every other bad input, with the remedy.
int badCommandLine(const CLI::App& app, const CLI::ParseError& e) {
  std::string where = "palpate";
  for (const CLI::App* sub = &app; sub && !sub->get_subcommands().empty();) {
    sub = sub->get_subcommands().front();
    where += " " + sub->get_name();
  }
  std::cerr << "palpate: " << e.what() << "\n"
            << "  (`" << where << " --help` lists the options and their ranges)\n";
  return 2;
}

}  // namespace

int runCommandLine(int argc, char** argv,
                   const std::function<int(const CLI::App&)>& no_subcommand) {
  std::set_terminate(terminateHandler);
  CLI::App app{
      "Palpate: tactile saliency, tactile grasp poses and human-baseline pilot studies of robotic "
      "tactile data acquisition (Jain, Corcodel, van Baar, MERL)."};
  app.set_version_flag("--version", std::string("palpate ") + kVersion);
  app.require_subcommand(0, 1);
  auto& registry = commandRegistry();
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
    return badCommandLine(app, e);
  } catch (const TryAgainLater& e) {  // waiting for an input, e.g. a runner's probes
    std::cerr << "palpate: " << e.what() << "\n";
    return kExitTryAgainLater;
  } catch (const Error& e) {
    std::cerr << "palpate: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    return outOfMemory();
  } catch (const std::exception& e) {
    std::cerr << "palpate: unexpected failure: " << e.what() << "\n";
    return 3;
  }
  return app.get_subcommands().empty() ? no_subcommand(app) : 0;
}

}  // namespace palpate::app

#pragma once

// The command line both parts of palpate parse (docs/architecture.md "The two executables"): the
// subcommands registered in this executable (command_registry.h), the exit codes and the error
// messages. `palpate` is the headless part; `palpate-gui` holds the commands that draw.

#include <functional>

#include <CLI/CLI.hpp>

namespace palpate::app {

// Parses argv against the registered subcommands and runs the one given; returns the exit code
// (2 for bad input with its remedy, 3 for an unexpected failure). `no_subcommand` runs when none
// is given and returns the exit code.
int runCommandLine(int argc, char** argv, const std::function<int(const CLI::App&)>& no_subcommand);

}  // namespace palpate::app

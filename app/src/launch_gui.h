#pragma once

// The headless `palpate` runs the commands that draw in the palpate-gui executable, so that it
// loads no Qt and no VTK rendering itself (docs/architecture.md "The two executables").

#include <string>
#include <vector>

namespace palpate::app {

// True when argv asks for the GUI part: no arguments (the desktop tool), or a first argument that
// is one of gui_commands.h's commands.
bool wantsGuiPart(int argc, char** argv);

// palpate-gui's path: <prefix>/libexec/palpate-gui beside an installed palpate, or the same
// folder for the build tree. Throws palpate::Error naming both places when neither holds it.
std::string guiPartPath();

// Replaces this process with palpate-gui, given the same arguments. Returns only when that fails,
// with the exit code after printing why.
int execGuiPart(int argc, char** argv);

// Runs palpate-gui with `args` and waits for it; its standard output is returned in `out`, its
// standard error is this process's. Returns its exit code. Throws palpate::Error when it cannot
// start.
int runGuiPart(const std::vector<std::string>& args, std::string& out);

}  // namespace palpate::app

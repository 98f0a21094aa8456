#pragma once

// Where the running program is, and where the files installed with it would be
// (docs/architecture.md "The two executables"): one place for palpate-gui, the PCL module and
// the resources to be found from.

#include <filesystem>
#include <string>
#include <vector>

namespace palpate {

// The running program's file (/proc/self/exe); empty when it cannot be read.
std::filesystem::path programPath();

// Where `name` would be if installed under `<prefix>/<install_dir>` beside the running program
// (`<prefix>/bin/palpate` or `<prefix>/libexec/palpate-gui`), then in the program's own folder
// (a build tree): {installed, beside}. Empty when programPath() is.
std::vector<std::filesystem::path> installedOrBeside(const std::string& install_dir,
                                                     const std::string& name);

}  // namespace palpate

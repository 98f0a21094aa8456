#include "resources.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command_registry.h"
#include "palpate/core/error.h"
#include "palpate/core/program_paths.h"

namespace palpate::app {

namespace {

namespace fs = std::filesystem;

bool hasResources(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "studies", ec) && fs::is_directory(dir / "samples", ec) &&
         fs::is_directory(dir / "hands", ec);
}

}  // namespace

std::string resourceDir() {
  std::string looked;
  if (const char* env = std::getenv("PALPATE_RESOURCES"); env && *env) {
    if (hasResources(env)) return fs::path(env).lexically_normal().string();
    throw Error("PALPATE_RESOURCES='" + std::string(env) +
                "' has no hands/, samples/ and studies/; point it at Palpate's resources folder "
                "or unset it");
  }
  const fs::path exe = programPath();
  if (!exe.empty()) {
    const fs::path installed =
        (exe.parent_path().parent_path() / PALPATE_INSTALL_DATADIR / "palpate").lexically_normal();
    if (hasResources(installed)) return installed.string();
    looked += installed.string() + ", ";
  }
  const fs::path source = fs::path(PALPATE_SOURCE_RESOURCES).lexically_normal();
  if (hasResources(source)) return source.string();
  looked += source.string();
  throw Error("Palpate's resources (hands/, samples/, studies/) are not in " + looked +
              "; reinstall Palpate, or set PALPATE_RESOURCES to its resources folder");
}

std::string samplesDir() { return (fs::path(resourceDir()) / "samples").string(); }
std::string defaultStudyPath() {
  return (fs::path(resourceDir()) / "studies" / "sample_study.yaml").string();
}
std::string paperStudyPath() {
  return (fs::path(resourceDir()) / "studies" / "paper_study.yaml").string();
}

namespace {
// palpate paths: where this executable finds its resources (for a lab after installing).
const RegisterCommand kRegister("paths", [](CLI::App& parent) {
  CLI::App* cmd =
      parent.add_subcommand("paths", "Print where the resources (sample study, data) are");
  cmd->callback([] {
    const fs::path r = resourceDir();
    std::cout << "resources: " << r.string() << "\n"
              << "hands: " << (r / "hands").string() << "\n"
              << "samples: " << (r / "samples").string() << "\n"
              << "sample study: " << defaultStudyPath() << "\n"
              << "paper study: " << paperStudyPath() << "\n";
  });
});
}  // namespace

}  // namespace palpate::app

#include "palpate/core/program_paths.h"

#include <system_error>

namespace palpate {

namespace fs = std::filesystem;

fs::path programPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

std::vector<fs::path> installedOrBeside(const std::string& install_dir, const std::string& name) {
  const fs::path exe = programPath();
  if (exe.empty()) return {};
  return {(exe.parent_path().parent_path() / install_dir / name).lexically_normal(),
          exe.parent_path() / name};
}

}  // namespace palpate

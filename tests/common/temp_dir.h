#pragma once

// The one temporary-folder helper of the tests: every test that writes files makes a TempDir, a
// fresh folder with a unique name (mkdtemp) under the system's temporary folder
// (std::filesystem::temp_directory_path: $TMPDIR or the system default), removed with everything
// in it when the object goes. Two build trees, or two CTest jobs, testing at once never meet in a
// file name.

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace palpate::testing {

class TempDir {
 public:
  // `prefix` only helps to tell the folders apart when one is left behind by a crashed test.
  explicit TempDir(const std::string& prefix = "palpate-test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (!::mkdtemp(tmpl.data())) {
      throw std::runtime_error("TempDir: mkdtemp('" + tmpl + "') failed: " + std::strerror(errno));
    }
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    // A test may have made the folder read-only; give it back before removing it.
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::filesystem::path fsPath() const { return path_; }
  // A path inside the folder (nothing is created).
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace palpate::testing

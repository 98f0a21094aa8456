// Finds the PCL compute module (pcl_compute.h): linked into the process already (the tests,
// palpate-gui), or loaded from beside the program (a build tree) or from the library folder of
// an installed one.

#include "pcl_compute.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <new>
#include <string>

#include "palpate/core/error.h"
#include "palpate/core/program_paths.h"

// Weak: null unless the module is linked into the program.
extern "C" const palpate::detail::PclCompute* palpate_pcl_compute_v1() __attribute__((weak));

namespace palpate::detail {
namespace {

namespace fs = std::filesystem;
constexpr const char* kModuleName = "libpalpate_pcl_compute.so";
constexpr const char* kEntryPoint = "palpate_pcl_compute_v1";

const PclCompute* loadModule() {
  if (palpate_pcl_compute_v1 != nullptr) return palpate_pcl_compute_v1();
  std::string tried;
  for (const fs::path& path :
       installedOrBeside(std::string(PALPATE_INSTALL_LIBDIR) + "/palpate", kModuleName)) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();  // names the path
      const std::string text = why ? why : path.string() + ": not loadable";
      // The module is there but its segments do not fit (ulimit -v; glibc says "cannot allocate
      // memory" or "failed to map segment", of the module or of a library it needs): the
      // out-of-memory message (command_line.cpp), not "reinstall".
      if (text.find("Cannot allocate memory") != std::string::npos ||
          text.find("failed to map segment") != std::string::npos) {
        throw std::bad_alloc();
      }
      tried += "\n  " + text;
      continue;
    }
    using Entry = const PclCompute* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kEntryPoint));
    if (entry != nullptr) return entry();
    tried += "\n  " + path.string() + ": has no " + kEntryPoint + " (a module of another version)";
    dlclose(handle);
  }
  throw Error(std::string("cannot load Palpate's PCL module ") + kModuleName +
              " (supervoxels, LCCP and VFH), tried:" + tried +
              "\nreinstall Palpate, or build the target palpate_pcl_compute");
}

}  // namespace

const PclCompute& pclCompute() {
  static std::mutex mutex;
  static const PclCompute* table = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (table == nullptr) table = loadModule();  // retried on the next call when it threw
  return *table;
}

}  // namespace palpate::detail

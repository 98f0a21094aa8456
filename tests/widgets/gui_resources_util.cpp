// The desktop tool's resource paths (app/src/resources.h) for the main window's tests: the
// source tree's resources/ folder, which is what the palpate binary finds in a build tree too.

#include <filesystem>
#include <string>

#include "resources.h"

namespace palpate::app {

std::string resourceDir() { return PALPATE_RESOURCES; }
std::string samplesDir() { return (std::filesystem::path(resourceDir()) / "samples").string(); }
std::string defaultStudyPath() {
  return (std::filesystem::path(resourceDir()) / "studies" / "sample_study.yaml").string();
}
std::string paperStudyPath() {
  return (std::filesystem::path(resourceDir()) / "studies" / "paper_study.yaml").string();
}

}  // namespace palpate::app

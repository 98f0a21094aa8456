#include "palpate/study/backend_registry.h"

#include <map>

#include "palpate/core/error.h"

namespace palpate::study {

namespace {
std::map<std::string, TrialBackendFactory>& registry() {
  static std::map<std::string, TrialBackendFactory> r;
  return r;
}
}  // namespace

void registerTrialBackend(const std::string& name, TrialBackendFactory factory) {
  registry()[name] = std::move(factory);
}

std::vector<std::string> trialBackendNames() {
  std::vector<std::string> names;
  for (const auto& [name, f] : registry()) names.push_back(name);
  return names;
}

std::unique_ptr<TrialBackend> makeTrialBackend(const std::string& name,
                                               const StudyDefinition& def) {
  const auto it = registry().find(name);
  if (it == registry().end()) {
    std::string list;
    for (const auto& n : trialBackendNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error(
        "trial backend '" + name + "' is not available in this program (available: " +
        (list.empty() ? std::string("none") : list) +
        "); 'sim' runs the method on the simulated robot, 'fake' is a dry run with synthetic "
        "data: a program offers them by calling registerSimulationBackends() at start-up");
  }
  return it->second(def);
}

}  // namespace palpate::study

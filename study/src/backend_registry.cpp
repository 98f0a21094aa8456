#include "palpate/study/backend_registry.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "palpate/core/error.h"
#include "study_util.h"

namespace palpate::study {

namespace {
std::map<std::string, TrialBackendFactory>& registry() {
  static std::map<std::string, TrialBackendFactory> r;
  return r;
}
std::map<std::string, std::vector<BackendParamSpec>>& paramRegistry() {
  static std::map<std::string, std::vector<BackendParamSpec>> r;
  return r;
}
}  // namespace

void registerTrialBackend(const std::string& name, TrialBackendFactory factory,
                          std::vector<BackendParamSpec> params) {
  registry()[name] = std::move(factory);
  paramRegistry()[name] = std::move(params);
}

std::vector<std::pair<std::string, BackendParamSpec>> backendParamSpecs() {
  std::vector<std::pair<std::string, BackendParamSpec>> all;
  for (const auto& [name, specs] : paramRegistry()) {
    for (const BackendParamSpec& s : specs) all.emplace_back(name, s);
  }
  return all;
}

std::vector<std::string> trialBackendNames() {
  std::vector<std::string> names;
  for (const auto& [name, f] : registry()) names.push_back(name);
  return names;
}

namespace {

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

void checkBackendParams(const StudyDefinition& def) {
  const auto specs = backendParamSpecs();
  if (specs.empty() || !def.backend_params.is_object()) return;
  std::vector<std::string> keys;
  for (const auto& [backend, spec] : specs) keys.push_back(spec.key);
  for (const auto& [key, value] : def.backend_params.items()) {
    const auto line = def.backend_params_lines.find(key);
    const std::string at =
        def.source_path +
        (line == def.backend_params_lines.end() ? std::string()
                                                : ":" + std::to_string(line->second)) +
        ": field 'backend_params." + key + "': ";
    const auto spec = std::find_if(specs.begin(), specs.end(),
                                   [&](const auto& s) { return s.second.key == key; });
    if (spec == specs.end()) {
      const std::string nearest = detail::nearestName(key, keys);
      std::string known;
      for (const auto& [backend, s] : specs) {
        known += (known.empty() ? "" : ", ") + s.key + " (" + backend + ")";
      }
      throw Error(at + "unknown key" +
                  (nearest.empty() ? std::string() : "; did you mean '" + nearest + "'?") +
                  " The backends of this program read: " + known + ". Nothing was created");
    }
    const BackendParamSpec& s = spec->second;
    if (s.number &&
        !(value.is_number() && value.get<double>() >= s.min && value.get<double>() <= s.max)) {
      throw Error(at + "must be a number in [" + number(s.min) + ", " + number(s.max) + "] (" +
                  s.description + "), got " + value.dump().substr(0, 60) + ". Nothing was created");
    }
  }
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

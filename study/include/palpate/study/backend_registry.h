#pragma once

// Trial backends by name, for the command line and the GUI. The registry starts empty: a program
// registers what it offers at start-up, before the first makeTrialBackend, explicitly (no static
// initialisers): registerSimulationBackends() of palpate_study_sim adds "sim" and "fake"; a real
// robot's backend adds itself the same way (docs/architecture.md "How to add a trial backend").

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "palpate/study/study_definition.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

// Builds a backend for a study: the definition carries the method's params (def.method), the
// hand geometry file (def.hand_geometry), the robot backend (def.backend) and backend_params.
using TrialBackendFactory =
    std::function<std::unique_ptr<TrialBackend>(const StudyDefinition& def)>;

// A key of backend_params that a backend reads (docs/robustness.md "Mechanisms"): the study file
// reader refuses a key no registered backend declares, suggesting the nearest declared one, and a
// number outside its range, with the file and line, when the study is created.
struct BackendParamSpec {
  std::string key;          // "fake_fault_rate"
  std::string description;  // "probability that a probe faults"
  // A number in [min, max] when `number`; otherwise any value, checked by the backend itself.
  bool number = false;
  double min = 0, max = 0;
};

// Adds or replaces a backend and the backend_params keys it reads. Not thread-safe: call at
// start-up.
void registerTrialBackend(const std::string& name, TrialBackendFactory factory,
                          std::vector<BackendParamSpec> params = {});

// The backend_params keys of every registered backend, with the backend that reads each (a key
// may be read by several). Empty when no backend is registered.
std::vector<std::pair<std::string, BackendParamSpec>> backendParamSpecs();

// Throws palpate::Error "FILE:LINE: field 'backend_params.KEY': ..." for a key of
// def.backend_params that no registered backend reads (with the nearest key that one does) and for
// a number outside its declared range. `study new`, `run` and `resume` call it before anything is
// written. Nothing is checked when no backend is registered.
void checkBackendParams(const StudyDefinition& def);

// Throws palpate::Error naming the backends available when `name` is not one of them.
std::unique_ptr<TrialBackend> makeTrialBackend(const std::string& name, const StudyDefinition& def);

std::vector<std::string> trialBackendNames();  // sorted

}  // namespace palpate::study

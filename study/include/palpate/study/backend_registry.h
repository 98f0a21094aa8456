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

// Adds or replaces a backend. Not thread-safe: call at start-up.
void registerTrialBackend(const std::string& name, TrialBackendFactory factory);

// Throws palpate::Error naming the backends available when `name` is not one of them.
std::unique_ptr<TrialBackend> makeTrialBackend(const std::string& name, const StudyDefinition& def);

std::vector<std::string> trialBackendNames();  // sorted

}  // namespace palpate::study

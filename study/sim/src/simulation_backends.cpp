#include "palpate/study/sim/simulation_backends.h"

#include <memory>

#include "palpate/study/backend_registry.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/sim/sim_backend.h"

namespace palpate::study {

void registerSimulationBackends() {
  registerTrialBackend("fake", [](const StudyDefinition& def) -> std::unique_ptr<TrialBackend> {
    return std::make_unique<FakeTrialBackend>(fakeBackendParams(def.backend_params));
  });
  registerTrialBackend("sim", [](const StudyDefinition& def) -> std::unique_ptr<TrialBackend> {
    return std::make_unique<SimTrialBackend>(def, simBackendParams(def));
  });
}

}  // namespace palpate::study

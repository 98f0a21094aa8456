#include "palpate/study/sim/simulation_backends.h"

#include <memory>

#include "palpate/study/backend_registry.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/sim/sim_backend.h"

namespace palpate::study {

void registerSimulationBackends() {
  registerTrialBackend(
      "fake",
      [](const StudyDefinition& def) -> std::unique_ptr<TrialBackend> {
        return std::make_unique<FakeTrialBackend>(fakeBackendParams(def.backend_params));
      },
      fakeBackendParamSpecs());
  registerTrialBackend("sim",
                       [](const StudyDefinition& def) -> std::unique_ptr<TrialBackend> {
                         return std::make_unique<SimTrialBackend>(def, simBackendParams(def));
                       },
                       {{"sim_faults", "faults injected at an object's trial (a list)"},
                        {"sim_fault_rate", "probability that a probe faults", true, 0.0, 1.0},
                        {"sim_fault_kinds", "the faults sim_fault_rate draws from (a list)"}});
}

}  // namespace palpate::study

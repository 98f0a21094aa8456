#pragma once

// The simulated trial backends, registered by name in the study's backend registry
// (backend_registry.h): "sim" (sim_backend.h, the method on the simulated robot) and "fake"
// (fake_backend.h, synthetic data for dry runs and tests). Production libraries know neither; a
// program that offers them calls registerSimulationBackends() once at start-up, before its first
// makeTrialBackend (docs/architecture.md "How to add a trial backend").

namespace palpate::study {

// Registers "sim" and "fake" (replacing earlier registrations of those names). Not thread-safe,
// as registerTrialBackend.
void registerSimulationBackends();

}  // namespace palpate::study

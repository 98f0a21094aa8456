#pragma once

// `palpate study run|resume` for the annotation task (study/annotation_task.h): every unfinished
// annotation trial headless, with the scripted annotator of --participant scripted:annotate:RULE
// or of the participant's own `script: annotate:RULE`.

#include <atomic>
#include <string>

#include "palpate/study/session_store.h"
#include "palpate/study/trial_backend.h"

namespace palpate::app {

// Returns false when `stop` was raised (the trial in hand stays active with its strokes).
bool runAnnotationTrials(study::SessionStore& store, study::TrialBackend& backend,
                         const std::string& participant_spec, const std::string& only,
                         const std::atomic<bool>* stop);

}  // namespace palpate::app

// The annotation task's headless run from the command line (study_annotation.h).

#include "study_annotation.h"

#include <iostream>

#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"

namespace palpate::app {

using namespace palpate::study;

bool runAnnotationTrials(SessionStore& store, TrialBackend& backend,
                         const std::string& participant_spec, const std::string& only,
                         const std::atomic<bool>* stop) {
  auto annotatorFor = [&](const ParticipantRow& p) -> std::unique_ptr<Annotator> {
    if (isAnnotationSpec(participant_spec)) return makeScriptedAnnotator(participant_spec);
    if (p.kind == "scripted" && isAnnotationSpec(p.script)) return makeScriptedAnnotator(p.script);
    throw Error("participant " + p.code + " has annotation trials and no annotation script: " +
                (p.kind == "human" ? "humans paint in the GUI; " : "") +
                "for a headless run pass --participant scripted:annotate:RULE (RULE "
                "curvature_decile or normal_edges) or give it 'script: annotate:RULE'");
  };
  AnnotationRunOptions ro;
  ro.participant = only;
  ro.stop = stop;
  ro.progress = [](std::size_t done, std::size_t total, const AnnotationTrialRow& t) {
    std::cerr << "\r[" << done << "/" << total << "] " << t.participant << " " << t.object
              << " annotation " << t.trial_index + 1 << ": done   " << std::flush;
  };
  const AnnotationRunSummary s = runAnnotations(store, backend, annotatorFor, ro);
  std::cerr << "\n";
  std::cout << (s.stopped ? "paused" : "ran") << " " << s.trials_done << " annotation trial(s); "
            << s.trials_total - s.trials_remaining << " of " << s.trials_total << " finished, "
            << s.trials_remaining << " remaining -> " << store.dir()
            << (s.stopped ? " (resume with 'palpate study resume')" : "") << "\n";
  return !s.stopped;
}

}  // namespace palpate::app

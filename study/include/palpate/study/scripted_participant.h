#pragma once

// Scripted participants for headless runs and tests (docs/method.md "Study protocol"). Their trials
// are always recorded with subject_kind = "scripted" and are left out of human analyses unless
// asked for.
//
// Pick file (text, '#' starts a comment), one line per trial:
//     [PARTICIPANT:] OBJECT TRIAL GRASP_ID GRASP_ID ...
// TRIAL is 1-based; a line with "P02:" in front applies to that participant only and wins over
// a line without. The subject selects the listed ids in order and confirms; a line with the
// wrong number of ids makes the confirmation fail with a clear error (nothing is written).
//
// Policy ("scripted:policy"), seeded by the trial's seed, so a resumed selection continues the
// same way: look at the object from a seeded azimuth (one view change), then pick greedily the
// grasp maximizing  antipodal + 0.5 min(1, d_min / D) + 0.2 u,  where d_min is the distance to
// the nearest grasp already picked, D the pool's extent (diagonal of its origins' bounding box)
// and u a seeded uniform number in [0, 1); unreachable grasps are never picked. After the first
// pick it changes its mind once with probability 0.3 (selects the runner-up, then undoes it) and
// looks again from another azimuth halfway. It confirms when it holds n_a grasps: a human-like
// preference for good, spread-out grasps, not the paper's saliency.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "palpate/study/protocol.h"

namespace palpate::study {

class PolicyParticipant : public Subject {
 public:
  std::string kind() const override { return "scripted"; }
  std::string source() const override { return "policy"; }
  SubjectAction next(const SubjectView& view) override;

  // The whole plan for a trial (exposed for tests).
  static std::vector<SubjectAction> plan(const SubjectView& view);

 private:
  std::map<std::int64_t, std::vector<SubjectAction>> plans_;
};

class PickFileParticipant : public Subject {
 public:
  // Reads and checks the file's syntax; throws palpate::Error naming the line.
  PickFileParticipant(const std::string& path, std::string participant);
  std::string kind() const override { return "scripted"; }
  std::string source() const override { return path_; }
  SubjectAction next(const SubjectView& view) override;

 private:
  std::string path_;
  std::string participant_;
  // (participant or "", object, trial 1-based) -> ids
  std::map<std::tuple<std::string, std::string, int>, std::vector<int>> picks_;
};

// What a scripted participant may need besides its spec: the oracle (oracle_participant.h)
// probes through the run's backend and records into its store.
struct ScriptedContext {
  SessionStore* store = nullptr;
  TrialBackend* backend = nullptr;
};

// "scripted:policy", "scripted:oracle" (needs the context, simulator only) or "scripted:FILE" ->
// a subject for one participant. Throws palpate::Error for anything else.
std::unique_ptr<Subject> makeScriptedSubject(const std::string& spec,
                                             const std::string& participant,
                                             const ScriptedContext& context = {});

// Checks a --participant spec before anything is written (the pick file is read and parsed):
// throws palpate::Error naming the spec and the remedy, suggesting "scripted:policy" for a
// misspelt policy ("scripted:polcy").
void checkScriptedSpec(const std::string& spec);

}  // namespace palpate::study

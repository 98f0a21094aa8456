#pragma once

// The informativeness oracle ("scripted:oracle", simulator only; docs/tactile_model.md
// "Oracle"): the paper's assumption that the subject picks the grasps most likely to give
// informative tactile data, made exact. Before picking it probes every grasp of the trial's pool
// on the simulated robot (the same seeds as the execution step, so its probe of a grasp equals
// that grasp's executed probe), records those probes as its own (SessionStore::
// commitOracleProbes; kept apart from the conditions' probes and from human data), ranks them
// by GLCM entropy of both pads (eq. 5-6 with the study's `analysis.glcm`; ties by contact area,
// rankByInformativeness) and
// selects the n_a most informative reachable grasps, then confirms. Recorded as scripted.
// A resumed selection reuses the stored probes and picks the same grasps.

#include <map>
#include <vector>

#include "palpate/study/protocol.h"

namespace palpate::study {

class OracleParticipant : public Subject {
 public:
  // Throws palpate::Error unless the backend is the simulator ("sim").
  OracleParticipant(SessionStore& store, TrialBackend& backend);
  std::string kind() const override { return "scripted"; }
  std::string source() const override { return "oracle"; }
  SubjectAction next(const SubjectView& view) override;

  // The trial's oracle probes: read from the store, or probed now and committed.
  std::vector<OracleProbe> probePool(const TrialRow& trial, const GraspPool& pool);

 private:
  SessionStore& store_;
  TrialBackend& backend_;
  GlcmParams glcm_;  // the study's analysis section: what "informative" is measured with
  std::map<std::int64_t, std::vector<int>> picks_;  // trial id -> the ids it selects, in order
};

}  // namespace palpate::study

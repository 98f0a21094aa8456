#pragma once

// The executed probes of one trial as the operator inspects them (docs/operator_view.md "Probes
// of a trial"): every probe the conditions' execution step recorded, grouped by
// the set that chose it (the participant's picks, then the study's conditions; a grasp chosen by
// two sets is one probe, listed under both), with the figures the analysis computed for it from
// the trial's metric rows: the GLCM entropy (eq. 5-6), the matched pair (each condition grasp's
// nearest participant grasp, as Table I pairs them) and their VFH cosine (eq. 4), or the recorded
// reason a figure is missing. The informativeness oracle's own probes of the whole pool are not
// part of any group (they are counted apart). UI-free: the GUI's operator panel reads this.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "palpate/core/glcm.h"
#include "palpate/study/session_store.h"

namespace palpate::study {

// One side of a matched pair as seen from a probe.
struct ProbePairing {
  std::string condition;  // the metric row's condition ("algorithm" | "random" | "top_ranked")
  int grasp_id = -1;      // the other grasp of the pair
  double cosine_similarity = std::numeric_limits<double>::quiet_NaN();  // eq. 4; NaN when missing
  std::string missing_reason;  // the analysis' reason when the cosine is missing ("" otherwise)
};

struct TrialProbeRow {
  int grasp_id = -1;
  std::vector<std::string> conditions;      // every set of the trial that has this grasp
  ProbeResult probe;                        // as stored: ok, fault and its step, both pads
  std::array<int, 2> contact_taxels{0, 0};  // localized contact points per pad
  // Eq. 5-6, mean of the pads (bits), NaN when missing with entropy_missing_reason. From the
  // trial's metric rows when one covers this probe (entropy_from_metrics), else (the trial's
  // metrics are not computed yet, or no condition grasp was matched to this participant grasp)
  // core's probeEntropy of the stored probe, the function the sim backend's comparison uses.
  double entropy_bits = std::numeric_limits<double>::quiet_NaN();
  bool entropy_from_metrics = false;
  std::string entropy_missing_reason;
  // A condition's probe: its one pair (the nearest participant grasp). A participant's probe:
  // every condition grasp whose nearest participant grasp it is, in condition order. Empty with
  // pairing_note saying why.
  std::vector<ProbePairing> pairs;
  std::string pairing_note;
};

struct TrialProbeGroup {
  std::string condition;       // kHumanSelection or toString(Condition)
  std::string label;           // as the report names it ("Ours", "Participant (scripted: ...)")
  std::vector<int> grasp_ids;  // the set, in its order
  std::vector<TrialProbeRow> rows;  // its executed grasps, in set order
};

struct TrialProbes {
  std::int64_t trial_id = 0;
  bool metrics = false;  // the trial's metric rows exist (the figures are the analysis')
  std::vector<TrialProbeGroup> groups;  // the participant's first, then the study's conditions
  std::size_t probes = 0;               // distinct executed probes in the groups
  std::size_t oracle_probes = 0;        // the oracle's own pool probes (not in the groups)
  GlcmParams glcm;  // the study's analysis.glcm: the entropy of a probe before the metrics
  bool empty() const { return probes == 0; }
  // The row of `grasp_id` in the group of `condition`; nullptr when absent.
  const TrialProbeRow* find(const std::string& condition, int grasp_id) const;
};

// The trial's sets and executed probes from the store (typed reads and the trial's metric rows).
// Throws palpate::Error for an unknown trial or a stored probe that fails its checksum.
TrialProbes loadTrialProbes(const SessionStore& store, std::int64_t trial_id);

// Adds one probe that has just been executed (and not read back from the store: the GUI's live
// view while the worker owns the store) to every group whose set has its grasp, with entropy
// from core's probeEntropy and no pairs yet. Returns the number of groups that list it; a probe
// already listed (read from the store, perhaps with the metrics' figures) is kept as it is.
std::size_t addExecutedProbe(TrialProbes& probes, const ProbeResult& probe);

}  // namespace palpate::study

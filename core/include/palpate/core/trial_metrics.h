#pragma once

// The paper's comparison of algorithm and human grasps (IV): Table I (position and orientation
// error of each algorithm grasp to its nearest human grasp) and Fig. 7 (cosine similarity of the
// tactile descriptors of matched probes; GLCM entropy of the tactile images).

#include <cstddef>
#include <string>
#include <vector>

#include "palpate/core/glcm.h"
#include "palpate/core/statistics.h"
#include "palpate/core/tactile_data.h"
#include "palpate/core/tactile_descriptor.h"
#include "palpate/core/types.h"

namespace palpate {

struct TrialMetricsParams {
  // Human grasps whose origins are this close to the nearest one count as tied, and the tie is
  // broken by phi, then by order (m), >= 0.
  double tie_tolerance = 1e-9;
};

// An algorithm grasp and its nearest human grasp.
struct GraspMatch {
  int algorithm_id = -1;
  int human_id = -1;
  std::size_t algorithm_index = 0;  // into the algorithm set
  std::size_t human_index = 0;      // into the human set
  double position_error = 0.0;      // origin distance (m)
  double phi = 0.0;                 // eq. 3 (rad)
  double geodesic = 0.0;            // rad
  double jaw_symmetric = 0.0;       // rad
};

// One Table I row: per-trial averages over the algorithm grasps.
struct TrialMetrics {
  std::vector<GraspMatch> matches;  // one per algorithm grasp, in its order
  double position_error_m = 0.0;
  double orientation_error_phi = 0.0;            // rad
  double orientation_error_geodesic = 0.0;       // rad
  double orientation_error_jaw_symmetric = 0.0;  // rad
};

// Throws palpate::Error for an empty set or a non-finite / non-rotation grasp frame.
TrialMetrics computeTrialMetrics(const std::vector<Grasp>& human,
                                 const std::vector<Grasp>& algorithm,
                                 const TrialMetricsParams& params = {});

struct TactileComparisonParams {
  TactileDescriptorParams descriptor;
  GlcmParams glcm;
  WilcoxonParams wilcoxon;
  // What the two sets are called in the missing reasons ("<label> probe: ...").
  std::string algorithm_label = "algorithm";
  std::string human_label = "human";
};

// The tactile figures of one matched pair. Missing values are NaN with a reason.
struct TactileMatch {
  int algorithm_id = -1;
  int human_id = -1;
  double cosine = 0.0;  // eq. 4; NaN when either descriptor is missing
  std::string missing_reason;
  double algorithm_entropy = 0.0;  // probe entropy (bits), NaN when missing
  double human_entropy = 0.0;
};

struct ProbeFigures {
  int grasp_id = -1;
  bool probed = false;      // a probe was given for this grasp
  bool descriptor = false;  // the descriptor exists (both pads touched)
  std::string missing_reason;
  ProbeEntropy entropy;  // NaN when not probed
};

struct TactileComparison {
  std::vector<TactileMatch> matches;           // one per GraspMatch, same order
  std::vector<ProbeFigures> algorithm_probes;  // one per algorithm grasp, in its order
  std::vector<ProbeFigures> human_probes;      // one per human grasp, in its order
  Summary cosine;                              // over matches (Fig. 7 left: mean +- SE)
  Summary algorithm_entropy;                   // over algorithm probes (bits)
  Summary human_entropy;                       // over human probes (bits)
  WilcoxonResult entropy_test;                 // algorithm vs matched human probe entropy
};

// Probes are found by grasp id within each set; a grasp without a probe is reported as missing,
// and so is a faulted probe (ok = false: "probe faulted at <step>: <fault>"), whose pads are no
// tactile data.
// Throws palpate::Error for duplicate probe ids within a set, a probe for a grasp not in its set,
// or malformed observations.
TactileComparison compareTactile(const TrialMetrics& metrics, const std::vector<Grasp>& human,
                                 const std::vector<Grasp>& algorithm,
                                 const std::vector<ProbeObservation>& human_probes,
                                 const std::vector<ProbeObservation>& algorithm_probes,
                                 const TactileComparisonParams& params = {});

}  // namespace palpate

#pragma once

// The informativeness oracle's record of one pool grasp (docs/tactile_model.md "Oracle"): what
// the probe of that grasp acquired, as the oracle ranks it. The oracle probes the whole pool of a
// trial on the simulator; these records are kept apart from the conditions' probes.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "palpate/core/glcm.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

struct OracleProbe {
  int grasp_id = -1;
  bool ok = true;     // false: the probe faulted (`fault` says why); it is never picked
  std::string fault;  // "" when ok
  // Eq. 5-6 (the study's GLCM: by default d = 1, theta = 0, 8 levels over 0-5 psi), mean of
  // the two pads (bits); NaN when faulted.
  double entropy_bits = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 2> pad_entropy_bits{std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::quiet_NaN()};
  std::array<int, 2> contact_taxels{0, 0};  // localized contact points per pad
  double contact_area_m2 = 0.0;             // both pads' contact taxels x the taxel area
};

// The figures of one executed probe, its entropy with `glcm` (the study's analysis section; the
// default is the paper's). taxel_area_m2 > 0.
OracleProbe oracleFigures(const ProbeResult& probe, double taxel_area_m2,
                          const GlcmParams& glcm = {});

// Grasp ids from most to least informative: probes that ran to the end with a finite entropy,
// by entropy (highest first), ties by contact area (larger first), then by id (smaller first).
// Faulted probes are left out.
std::vector<int> rankByInformativeness(const std::vector<OracleProbe>& probes);

// What the oracle selects: the first n_a of rankByInformativeness that the pool marks reachable
// (fewer when fewer are usable).
std::vector<int> oraclePicks(const std::vector<OracleProbe>& probes, const GraspPool& pool,
                             int n_a);

}  // namespace palpate::study

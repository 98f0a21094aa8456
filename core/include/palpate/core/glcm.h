#pragma once

// Tactile image entropy (paper IV, eq. 5-6; docs/method.md "Metrics"): the pressure image of a pad is
// quantized with the sensor's fixed limits into L grey levels, the grey-level co-occurrence matrix
// (GLCM) at offset d = 1, theta = 0 (the right neighbour, along the pad's 55 mm side) is counted,
// not symmetrized, normalized to probabilities, and E = -sum p log2 p (bits).

#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "palpate/core/tactile_data.h"

namespace palpate {

struct GlcmParams {
  double min_kpa = 0.0;        // pressure mapped to level 0 (kPa); sensor limit, not the image's
  double max_kpa = 34.473786;  // pressure at the top of level L-1 (kPa): 5 psi full scale
  int levels = 8;              // L, in [2, 256]
  int dx = 1;                  // column offset (d cos theta): theta = 0, d = 1 -> (1, 0)
  int dy = 0;                  // row offset (-d sin theta)
  bool symmetric = false;      // count (j, i) with every (i, j) (the paper: no)
};

// Quantized image: level floor((p - min) / (max - min) L) clamped to [0, L-1]; -1 for a NaN
// taxel (no reading). Throws palpate::Error for infinite pressures or bad limits.
Eigen::MatrixXi quantizePressure(const Eigen::MatrixXd& pressure_kpa,
                                 const GlcmParams& params = {});

struct Glcm {
  Eigen::MatrixXd p;      // L x L, p(i, j) = CM(i, j) / pairs (eq. 5 normalized); zero if no pairs
  std::size_t pairs = 0;  // pixel pairs counted (both inside the image and both with a reading)
};

// GLCM of a quantized image (levels in [0, levels), -1 = no reading). Throws palpate::Error for an
// empty image, a level outside [-1, levels) or bad params.
Glcm computeGlcm(const Eigen::MatrixXi& levels_image, const GlcmParams& params = {});

// E = -sum p log2 p over p > 0 (eq. 6), in bits, in [0, 2 log2 L]; NaN when there are no pairs
// (e.g. a one-column image): "no texture measured" is not "no texture".
double glcmEntropy(const Glcm& glcm);

// Quantize + GLCM + entropy of one pad's pressure image (bits).
double tactileImageEntropy(const Eigen::MatrixXd& pressure_kpa, const GlcmParams& params = {});

struct ProbeEntropy {
  std::array<double, 2> pads{};  // per pad (bits); NaN when a pad has no pairs
  double probe = 0.0;  // mean of the pads' finite entropies (bits); NaN when neither is finite
};
// Entropy of both pads of a probe; the pressure images must be `geometry`-sized.
ProbeEntropy probeEntropy(const ProbeObservation& probe, const GlcmParams& params = {},
                          const PadGeometry& geometry = {});

}  // namespace palpate

#include "palpate/hardware/sim/foam_spread.h"

#include <cmath>
#include <string>

#include "palpate/core/error.h"

namespace palpate::hw {
namespace {

// w[i][j]: the share of cell i's load that lands on cell j along one axis (n cells of `pitch`),
// the Gaussian's mass over cell j, renormalized over the n cells.
std::vector<std::vector<double>> axisWeights(int n, double pitch, double sigma) {
  std::vector<std::vector<double>> w(static_cast<std::size_t>(n),
                                     std::vector<double>(static_cast<std::size_t>(n), 0.0));
  const double s = sigma * std::sqrt(2.0);
  for (int i = 0; i < n; ++i) {
    double total = 0.0;
    for (int j = 0; j < n; ++j) {
      const double a = ((j - i) - 0.5) * pitch, b = ((j - i) + 0.5) * pitch;
      w[i][j] = 0.5 * (std::erf(b / s) - std::erf(a / s));
      total += w[i][j];
    }
    for (double& v : w[i]) v /= total;
  }
  return w;
}

}  // namespace

std::vector<double> spreadLoad(const std::vector<double>& kpa, const PadGeometry& g, double sigma) {
  if (!(sigma >= 0) || !std::isfinite(sigma)) {
    throw Error("foam spread: sigma = " + std::to_string(sigma) + " m must be >= 0 (0 = none)");
  }
  if (kpa.size() != static_cast<std::size_t>(g.taxels())) {
    throw Error("foam spread: " + std::to_string(kpa.size()) + " values for " +
                std::to_string(g.taxels()) + " taxels");
  }
  if (sigma == 0.0) return kpa;
  const auto wu = axisWeights(g.cols, g.pitchX(), sigma);
  const auto wv = axisWeights(g.rows, g.pitchY(), sigma);
  // Along u (columns), then along v (rows). The cells have equal areas, so pressure spreads as
  // load does.
  std::vector<double> tmp(kpa.size(), 0.0), out(kpa.size(), 0.0);
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double p = kpa[static_cast<std::size_t>(r * g.cols + c)];
      if (p == 0.0) continue;
      for (int k = 0; k < g.cols; ++k)
        tmp[static_cast<std::size_t>(r * g.cols + k)] += p * wu[c][k];
    }
  }
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double p = tmp[static_cast<std::size_t>(r * g.cols + c)];
      if (p == 0.0) continue;
      for (int k = 0; k < g.rows; ++k)
        out[static_cast<std::size_t>(k * g.cols + c)] += p * wv[r][k];
    }
  }
  return out;
}

}  // namespace palpate::hw

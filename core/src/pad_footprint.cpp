#include "palpate/core/pad_footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <omp.h>

#include "palpate/core/error.h"
#include "parallel_failure.h"

namespace palpate {

PadFootprint padFootprint(const Cloud& object, const Grasp& grasp, const HandGeometry& hand,
                          const PadFootprintParams& params) {
  if (params.cells_along < 1 || params.cells_across < 1 || !(params.jaw_margin >= 0)) {
    throw Error("pad footprint: cells_along and cells_across must be >= 1 and jaw_margin >= 0 m");
  }
  const Pose grasp_from_base = grasp.frame.inverse();
  const double half_y = 0.5 * grasp.width + params.jaw_margin;
  const double half_z = 0.5 * hand.pad_width;
  const double tip = hand.tipOffset(), palm = hand.palmOffset();
  const double half_len = 0.5 * hand.pad_length;
  std::vector<char> hit(static_cast<std::size_t>(params.cells_along * params.cells_across), 0);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  PadFootprint out;
  for (const PointT& p : object) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d q = grasp_from_base * Eigen::Vector3d(p.x, p.y, p.z);
    if (std::abs(q.y()) > half_y || std::abs(q.z()) > half_z || q.x() < palm || q.x() > tip) {
      continue;
    }
    ++out.points;
    lo = std::min(lo, q.x());
    hi = std::max(hi, q.x());
    if (std::abs(q.x()) > half_len) continue;  // between the fingers but not facing the pad
    const int u =
        std::min(params.cells_along - 1,
                 static_cast<int>((q.x() + half_len) / hand.pad_length * params.cells_along));
    const int v =
        std::min(params.cells_across - 1,
                 static_cast<int>((q.z() + half_z) / hand.pad_width * params.cells_across));
    hit[static_cast<std::size_t>(v * params.cells_along + u)] = 1;
  }
  std::size_t covered = 0;
  for (char h : hit) covered += h != 0;
  out.coverage = static_cast<double>(covered) / static_cast<double>(hit.size());
  out.offset_m = out.points > 0 ? 0.5 * (lo + hi) : std::numeric_limits<double>::quiet_NaN();
  return out;
}

std::vector<PadFootprint> padFootprints(const Cloud& object, const std::vector<Grasp>& grasps,
                                        const HandGeometry& hand, int threads,
                                        const PadFootprintParams& params) {
  std::vector<PadFootprint> out(grasps.size());
  detail::ParallelFailure failure;
#pragma omp parallel for schedule(dynamic, 8) \
    num_threads(threads > 0 ? threads : omp_get_max_threads())
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(grasps.size()); ++i) {
    failure.run([&] { out[i] = padFootprint(object, grasps[i], hand, params); });
  }
  failure.rethrow();
  return out;
}

}  // namespace palpate

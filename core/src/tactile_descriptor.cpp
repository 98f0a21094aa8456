#include "palpate/core/tactile_descriptor.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>
#include <utility>

#include "palpate/core/error.h"
#include "pcl_compute.h"

namespace palpate {
namespace {

void checkParams(const TactileDescriptorParams& p) {
  std::ostringstream os;
  if (p.grid_x < 2 || p.grid_y < 2) {
    os << "tactile descriptor: the sampling grid " << p.grid_x << " x " << p.grid_y
       << " must be at least 2 x 2 (default: 20 x 20)";
  } else if (!(std::isfinite(p.viewpoint_height) && p.viewpoint_height > 0.0)) {
    os << "tactile descriptor: viewpoint_height " << p.viewpoint_height
       << " m must be positive (default: 0.1)";
  } else if (p.min_contact_points < 1) {
    os << "tactile descriptor: min_contact_points must be at least 1 (default 1)";
  }
  if (!os.str().empty()) throw Error(os.str());
}

}  // namespace

std::array<float, kVfhBins> computeVfh(const pcl::PointCloud<pcl::PointNormal>& patch,
                                       const Eigen::Vector3f& viewpoint, bool normalize_distance,
                                       bool fill_size_component) {
  if (patch.size() < 2) {
    throw Error("VFH: the patch has " + std::to_string(patch.size()) +
                " point(s); VFH needs at least 2");
  }
  if (!viewpoint.allFinite()) throw Error("VFH: the viewpoint must be finite (m)");
  for (std::size_t i = 0; i < patch.size(); ++i) {
    const auto& p = patch[i];
    if (!p.getVector3fMap().allFinite() || !p.getNormalVector3fMap().allFinite()) {
      throw Error("VFH: patch point " + std::to_string(i) + " or its normal is not finite");
    }
  }
  // VFHEstimation (in the PCL module, pcl_compute.h) reads points and normals from separate
  // clouds; PointNormal serves as both.
  detail::VfhInput in;
  in.cloud = std::make_shared<pcl::PointCloud<pcl::PointNormal>>(patch);
  in.cloud->is_dense = true;
  in.viewpoint = viewpoint;
  // PCL 1.13 subtracts its own centroid, which has w = 1, from the viewpoint (w = 0) before
  // normalizing, so the viewpoint direction is dominated by the -1 in w (for a patch 0.1 m below
  // the viewpoint it is (0, 0, 0.1, -1) / 1.005 and every normal falls in one wrong bin), and it
  // uses the mean of the normals without normalizing it. Passing the centroid (w = 0) and the unit
  // mean normal gives the descriptor the VFH paper defines; nothing else changes.
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero(), mean_normal = Eigen::Vector3f::Zero();
  for (const auto& p : patch) {
    centroid += p.getVector3fMap();
    mean_normal += p.getNormalVector3fMap();
  }
  centroid /= static_cast<float>(patch.size());
  if (mean_normal.norm() < 1e-6f) throw Error("VFH: the patch normals cancel out");
  mean_normal.normalize();
  in.centroid = centroid;
  in.mean_normal = mean_normal;
  in.normalize_distance = normalize_distance;
  in.fill_size_component = fill_size_component;
  std::array<float, kVfhBins> h;
  PALPATE_CHECK(detail::pclCompute().vfh(in, h), "VFH: PCL returned no signature");
  return h;
}

TactileDescriptor computeTactileDescriptor(const ProbeObservation& probe,
                                           const TactileDescriptorParams& params) {
  checkParams(params);
  TactileDescriptor d;
  d.grasp_id = probe.grasp_id;
  const PadGeometry& pad = params.fit.pad;
  const Eigen::Vector3f viewpoint(0.0f, 0.0f, static_cast<float>(params.viewpoint_height));
  std::vector<std::string> missing;
  for (int k = 0; k < 2; ++k) {
    const PadObservation& obs = probe.pads[k];
    const std::string what =
        "probe of grasp " + std::to_string(probe.grasp_id) + " pad " + std::to_string(k);
    checkPadObservation(obs, pad, what);
    PadSurface& ps = d.pads[k];
    if (obs.contact_points.size() < params.min_contact_points) {
      missing.push_back(
          "pad " + std::to_string(k) + " has " + std::to_string(obs.contact_points.size()) +
          " contact point(s), fewer than " + std::to_string(params.min_contact_points));
      continue;
    }
    ps.contact = true;
    ps.fit = fitPadSurface(obs.contact_points, params.fit);
    pcl::PointCloud<pcl::PointNormal> patch;
    if (params.sample_contact_bounds) {
      // At least two pitches wide so that a single row of taxels still gives a 2D patch.
      auto widen = [](double lo, double hi, double min_size, double limit) {
        const double c = 0.5 * (lo + hi), half = std::max(0.5 * (hi - lo), 0.5 * min_size);
        return std::pair<double, double>(std::max(c - half, -limit), std::min(c + half, limit));
      };
      const auto [x0, x1] = widen(ps.fit.min_x, ps.fit.max_x, 2 * pad.pitchX(), 0.5 * pad.length);
      const auto [y0, y1] = widen(ps.fit.min_y, ps.fit.max_y, 2 * pad.pitchY(), 0.5 * pad.width);
      patch = sampleSurface(ps.fit.surface, params.grid_x, params.grid_y, x0, x1, y0, y1);
    } else {
      patch = sampleSurface(ps.fit.surface, params.grid_x, params.grid_y);
    }
    ps.vfh = computeVfh(patch, viewpoint, params.normalize_distance, params.fill_size_component);
  }
  if (!missing.empty()) {
    std::string reason = "no contact: ";
    for (std::size_t i = 0; i < missing.size(); ++i) reason += (i ? "; " : "") + missing[i];
    d.missing_reason = reason;
    return d;
  }
  d.values.reserve(kTactileDescriptorSize);
  for (int k = 0; k < 2; ++k)
    for (float v : d.pads[k].vfh) d.values.push_back(v);
  return d;
}

std::vector<TactileDescriptor> computeTactileDescriptors(
    const std::vector<ProbeObservation>& probes, const TactileDescriptorParams& params) {
  checkParams(params);
  std::vector<TactileDescriptor> out(probes.size());
  std::vector<std::exception_ptr> errors(probes.size());
  const long n = static_cast<long>(probes.size());
#pragma omp parallel for schedule(dynamic)
  for (long i = 0; i < n; ++i) {
    try {
      out[i] = computeTactileDescriptor(probes[i], params);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  // The first failing probe in input order, whatever thread found it.
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

double cosineSimilarity(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) {
    throw Error("cosine similarity: the descriptors have " + std::to_string(a.size()) + " and " +
                std::to_string(b.size()) + " values; they must be non-empty and the same size " +
                "(616 for two pads)");
  }
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) {
      throw Error("cosine similarity: value " + std::to_string(i) + " is not finite");
    }
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  if (aa == 0.0 || bb == 0.0) {
    throw Error(
        "cosine similarity: a descriptor is all zeros; a probe without contact has no "
        "descriptor and must be reported as missing");
  }
  return std::clamp(ab / (std::sqrt(aa) * std::sqrt(bb)), -1.0, 1.0);
}

}  // namespace palpate

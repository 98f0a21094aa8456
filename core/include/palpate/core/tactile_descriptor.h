#pragma once

// Tactile descriptor (paper IV, eq. 4; docs/method.md "Metrics"): each pad's fitted contact surface,
// sampled on a grid in pad coordinates with normals from its derivatives, encoded as a PCL
// Viewpoint Feature Histogram (308 bins) seen from 0.1 m above the pad centre; the two pads'
// histograms concatenated give 616 numbers. A probe whose pads did not both touch the object has no
// descriptor (reported missing, never zeros: a zero vector would make eq. 4 meaningless).

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

#include "palpate/core/surface_fit.h"
#include "palpate/core/tactile_data.h"

namespace palpate {

constexpr int kVfhBins = 308;
constexpr int kTactileDescriptorSize = 2 * kVfhBins;  // 616

struct TactileDescriptorParams {
  SurfaceFitParams fit;                // includes the pad geometry
  int grid_x = 20;                     // samples along x (default: 20), >= 2
  int grid_y = 20;                     // samples along y (default: 20), >= 2
  double viewpoint_height = 0.1;       // viewpoint above the pad centre along pad z (m)
  std::size_t min_contact_points = 1;  // fewer contact points on a pad = no contact, >= 1
  // false: the grid spans the whole pad (docs/method.md "Metrics"); true: only the contact points' bounding box
  // (widened to at least two taxel pitches), which keeps the extrapolated part out of the VFH.
  bool sample_contact_bounds = false;
  bool normalize_distance = false;  // PCL VFHEstimation defaults
  bool fill_size_component = false;
};

// VFH of one sampled patch (pad frame) from `viewpoint` (pad frame, m). Throws palpate::Error for
// fewer than 2 points or non-finite points/normals.
std::array<float, kVfhBins> computeVfh(const pcl::PointCloud<pcl::PointNormal>& patch,
                                       const Eigen::Vector3f& viewpoint,
                                       bool normalize_distance = false,
                                       bool fill_size_component = false);

struct PadSurface {
  bool contact = false;               // at least min_contact_points contact points
  SurfaceFit fit;                     // valid when contact
  std::array<float, kVfhBins> vfh{};  // valid when contact
};

struct TactileDescriptor {
  int grasp_id = -1;
  std::array<PadSurface, 2> pads;
  std::vector<double> values;  // 616 when valid, empty when missing
  std::string missing_reason;  // why it is missing ("" when valid)
  bool valid() const { return values.size() == static_cast<std::size_t>(kTactileDescriptorSize); }
};

// Throws palpate::Error for bad params or a malformed observation (wrong image size, non-finite or
// out-of-pad contact points); a pad without contact is not an error: the descriptor is missing.
TactileDescriptor computeTactileDescriptor(const ProbeObservation& probe,
                                           const TactileDescriptorParams& params = {});

// Descriptors of many probes (OpenMP over probes; the same result for any thread count).
std::vector<TactileDescriptor> computeTactileDescriptors(
    const std::vector<ProbeObservation>& probes, const TactileDescriptorParams& params = {});

// Cosine similarity (eq. 4) <f1, f2> / (|f1| |f2|), in [-1, 1]. Throws palpate::Error for
// different sizes, empty, non-finite or zero-norm vectors.
double cosineSimilarity(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace palpate

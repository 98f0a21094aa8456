#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate {

// The k nearest finite neighbours of every point of a cloud (ties by index), the point itself
// first. Rows are not sorted by distance, but the first `inner` entries are the inner nearest
// (region growing uses them). Built once per cloud and shared by normal estimation, region
// growing and the saliency test.
struct NeighbourTable {
  int k = 0;                    // entries per point
  int inner = 0;                // the first `inner` entries of a row are its inner nearest
  std::vector<int> indices;     // size() * k; -1 pads rows of non-finite points or tiny clouds
  std::vector<float> sq_dists;  // squared distances (m^2), same layout
  std::size_t size() const { return k > 0 ? indices.size() / static_cast<std::size_t>(k) : 0; }
  const int* row(std::size_t i) const { return indices.data() + i * static_cast<std::size_t>(k); }
  const float* rowDists(std::size_t i) const {
    return sq_dists.data() + i * static_cast<std::size_t>(k);
  }
};

// Builds the table (exact search on a uniform grid, OpenMP over points). inner <= 0 or >= k:
// rows sorted by (distance, index) instead. Non-finite points get a row of -1 and are never
// anyone's neighbour. Throws palpate::Error when k < 1 or the cloud has no finite point.
NeighbourTable nearestNeighbours(const Cloud& cloud, int k, int inner = 0);

// Normal and curvature estimation (paper III-B; docs/method.md "Smooth regions").
struct NormalParams {
  // Neighbours for the PCA normal, [3, 200]. k = 50 keeps Kinect-noise from shattering faces into
  // fragments (on milk_color.pcd k = 30 gives 1,790 regions, k = 50 gives 7).
  int k = 50;
  // The normal scale (m), >= 0. When > 0, every neighbour within this radius is used instead of the
  // k nearest (at least 3 of them; fewer -> no normal). This is the parameter that matters most
  // on real data: too large (15 mm on the milk carton) and region growing merges whole objects.
  double radius = 0.0;
  // Take the normals stored in the cloud (e.g. sampled from a mesh) instead of estimating them;
  // curvature is still estimated from the neighbourhood. Throws when the cloud has no finite one.
  bool use_cloud_normals = false;
};

struct Normals {
  // Per input point: unit normal oriented away from `centroid` ("seen from the object's 3D
  // centroid", paper III-C); NaN where none could be estimated (non-finite point, collinear or
  // too small neighbourhood).
  std::vector<Eigen::Vector3f> normal;
  // Per input point: surface variation lambda0 / (lambda0 + lambda1 + lambda2), in [0, 1/3];
  // NaN where the normal is NaN.
  std::vector<float> curvature;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of the finite points (m)
  std::size_t finite_points = 0;                       // points with finite coordinates
  std::size_t with_normal = 0;                         // points with a finite normal
};

// Estimates normals and curvature. Throws palpate::Error on an empty cloud, a cloud without
// finite points, fewer than 3 finite points, all points collinear (no surface), bad params, or
// use_cloud_normals with no finite normal in the cloud. The second form reuses a table whose k
// is at least params.k (radius mode searches its own neighbourhoods).
Normals computeNormals(const Cloud& cloud, const NormalParams& params = {});
Normals computeNormals(const Cloud& cloud, const NeighbourTable& table, const NormalParams& params);

// PCA normal of a point set (smallest-eigenvalue eigenvector of the covariance), oriented away
// from `viewpoint_inside`; NaN when the set has fewer than 3 points or is collinear.
Eigen::Vector3d pcaNormal(const Cloud& cloud, const std::vector<int>& indices,
                          const Eigen::Vector3d& viewpoint_inside);

namespace detail {
// Shared input checks: throws palpate::Error naming `what` when the cloud is empty, has no finite
// point, fewer than 3 finite points, or all finite points on a line. Returns the finite count.
std::size_t checkSurfaceCloud(const Cloud& cloud, const std::string& what);
}  // namespace detail

}  // namespace palpate

// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "palpate/core/normals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <pcl/kdtree/kdtree_flann.h>
#include <Eigen/Eigenvalues>

#include "neighbour_grid.h"
#include "palpate/core/error.h"
#include "parallel_failure.h"

namespace palpate {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool isFinitePoint(const PointT& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

std::vector<int> finiteIndices(const Cloud& cloud) {
  std::vector<int> out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (isFinitePoint(cloud[i])) out.push_back(static_cast<int>(i));
  return out;
}

// Eigen decomposition of the covariance of `n` neighbours, centred on the first for precision.
// Returns false when the neighbourhood is too small or collinear.
bool pcaOf(const Cloud& cloud, const int* idx, int n, Eigen::Vector3d& normal, double& curvature) {
  if (n < 3) return false;
  const Eigen::Vector3d origin = cloud[idx[0]].getVector3fMap().cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
  int count = 0;
  for (int j = 0; j < n; ++j) {
    if (idx[j] < 0) continue;
    const Eigen::Vector3d d = cloud[idx[j]].getVector3fMap().cast<double>() - origin;
    sum += d;
    sq.noalias() += d * d.transpose();
    ++count;
  }
  if (count < 3) return false;
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d cov = sq / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  const double total = ev.sum();
  // Collinear (or coincident) neighbourhood: the two smallest spreads vanish against the largest.
  if (!(total > 0.0) || ev[1] <= 1e-10 * ev[2]) return false;
  normal = es.eigenvectors().col(0);
  curvature = ev[0] / total;
  return normal.allFinite();
}

Eigen::Vector3d finiteCentroid(const Cloud& cloud) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : cloud) {
    if (!isFinitePoint(p)) continue;
    c += p.getVector3fMap().cast<double>();
    ++n;
  }
  return n > 0 ? Eigen::Vector3d(c / static_cast<double>(n)) : c;
}

void orientAway(Eigen::Vector3d& n, const Eigen::Vector3d& p, const Eigen::Vector3d& centre) {
  if (n.dot(p - centre) < 0.0) n = -n;
}

void checkParams(const NormalParams& params) {
  if (params.k < 3 || params.k > 200) {
    throw Error("normal estimation: k = " + std::to_string(params.k) +
                " neighbours is out of range; use 3 to 200 (the paper uses 50)");
  }
  if (!(params.radius >= 0.0) || !std::isfinite(params.radius) || params.radius > 1.0) {
    std::ostringstream os;
    os << "normal estimation: radius = " << params.radius
       << " m is not valid; use 0 (k nearest) or a scale in metres such as 0.01";
    throw Error(os.str());
  }
}

}  // namespace

namespace detail {

std::size_t checkSurfaceCloud(const Cloud& cloud, const std::string& what) {
  if (cloud.empty()) throw Error(what + ": the cloud is empty; pass an object cloud with points");
  const std::vector<int> finite = finiteIndices(cloud);
  if (finite.empty()) {
    throw Error(what + ": none of the " + std::to_string(cloud.size()) +
                " points has finite coordinates (all NaN); check the capture or the file");
  }
  if (finite.size() < 3) {
    throw Error(what + ": only " + std::to_string(finite.size()) +
                " finite point(s); a surface needs at least 3 (better thousands)");
  }
  // All points on one line (or one spot): there is no surface and no normal anywhere.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : finite) mean += cloud[i].getVector3fMap().cast<double>();
  mean /= static_cast<double>(finite.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : finite) {
    const Eigen::Vector3d d = cloud[i].getVector3fMap().cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov / static_cast<double>(finite.size()));
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  if (ev[1] <= 1e-10 * ev[2] || ev[2] <= 0.0) {
    throw Error(what + ": all " + std::to_string(finite.size()) +
                " finite points lie on a line (or one spot), so no surface normal exists; pass "
                "a cloud of a surface");
  }
  return finite.size();
}

}  // namespace detail

NeighbourTable nearestNeighbours(const Cloud& cloud, int k, int inner) {
  if (k < 1) throw Error("neighbour table: k = " + std::to_string(k) + " must be at least 1");
  if (inner <= 0 || inner > k) inner = k;
  const std::vector<int> finite = finiteIndices(cloud);
  if (finite.empty()) throw Error("neighbour table: the cloud has no finite point");
  const std::size_t n = cloud.size();
  NeighbourTable table;
  table.k = k;
  table.inner = inner;
  table.indices.assign(n * static_cast<std::size_t>(k), -1);
  table.sq_dists.assign(n * static_cast<std::size_t>(k), std::numeric_limits<float>::infinity());
  const detail::NeighbourGrid grid(cloud, finite, std::max(1.0, k / 25.0));
  const long long m = static_cast<long long>(finite.size());
  detail::ParallelFailure failure;  // docs/architecture.md, "Exceptions and OpenMP regions"
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<float> d2;
    detail::NeighbourGrid::Scratch scratch;
#pragma omp for schedule(static)
    for (long long f = 0; f < m; ++f)
      failure.run([&] {
        const std::size_t i = static_cast<std::size_t>(grid.cellOrder()[f]);
        grid.knn(cloud[i].getVector3fMap(), k, inner < k ? inner : 0, idx, d2, scratch);
        // The query itself goes first (exact duplicates may have displaced it).
        const auto self = std::find(idx.begin(), idx.end(), static_cast<int>(i));
        if (self != idx.end()) {
          const auto s = self - idx.begin();
          std::swap(idx[0], idx[s]);
          std::swap(d2[0], d2[s]);
        } else {
          idx.insert(idx.begin(), static_cast<int>(i));
          d2.insert(d2.begin(), 0.f);
          if (static_cast<int>(idx.size()) > k) {
            idx.pop_back();
            d2.pop_back();
          }
        }
        std::copy(idx.begin(), idx.end(), table.indices.begin() + i * k);
        std::copy(d2.begin(), d2.end(), table.sq_dists.begin() + i * k);
      });
  }
  failure.rethrow();
  return table;
}

Normals computeNormals(const Cloud& cloud, const NormalParams& params) {
  checkParams(params);
  detail::checkSurfaceCloud(cloud, "normal estimation");
  const NeighbourTable table =
      params.radius > 0.0 ? NeighbourTable{} : nearestNeighbours(cloud, params.k);
  return computeNormals(cloud, table, params);
}

namespace {

// With k nearest neighbours: the table holds at least k ranked neighbours of every point.
void checkTableFits(const NeighbourTable& table, std::size_t n, const NormalParams& params) {
  if (params.radius <= 0.0 &&
      (table.k < params.k || table.size() != n ||
       (params.k != table.k && params.k != table.inner && table.inner != table.k))) {
    throw Error("normal estimation: the neighbour table has k = " + std::to_string(table.k) +
                " for " + std::to_string(table.size()) +
                " points, but k = " + std::to_string(params.k) + " for " + std::to_string(n) +
                " points is needed; build it with nearestNeighbours(cloud, k)");
  }
}

// use_cloud_normals: the cloud has at least one finite normal.
void requireCloudNormals(const Cloud& cloud) {
  std::size_t usable = 0;
  for (const auto& p : cloud)
    if (isFinitePoint(p) && p.getNormalVector3fMap().allFinite() &&
        p.getNormalVector3fMap().norm() > 0.5f)
      ++usable;
  if (usable == 0) {
    throw Error(
        "normal estimation: use_cloud_normals is set but the cloud has no finite "
        "normal; estimate them instead (use_cloud_normals = false) or load a file "
        "with normal_x/y/z fields");
  }
}

}  // namespace

Normals computeNormals(const Cloud& cloud, const NeighbourTable& table,
                       const NormalParams& params) {
  checkParams(params);
  Normals out;
  out.finite_points = detail::checkSurfaceCloud(cloud, "normal estimation");
  const std::size_t n = cloud.size();
  checkTableFits(table, n, params);
  out.centroid = finiteCentroid(cloud);
  out.normal.assign(n, Eigen::Vector3f::Constant(kNaN));
  out.curvature.assign(n, kNaN);
  if (params.use_cloud_normals) requireCloudNormals(cloud);

  pcl::KdTreeFLANN<PointT> tree(true);
  if (params.radius > 0.0) {
    auto finite = std::make_shared<pcl::Indices>();
    for (std::size_t i = 0; i < n; ++i)
      if (isFinitePoint(cloud[i])) finite->push_back(static_cast<pcl::index_t>(i));
    tree.setInputCloud(Cloud::ConstPtr(&cloud, [](const Cloud*) {}), finite);
  }
  std::size_t with_normal = 0;
  const long long nn = static_cast<long long>(n);
  detail::ParallelFailure failure;
#pragma omp parallel reduction(+ : with_normal)
  {
    pcl::Indices ridx;
    std::vector<float> rd2;
    std::vector<int> buf;
#pragma omp for schedule(static)
    for (long long li = 0; li < nn; ++li)
      failure.run([&] {
        const std::size_t i = static_cast<std::size_t>(li);
        const PointT& p = cloud[i];
        if (!isFinitePoint(p)) return;
        const int* idx = nullptr;
        int count = 0;
        if (params.radius > 0.0) {
          tree.radiusSearch(p, params.radius, ridx, rd2);
          buf.assign(ridx.begin(), ridx.end());
          idx = buf.data();
          count = static_cast<int>(buf.size());
        } else {
          idx = table.row(i);
          count = params.k;
        }
        Eigen::Vector3d normal;
        double curvature = 0.0;
        if (!pcaOf(cloud, idx, count, normal, curvature)) return;
        if (params.use_cloud_normals) {
          const Eigen::Vector3f cn = p.getNormalVector3fMap();
          if (!cn.allFinite() || cn.norm() < 0.5f) return;
          normal = cn.cast<double>().normalized();
        }
        orientAway(normal, p.getVector3fMap().cast<double>(), out.centroid);
        out.normal[i] = normal.cast<float>();
        out.curvature[i] = static_cast<float>(curvature);
        ++with_normal;
      });
  }
  failure.rethrow();
  out.with_normal = with_normal;
  if (with_normal == 0) {
    throw Error("normal estimation: no point of the " + std::to_string(n) +
                "-point cloud has a neighbourhood that spans a surface; raise k or the radius");
  }
  return out;
}

Eigen::Vector3d pcaNormal(const Cloud& cloud, const std::vector<int>& indices,
                          const Eigen::Vector3d& viewpoint_inside) {
  Eigen::Vector3d normal;
  double curvature = 0.0;
  if (indices.empty() ||
      !pcaOf(cloud, indices.data(), static_cast<int>(indices.size()), normal, curvature)) {
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : indices) mean += cloud[i].getVector3fMap().cast<double>();
  mean /= static_cast<double>(indices.size());
  orientAway(normal, mean, viewpoint_inside);
  return normal;
}

}  // namespace palpate

#include "capture_viewpoint.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace palpate::widgets::detail {

namespace {

// A similarity that moves `points` to their centroid and scales their mean distance to
// sqrt(dim) (Hartley & Zisserman, "normalized DLT").
template <int D>
Eigen::Matrix<double, D + 1, D + 1> normalizing(
    const std::vector<Eigen::Matrix<double, D, 1>>& points) {
  Eigen::Matrix<double, D, 1> mean = Eigen::Matrix<double, D, 1>::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0.0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= static_cast<double>(points.size());
  const double s = spread > 0.0 ? std::sqrt(static_cast<double>(D)) / spread : 1.0;
  Eigen::Matrix<double, D + 1, D + 1> t = Eigen::Matrix<double, D + 1, D + 1>::Identity();
  t.template topLeftCorner<D, D>() *= s;
  t.template topRightCorner<D, 1>() = -s * mean;
  return t;
}

}  // namespace

std::optional<CaptureViewpoint> captureViewpoint(const std::vector<Eigen::Vector3f>& positions,
                                                 const std::vector<std::int32_t>& rows,
                                                 const std::vector<std::int32_t>& cols,
                                                 std::size_t max_samples, double max_rms_px) {
  const std::size_t n = std::min({positions.size(), rows.size(), cols.size()});
  if (n < 12 || max_samples < 12) return std::nullopt;
  const std::size_t stride = std::max<std::size_t>(1, n / max_samples);
  std::vector<Eigen::Vector3d> x;
  std::vector<Eigen::Vector2d> u;
  for (std::size_t i = 0; i < n; i += stride) {
    if (!positions[i].allFinite()) continue;
    x.push_back(positions[i].cast<double>());
    u.emplace_back(cols[i], rows[i]);
  }
  if (x.size() < 12) return std::nullopt;
  const Eigen::Matrix4d tx = normalizing<3>(x);
  const Eigen::Matrix3d tu = normalizing<2>(u);
  Eigen::MatrixXd a(2 * x.size(), 12);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector4d p = tx * x[i].homogeneous();
    const Eigen::Vector3d q = tu * u[i].homogeneous();
    const auto r = static_cast<Eigen::Index>(2 * i);
    a.row(r) << p.transpose(), Eigen::RowVector4d::Zero(), -q.x() * p.transpose();
    a.row(r + 1) << Eigen::RowVector4d::Zero(), p.transpose(), -q.y() * p.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  // Coplanar samples leave a second solution: the two smallest singular values close together.
  if (!(sv(10) > 0.0) || sv(11) / sv(10) > 0.5) return std::nullopt;
  const Eigen::VectorXd v = svd.matrixV().col(11);
  Eigen::Matrix<double, 3, 4> pn;
  pn << v.segment<4>(0).transpose(), v.segment<4>(4).transpose(), v.segment<4>(8).transpose();
  Eigen::Matrix<double, 3, 4> p = tu.inverse() * pn * tx;
  // The SVD's sign is arbitrary: the samples are in front of the camera (positive depth).
  double depth = 0.0;
  for (const auto& xi : x) depth += (p * xi.homogeneous()).z();
  if (depth < 0.0) p = -p;

  CaptureViewpoint out;
  double err = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d q = p * x[i].homogeneous();
    err += (q.hnormalized() - u[i]).squaredNorm();
  }
  out.rms_px = std::sqrt(err / static_cast<double>(x.size()));
  if (!std::isfinite(out.rms_px) || out.rms_px > max_rms_px) return std::nullopt;
  const Eigen::Matrix3d m = p.leftCols<3>();
  if (std::abs(m.determinant()) < 1e-12) return std::nullopt;
  out.eye = -m.inverse() * p.col(3);
  // The image's up is the direction of decreasing row: the camera's -y axis, which is m's
  // second row (K's upper-triangular form) less its part along the viewing axis (third row).
  const Eigen::Vector3d axis = m.row(2).transpose().normalized();
  Eigen::Vector3d down = m.row(1).transpose();
  down -= down.dot(axis) * axis;
  if (!out.eye.allFinite() || down.norm() < 1e-12) return std::nullopt;
  out.up = -down.normalized();
  return out;
}

}  // namespace palpate::widgets::detail

#include "palpate/core/surface_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>

#include "palpate/core/error.h"

namespace palpate {
namespace {

// One axis of a uniform cubic B-spline: `spans` knot spans of width h from `origin`, control
// indices k .. k + 3 active in span k.
struct Axis {
  double origin;
  double h;
  int spans;

  // Span index (clamped to the domain) and local parameter t (not clamped: outside the domain the
  // boundary polynomial continues).
  int span(double u, double& t) const {
    const double s = (u - origin) / h;
    const int k = std::clamp(static_cast<int>(std::floor(s)), 0, spans - 1);
    t = s - k;
    return k;
  }
};

// Basis values and derivatives with respect to u (not t) for the four active control points.
void basis(double t, double h, std::array<double, 4>& b, std::array<double, 4>& d1,
           std::array<double, 4>& d2) {
  const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
  b = {s * s * s / 6.0, (3 * t3 - 6 * t2 + 4) / 6.0, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6.0,
       t3 / 6.0};
  d1 = {-s * s / 2.0 / h, (3 * t2 - 4 * t) / 2.0 / h, (-3 * t2 + 2 * t + 1) / 2.0 / h,
        t2 / 2.0 / h};
  const double h2 = h * h;
  d2 = {s / h2, (3 * t - 2) / h2, (-3 * t + 1) / h2, t / h2};
}

// Gram matrices G_ab[i][k] = integral over the domain of B_i^(a) B_k^(b) du for a = b in {0,1,2}.
// Products of cubics are degree 6; 4-point Gauss-Legendre is exact to degree 7.
std::array<Eigen::MatrixXd, 3> gramMatrices(const Axis& axis) {
  const int n = axis.spans + 3;
  std::array<Eigen::MatrixXd, 3> g;
  for (auto& m : g) m = Eigen::MatrixXd::Zero(n, n);
  const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double c = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double wa = (18.0 + std::sqrt(30.0)) / 36.0, wc = (18.0 - std::sqrt(30.0)) / 36.0;
  const std::array<double, 4> nodes = {-c, -a, a, c};
  const std::array<double, 4> weights = {wc, wa, wa, wc};
  std::array<double, 4> b, d1, d2;
  for (int k = 0; k < axis.spans; ++k) {
    for (int q = 0; q < 4; ++q) {
      const double t = 0.5 * (nodes[q] + 1.0);
      const double w = 0.5 * weights[q] * axis.h;  // du = h dt, dt = dx/2
      basis(t, axis.h, b, d1, d2);
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          g[0](k + i, k + j) += w * b[i] * b[j];
          g[1](k + i, k + j) += w * d1[i] * d1[j];
          g[2](k + i, k + j) += w * d2[i] * d2[j];
        }
      }
    }
  }
  return g;
}

// Kronecker product for the control index j * nx + i (j along y, i along x): kron(Gy, Gx).
void addKron(Eigen::MatrixXd& out, double weight, const Eigen::MatrixXd& gy,
             const Eigen::MatrixXd& gx) {
  const Eigen::Index nx = gx.rows(), ny = gy.rows();
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index l = 0; l < ny; ++l) {
      const double wy = weight * gy(j, l);
      if (wy == 0.0) continue;
      out.block(j * nx, l * nx, nx, nx) += wy * gx;
    }
}

void checkParams(const SurfaceFitParams& p) {
  std::ostringstream os;
  if (!(p.pad.length > 0.0 && p.pad.width > 0.0 && std::isfinite(p.pad.length) &&
        std::isfinite(p.pad.width))) {
    os << "surface fit: pad size " << p.pad.length << " x " << p.pad.width
       << " m must be positive (default 0.055 x 0.030)";
  } else if (p.spans_x < 1 || p.spans_x > 64 || p.spans_y < 1 || p.spans_y > 64) {
    os << "surface fit: spans_x = " << p.spans_x << ", spans_y = " << p.spans_y
       << " must be in [1, 64] (defaults 12 and 7)";
  } else if (!(p.smoothness >= 0.0 && std::isfinite(p.smoothness))) {
    os << "surface fit: smoothness " << p.smoothness << " must be finite and >= 0 (default 1e-6)";
  } else if (!(p.tension > 0.0 && std::isfinite(p.tension))) {
    os << "surface fit: tension " << p.tension << " must be finite and > 0 (default 1e-6)";
  } else if (!(p.outside_tolerance >= 0.0)) {
    os << "surface fit: outside_tolerance must be >= 0 m";
  }
  if (!os.str().empty()) throw Error(os.str());
}

}  // namespace

BSplineHeightField::Value BSplineHeightField::evaluate(double x, double y) const {
  const Axis ax{x0, (x1 - x0) / spans_x, spans_x};
  const Axis ay{y0, (y1 - y0) / spans_y, spans_y};
  double tx = 0, ty = 0;
  const int kx = ax.span(x, tx), ky = ay.span(y, ty);
  std::array<double, 4> bx, dx1, dx2, by, dy1, dy2;
  basis(tx, ax.h, bx, dx1, dx2);
  basis(ty, ay.h, by, dy1, dy2);
  Value v;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const double c = control(ky + j, kx + i);
      v.z += by[j] * bx[i] * c;
      v.dzdx += by[j] * dx1[i] * c;
      v.dzdy += dy1[j] * bx[i] * c;
    }
  return v;
}

Eigen::Vector3d BSplineHeightField::normal(double x, double y) const {
  const Value v = evaluate(x, y);
  return Eigen::Vector3d(-v.dzdx, -v.dzdy, 1.0).normalized();
}

namespace {

// The contact points' extent in fit.min/max; throws palpate::Error for a point that is not
// finite or lies outside the pad (more than outside_tolerance).
void contactExtent(const std::vector<Eigen::Vector3d>& points, const SurfaceFitParams& params,
                   SurfaceFit& fit) {
  const double hx = 0.5 * params.pad.length, hy = 0.5 * params.pad.width;
  fit.min_x = fit.min_y = std::numeric_limits<double>::infinity();
  fit.max_x = fit.max_y = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!p.allFinite()) {
      throw Error("surface fit: contact point " + std::to_string(i) + " is not finite");
    }
    if (std::abs(p.x()) > hx + params.outside_tolerance ||
        std::abs(p.y()) > hy + params.outside_tolerance) {
      std::ostringstream os;
      os << "surface fit: contact point " << i << " (" << p.x() << ", " << p.y()
         << ") m lies outside the " << params.pad.length << " x " << params.pad.width
         << " m pad centred at the pad origin; are the points in the pad frame and in metres?";
      throw Error(os.str());
    }
    fit.min_x = std::min(fit.min_x, p.x());
    fit.max_x = std::max(fit.max_x, p.x());
    fit.min_y = std::min(fit.min_y, p.y());
    fit.max_y = std::max(fit.max_y, p.y());
  }
}

// The data term of the penalized least squares: the mean over the points of the squared height
// residual, as normal equations on the nx x ny control points (row-major, y outer).
void addDataTerm(const std::vector<Eigen::Vector3d>& points, const Axis& ax, const Axis& ay, int nx,
                 Eigen::MatrixXd& normal, Eigen::VectorXd& rhs) {
  const double wdata = 1.0 / static_cast<double>(points.size());
  std::array<double, 4> bx, dx1, dx2, by, dy1, dy2;
  std::array<int, 16> idx;
  std::array<double, 16> val;
  for (const Eigen::Vector3d& p : points) {
    double tx = 0, ty = 0;
    const int kx = ax.span(p.x(), tx), ky = ay.span(p.y(), ty);
    basis(tx, ax.h, bx, dx1, dx2);
    basis(ty, ay.h, by, dy1, dy2);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        idx[j * 4 + i] = (ky + j) * nx + kx + i;
        val[j * 4 + i] = by[j] * bx[i];
      }
    for (int a = 0; a < 16; ++a) {
      rhs(idx[a]) += wdata * val[a] * p.z();
      for (int b = 0; b < 16; ++b) normal(idx[a], idx[b]) += wdata * val[a] * val[b];
    }
  }
}

// The smoothness (thin-plate bending, scaled by the pad's area) and tension penalties.
void addPenalties(const Axis& ax, const Axis& ay, const SurfaceFitParams& params,
                  Eigen::MatrixXd& normal) {
  const auto gx = gramMatrices(ax);
  const auto gy = gramMatrices(ay);
  const double area = params.pad.length * params.pad.width;
  const double lambda = params.smoothness * area;
  addKron(normal, lambda, gy[0], gx[2]);          // f_xx^2
  addKron(normal, 2.0 * lambda, gy[1], gx[1]);    // 2 f_xy^2
  addKron(normal, lambda, gy[2], gx[0]);          // f_yy^2
  addKron(normal, params.tension, gy[0], gx[1]);  // f_x^2
  addKron(normal, params.tension, gy[1], gx[0]);  // f_y^2
}

}  // namespace

SurfaceFit fitPadSurface(const std::vector<Eigen::Vector3d>& points,
                         const SurfaceFitParams& params) {
  checkParams(params);
  if (points.empty()) {
    throw Error("surface fit: no contact points; a pad without contact has no surface");
  }
  const double hx = 0.5 * params.pad.length, hy = 0.5 * params.pad.width;
  SurfaceFit fit;
  contactExtent(points, params, fit);

  BSplineHeightField& s = fit.surface;
  s.x0 = -hx;
  s.x1 = hx;
  s.y0 = -hy;
  s.y1 = hy;
  s.spans_x = params.spans_x;
  s.spans_y = params.spans_y;
  const Axis ax{s.x0, params.pad.length / s.spans_x, s.spans_x};
  const Axis ay{s.y0, params.pad.width / s.spans_y, s.spans_y};
  const int nx = s.spans_x + 3, ny = s.spans_y + 3, m = nx * ny;

  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
  addDataTerm(points, ax, ay, nx, normal, rhs);
  addPenalties(ax, ay, params, normal);

  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  PALPATE_CHECK(ldlt.info() == Eigen::Success && ldlt.isPositive(),
                "surface fit: the penalized normal equations are not positive definite");
  const Eigen::VectorXd c = ldlt.solve(rhs);
  PALPATE_CHECK(c.allFinite(), "surface fit: the solution is not finite");
  s.control =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          c.data(), ny, nx);

  double sq = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double r = s.evaluate(p.x(), p.y()).z - p.z();
    sq += r * r;
  }
  fit.points = points.size();
  fit.rms_residual = std::sqrt(sq / static_cast<double>(points.size()));
  return fit;
}

pcl::PointCloud<pcl::PointNormal> sampleSurface(const BSplineHeightField& surface, int nx, int ny,
                                                double x0, double x1, double y0, double y1) {
  if (nx < 2 || ny < 2) {
    throw Error("surface sampling: the grid must be at least 2 x 2 (default: 20 x 20), got " +
                std::to_string(nx) + " x " + std::to_string(ny));
  }
  if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1))) {
    throw Error("surface sampling: the grid bounds must be finite (m)");
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  cloud.reserve(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    const double y = y0 + (y1 - y0) * j / (ny - 1);
    for (int i = 0; i < nx; ++i) {
      const double x = x0 + (x1 - x0) * i / (nx - 1);
      const BSplineHeightField::Value v = surface.evaluate(x, y);
      const Eigen::Vector3d n = Eigen::Vector3d(-v.dzdx, -v.dzdy, 1.0).normalized();
      pcl::PointNormal p;
      p.x = static_cast<float>(x);
      p.y = static_cast<float>(y);
      p.z = static_cast<float>(v.z);
      p.normal_x = static_cast<float>(n.x());
      p.normal_y = static_cast<float>(n.y());
      p.normal_z = static_cast<float>(n.z());
      p.curvature = 0.0f;
      cloud.push_back(p);
    }
  }
  cloud.width = static_cast<std::uint32_t>(nx);
  cloud.height = static_cast<std::uint32_t>(ny);
  cloud.is_dense = true;
  return cloud;
}

}  // namespace palpate

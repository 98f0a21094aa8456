#pragma once

// The smooth contact surface of one tactile pad (paper IV: "3D localized tactile data constructed
// as a NURBS polynomial surface patch"). Debian's PCL has no on_nurbs module, so the patch is a
// bicubic uniform B-spline height field z = f(x, y) over the pad, fitted by penalized least
// squares:
//   E(c) = (1/N) sum_i (f(x_i, y_i) - z_i)^2
//        + smoothness * A * integral_pad (f_xx^2 + 2 f_xy^2 + f_yy^2) dA      (thin-plate energy)
//        + tension * integral_pad (f_x^2 + f_y^2) dA                            (membrane energy)
// with A the pad area, so that both weights are dimensionless. The thin-plate term fills the parts
// of the pad without contact smoothly; the tiny membrane term only fixes tilts the data leave open
// (one or two points, or points on a line). Uniform cubic B-splines reproduce polynomials up to
// degree 3, so a paraboloid is representable exactly; only the penalties bias it.

#include <cstddef>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

#include "palpate/core/tactile_data.h"

namespace palpate {

struct SurfaceFitParams {
  PadGeometry pad;  // the domain is the pad's active area, centred at the pad origin
  // Knot spans: about 1.5 taxel pitches (4.6 mm along x, 4.3 mm along y), so that features of
  // the taxel scale survive while 180 taxels still over-determine the 15 x 10 control heights.
  int spans_x = 12;  // knot spans along x (55 mm), in [1, 64]
  int spans_y = 7;   // knot spans along y (30 mm), in [1, 64]
  // Thin-plate weight (dimensionless), >= 0. A sinusoid of wavenumber k is damped by about
  // 1 / (1 + smoothness A^2 k^4): at 1e-6 a 20 mm ridge keeps 97% of its height and noise at the
  // taxel pitch (6 mm period) loses about 80%.
  double smoothness = 1e-6;
  double tension = 1e-6;  // membrane weight (dimensionless), > 0 keeps the system definite
  double outside_tolerance = 0.005;  // contact points further outside the pad are an error (m)
};

// A bicubic uniform B-spline height field over [x0, x1] x [y0, y1] (pad frame, m).
struct BSplineHeightField {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;
  int spans_x = 1, spans_y = 1;
  Eigen::MatrixXd control;  // (spans_y + 3) x (spans_x + 3) control heights (m); row = y index

  struct Value {
    double z = 0.0;     // height (m)
    double dzdx = 0.0;  // slopes (dimensionless)
    double dzdy = 0.0;
  };
  // Outside the domain the boundary spans' polynomials are continued.
  Value evaluate(double x, double y) const;
  // Unit normal (-dz/dx, -dz/dy, 1) / norm: points out of the pad, like the pad's z axis.
  Eigen::Vector3d normal(double x, double y) const;
};

struct SurfaceFit {
  BSplineHeightField surface;
  std::size_t points = 0;                                     // contact points used
  double rms_residual = 0.0;                                  // RMS of f(x_i, y_i) - z_i (m)
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;  // bounds of the contact points (m)
};

// Fits the height field to contact points in the pad frame (m). Throws palpate::Error for no
// points, non-finite points, points more than outside_tolerance outside the pad, or bad params.
SurfaceFit fitPadSurface(const std::vector<Eigen::Vector3d>& points,
                         const SurfaceFitParams& params = {});

// Samples the surface on an nx x ny grid spanning [x0, x1] x [y0, y1] (edges included), with
// normals from the surface derivatives (default: 20 x 20 in pad coordinates). nx, ny >= 2.
pcl::PointCloud<pcl::PointNormal> sampleSurface(const BSplineHeightField& surface, int nx, int ny,
                                                double x0, double x1, double y0, double y1);
inline pcl::PointCloud<pcl::PointNormal> sampleSurface(const BSplineHeightField& surface,
                                                       int nx = 20, int ny = 20) {
  return sampleSurface(surface, nx, ny, surface.x0, surface.x1, surface.y0, surface.y1);
}

}  // namespace palpate

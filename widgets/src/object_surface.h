#pragma once

// The object as a surface (docs/subject_view.md "The object"): a cloud from an organized capture
// becomes triangles over its depth grid, where grid neighbours are close in 3D (no skin across
// depth jumps); any other cloud becomes splats, small discs in each point's tangent plane sized
// from the local spacing. Both carry the points' colour arrays (every vertex of a splat those of
// its point) and normals that agree with the triangles' winding, so VTK's two-sided headlight
// shades them from either side.

#include <vector>

#include <vtkSmartPointer.h>

#include <Eigen/Core>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/types.h"

class vtkPolyData;

namespace palpate::widgets::detail {

struct SurfaceParams {
  // A triangle is kept when each edge is at most this many times the smaller local grid pitch of
  // its two ends (the shortest edge to a grid neighbour): a surface seen at 80 deg stretches an
  // edge about 6 times, a step of a few centimetres at the object's edge 10 times or more.
  double max_edge_ratio = 6.0;
  // Display only (the data the method uses are never changed; docs/subject_view.md "The
  // object"). Missing samples: an empty cell with samples at most `hole_reach` cells away on
  // both sides along two grid directions, close in 3D (at most `hole_agree_ratio` times their
  // pitch per cell), is filled by interpolation: holes up to 2 * hole_reach - 1 samples across.
  int hole_reach = 3;
  double hole_agree_ratio = 3.0;
  // The depth noise (on the simulated and the Kinova capture about one grid pitch at 0.5 m)
  // folds the triangles at grazing angles: the vertices are low-pass filtered (windowed sinc,
  // which does not shrink; 0 iterations = off). Smaller pass band = smoother.
  int smoothing_iterations = 20;
  double smoothing_pass_band = 0.1;
  // Splats: a triangle in the point's tangent plane whose inscribed circle's radius is this share
  // of the distance to the 6th nearest neighbour, within [0.5, 3] times the median of those
  // radii (on a uniform sampling every point of the surface lies within about 0.58 spacings of
  // a sample).
  double splat_scale = 0.6;
};

struct BuiltSurface {
  vtkSmartPointer<vtkPolyData> poly;  // null: nothing built (fewer than 3 points)
  bool from_grid = false;             // triangles over the grid (else splats)
  std::size_t triangles = 0;
  std::size_t loose_points = 0;  // grid samples in no triangle, drawn as points
  std::size_t filled_cells = 0;  // missing samples filled for display (in a triangle)
  // Grid surfaces: the triangles' mean facing (unit, area-weighted; zero when it cancels out).
  // The grid's winding (row down, column right, as the camera's image) makes it point towards
  // the camera that took the capture.
  Eigen::Vector3d facing = Eigen::Vector3d::Zero();
  // Grid surfaces: where the capture was taken from (its camera's centre and image up, fitted to
  // the grid: capture_viewpoint.h); unset when the samples cannot fix a camera.
  bool has_capture_eye = false;
  Eigen::Vector3d capture_eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d capture_up = Eigen::Vector3d::UnitZ();
};

// The cells of `kept` (indices into the cloud of `points`' points, in order) on the grid: the
// given grid, or the organized cloud's own (row i / width, column i % width). Empty rows when
// neither is there.
CloudGrid keptCells(const Cloud& cloud, const CloudGrid& grid, const std::vector<int>& kept);

// Triangles over the grid. `points` holds one VTK point per kept point, with its point-data
// arrays; `cells` their grid cells. Returns the mesh (same points and arrays, polygons, samples
// in no triangle as vertices, normals from the triangles).
BuiltSurface gridSurface(vtkPolyData* points, const CloudGrid& cells,
                         const SurfaceParams& params = {});

// Splats: `finite` are the kept points (same order as `points`), `normals` one per point (from
// the cloud or estimated; a non-finite normal gets a splat facing +z).
BuiltSurface splatSurface(vtkPolyData* points, const Cloud& finite,
                          const std::vector<Eigen::Vector3f>& normals,
                          const SurfaceParams& params = {});

}  // namespace palpate::widgets::detail

#include "object_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include "capture_viewpoint.h"
#include "palpate/core/normals.h"

namespace palpate::widgets::detail {
namespace {

// A grid larger than this many cells (the object's bounding box on the grid) is not indexed
// densely; such a cloud is drawn as splats.
constexpr std::int64_t kMaxGridCells = 64ll * 1024 * 1024;
// Vertices of a splat: a hexagon (4 triangles) up to kHexagonSplats points, else a triangle. On
// a software rasterizer the frame goes to vertices and triangles first, then to fragments
// (docs/subject_view.md "Frame rate"): hexagons drew a 20k-point object at two thirds of the
// triangles' rate; on a sparse cloud a triangle's corners show.
constexpr std::size_t kHexagonSplats = 10000;
int splatRim(std::size_t points) { return points <= kHexagonSplats ? 6 : 3; }

std::vector<Eigen::Vector3f> positionsOf(vtkPolyData* poly) {
  const vtkIdType n = poly->GetNumberOfPoints();
  std::vector<Eigen::Vector3f> out(static_cast<std::size_t>(n));
  double p[3];
  for (vtkIdType k = 0; k < n; ++k) {
    poly->GetPoint(k, p);
    out[static_cast<std::size_t>(k)] = Eigen::Vector3d(p[0], p[1], p[2]).cast<float>();
  }
  return out;
}

// The triangles of one grid: the dense cell -> point index, each point's local pitch, and the
// cells' triangles where every edge is short against the pitch.
struct GridMesher {
  std::vector<Eigen::Vector3f> pos;  // the samples, then the filled cells (fillHoles)
  const CloudGrid& cells;
  double ratio;
  std::size_t samples = 0;  // pos[0, samples) are the cloud's
  std::vector<int> donor;   // per filled cell (pos[samples + k]): the sample it takes values from
  std::int32_t r0 = 0, c0 = 0, rows = 0, cols = 0;
  std::vector<int> at;       // cell -> point, -1 = empty
  std::vector<float> pitch;  // per point: shortest edge to a grid neighbour (m), inf = none
  std::vector<char> used;
  vtkNew<vtkCellArray> polys;
  std::size_t triangles = 0;
  Eigen::Vector3d facing = Eigen::Vector3d::Zero();  // sum of the triangles' area normals

  GridMesher(std::vector<Eigen::Vector3f> p, const CloudGrid& g, double r)
      : pos(std::move(p)), cells(g), ratio(r), samples(pos.size()) {}

  bool index() {
    const auto [rmin, rmax] = std::minmax_element(cells.row.begin(), cells.row.end());
    const auto [cmin, cmax] = std::minmax_element(cells.col.begin(), cells.col.end());
    r0 = *rmin;
    c0 = *cmin;
    rows = *rmax - *rmin + 1;
    cols = *cmax - *cmin + 1;
    if (static_cast<std::int64_t>(rows) * cols > kMaxGridCells) return false;
    at.assign(static_cast<std::size_t>(rows) * cols, -1);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      int& slot = cell(cells.row[k] - r0, cells.col[k] - c0);
      if (slot < 0) slot = static_cast<int>(k);  // a second point in a cell is left out
    }
    return true;
  }
  int& cell(std::int32_t r, std::int32_t c) { return at[static_cast<std::size_t>(r) * cols + c]; }
  int get(std::int32_t r, std::int32_t c) const {
    if (r < 0 || c < 0 || r >= rows || c >= cols) return -1;
    return at[static_cast<std::size_t>(r) * cols + c];
  }

  void measurePitch() {
    pitch.assign(pos.size(), std::numeric_limits<float>::infinity());
    for (std::int32_t r = 0; r < rows; ++r) {
      for (std::int32_t c = 0; c < cols; ++c) {
        const int a = get(r, c);
        if (a < 0) continue;
        for (const int b : {get(r, c + 1), get(r + 1, c)}) {
          if (b < 0) continue;
          const float d =
              (pos[static_cast<std::size_t>(a)] - pos[static_cast<std::size_t>(b)]).norm();
          if (!(d > 0.0f)) continue;
          pitch[static_cast<std::size_t>(a)] = std::min(pitch[static_cast<std::size_t>(a)], d);
          pitch[static_cast<std::size_t>(b)] = std::min(pitch[static_cast<std::size_t>(b)], d);
        }
      }
    }
  }

  // The first sample at most `reach` cells from (r, c) along (dr, dc); its step count in `steps`.
  int firstAlong(std::int32_t r, std::int32_t c, int dr, int dc, int reach, int& steps) const {
    for (steps = 1; steps <= reach; ++steps) {
      const int k = get(r + steps * dr, c + steps * dc);
      if (k >= 0) return k;
    }
    return -1;
  }

  // An empty cell is filled when, along at least two of the grid's four directions, samples
  // within `reach` cells on both sides of it are close in 3D for their distance on the grid (at
  // most `agree` times their pitch per cell: one surface, not a depth jump). Its position is the
  // mean of those pairs' interpolations at the cell, its values those of the nearest of them.
  void fillHoles(int reach, double agree) {
    if (reach < 1) return;
    struct Fill {
      std::int32_t r, c;
      Eigen::Vector3f p;
      int donor;
    };
    std::vector<Fill> fills;
    constexpr int kDirs[4][2] = {{0, 1}, {1, 0}, {1, 1}, {1, -1}};
    for (std::int32_t r = 0; r < rows; ++r) {
      for (std::int32_t c = 0; c < cols; ++c) {
        if (get(r, c) >= 0) continue;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int agreeing = 0, nearest = -1, nearest_steps = reach + 1;
        for (const auto& d : kDirs) {
          int sa = 0, sb = 0;
          const int a = firstAlong(r, c, d[0], d[1], reach, sa);
          const int b = firstAlong(r, c, -d[0], -d[1], reach, sb);
          if (a < 0 || b < 0) continue;
          const Eigen::Vector3f& pa = pos[static_cast<std::size_t>(a)];
          const Eigen::Vector3f& pb = pos[static_cast<std::size_t>(b)];
          const double cell = (d[0] != 0 && d[1] != 0) ? std::sqrt(2.0) : 1.0;
          const double limit =
              agree * cell * (sa + sb) *
              std::min(pitch[static_cast<std::size_t>(a)], pitch[static_cast<std::size_t>(b)]);
          if (!(std::isfinite(limit) && (pa - pb).norm() <= limit)) continue;
          sum += pb + (pa - pb) * (static_cast<float>(sb) / static_cast<float>(sa + sb));
          ++agreeing;
          if (sa < nearest_steps) nearest_steps = sa, nearest = a;
          if (sb < nearest_steps) nearest_steps = sb, nearest = b;
        }
        if (agreeing >= 2) fills.push_back({r, c, sum / static_cast<float>(agreeing), nearest});
      }
    }
    for (const Fill& f : fills) {  // after the search: a filled cell never fills another
      cell(f.r, f.c) = static_cast<int>(pos.size());
      pos.push_back(f.p);
      donor.push_back(f.donor);
    }
  }

  bool shortEdge(int i, int j) const {
    const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
    const double limit = ratio * std::min(pitch[a], pitch[b]);
    return std::isfinite(limit) && (pos[a] - pos[b]).norm() <= limit;
  }

  void triangle(int a, int b, int c) {
    if (a < 0 || b < 0 || c < 0) return;
    if (!shortEdge(a, b) || !shortEdge(b, c) || !shortEdge(c, a)) return;
    const vtkIdType ids[3] = {a, b, c};
    polys->InsertNextCell(3, ids);
    facing += (pos[static_cast<std::size_t>(b)] - pos[static_cast<std::size_t>(a)])
                  .cross(pos[static_cast<std::size_t>(c)] - pos[static_cast<std::size_t>(a)])
                  .cast<double>();
    used[static_cast<std::size_t>(a)] = used[static_cast<std::size_t>(b)] =
        used[static_cast<std::size_t>(c)] = 1;
    ++triangles;
  }

  // Each 2 x 2 block (a b / c d) as two triangles split along its shorter diagonal, or the one
  // triangle of the three corners present; all wound the same way on the grid.
  void mesh() {
    used.assign(pos.size(), 0);
    for (std::int32_t r = 0; r + 1 < rows; ++r) {
      for (std::int32_t c = 0; c + 1 < cols; ++c) {
        const int a = get(r, c), b = get(r, c + 1), cc = get(r + 1, c), d = get(r + 1, c + 1);
        const int present = (a >= 0) + (b >= 0) + (cc >= 0) + (d >= 0);
        if (present == 4) {
          const float ad =
              (pos[static_cast<std::size_t>(a)] - pos[static_cast<std::size_t>(d)]).norm();
          const float bc =
              (pos[static_cast<std::size_t>(b)] - pos[static_cast<std::size_t>(cc)]).norm();
          if (ad <= bc) {
            triangle(a, cc, d);
            triangle(a, d, b);
          } else {
            triangle(a, cc, b);
            triangle(b, cc, d);
          }
        } else if (present == 3) {
          if (a < 0) triangle(b, cc, d);
          if (b < 0) triangle(a, cc, d);
          if (cc < 0) triangle(a, d, b);
          if (d < 0) triangle(a, cc, b);
        }
      }
    }
  }
};

}  // namespace

CloudGrid keptCells(const Cloud& cloud, const CloudGrid& grid, const std::vector<int>& kept) {
  CloudGrid out;
  const bool own = grid.empty() && cloud.height > 1 && cloud.width > 0;
  if (grid.size() != cloud.size() && !own) return out;
  out.row.reserve(kept.size());
  out.col.reserve(kept.size());
  for (int i : kept) {
    const auto k = static_cast<std::size_t>(i);
    out.row.push_back(own ? static_cast<std::int32_t>(k / cloud.width) : grid.row[k]);
    out.col.push_back(own ? static_cast<std::int32_t>(k % cloud.width) : grid.col[k]);
  }
  return out;
}

namespace {

// The values of `from`'s point-data arrays (not its normals) for every output vertex, vertex k
// taking those of point source[k].
void copyArrays(vtkPointData* from, const std::vector<vtkIdType>& source, vtkPointData* to) {
  for (int a = 0; a < from->GetNumberOfArrays(); ++a) {
    vtkDataArray* in = from->GetArray(a);
    if (!in || in == from->GetNormals()) continue;
    vtkSmartPointer<vtkDataArray> out = vtkSmartPointer<vtkDataArray>::Take(in->NewInstance());
    out->SetName(in->GetName());
    out->SetNumberOfComponents(in->GetNumberOfComponents());
    out->SetNumberOfTuples(static_cast<vtkIdType>(source.size()));
    for (std::size_t k = 0; k < source.size(); ++k) {
      out->SetTuple(static_cast<vtkIdType>(k), source[k], in);
    }
    to->AddArray(out);
  }
}

// The mesher's vertices (samples, then filled cells) with the samples' arrays.
vtkSmartPointer<vtkPolyData> meshPoints(vtkPolyData* points, const GridMesher& m) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(m.pos.size()));
  std::vector<vtkIdType> source(m.pos.size());
  for (std::size_t k = 0; k < m.pos.size(); ++k) {
    pts->SetPoint(static_cast<vtkIdType>(k), m.pos[k].x(), m.pos[k].y(), m.pos[k].z());
    source[k] = static_cast<vtkIdType>(k < m.samples ? k : m.donor[k - m.samples]);
  }
  poly->SetPoints(pts);
  copyArrays(points->GetPointData(), source, poly->GetPointData());
  return poly;
}

// Low-pass smoothing of the triangles' vertices (VTK's windowed-sinc filter: it does not shrink
// the surface), the mesh's border smoothed along itself. Returns the new positions.
vtkSmartPointer<vtkPoints> smoothedPoints(vtkPolyData* mesh, const SurfaceParams& params) {
  vtkNew<vtkPolyData> tris;
  tris->SetPoints(mesh->GetPoints());
  tris->SetPolys(mesh->GetPolys());
  vtkNew<vtkWindowedSincPolyDataFilter> smooth;
  smooth->SetInputData(tris);
  smooth->SetNumberOfIterations(params.smoothing_iterations);
  smooth->SetPassBand(params.smoothing_pass_band);
  smooth->BoundarySmoothingOn();
  smooth->FeatureEdgeSmoothingOff();
  smooth->NonManifoldSmoothingOn();
  smooth->NormalizeCoordinatesOn();
  smooth->Update();
  return smooth->GetOutput()->GetPoints();
}

}  // namespace

BuiltSurface gridSurface(vtkPolyData* points, const CloudGrid& cells, const SurfaceParams& params) {
  BuiltSurface out;
  std::vector<Eigen::Vector3f> pos = positionsOf(points);
  if (pos.size() < 3 || cells.size() != pos.size()) return out;
  GridMesher m(std::move(pos), cells, params.max_edge_ratio);
  if (!m.index()) return out;
  m.measurePitch();
  m.fillHoles(params.hole_reach, params.hole_agree_ratio);
  if (!m.donor.empty()) m.measurePitch();
  m.mesh();
  if (m.triangles == 0) return out;
  out.poly = meshPoints(points, m);
  out.poly->SetPolys(m.polys);
  if (params.smoothing_iterations > 0) out.poly->SetPoints(smoothedPoints(out.poly, params));
  // Samples in no triangle are drawn as points (of the automatic size); filled cells in none
  // are dropped. Not every sample: a point is lit from its normal's side only, so behind the
  // surface they would mottle it.
  vtkNew<vtkCellArray> loose;
  for (std::size_t k = 0; k < m.samples; ++k) {
    if (m.used[k]) continue;
    const vtkIdType id = static_cast<vtkIdType>(k);
    loose->InsertNextCell(1, &id);
    ++out.loose_points;
  }
  for (std::size_t k = m.samples; k < m.pos.size(); ++k) out.filled_cells += m.used[k] != 0;
  out.poly->SetVerts(loose);
  // Point normals from the triangles (the grid's winding is consistent, so they agree with it).
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(out.poly);
  normals->ComputePointNormalsOn();
  normals->ComputeCellNormalsOff();
  normals->SplittingOff();
  normals->ConsistencyOff();
  normals->AutoOrientNormalsOff();
  normals->Update();
  out.poly->GetPointData()->SetNormals(normals->GetOutput()->GetPointData()->GetNormals());
  out.from_grid = true;
  out.triangles = m.triangles;
  if (m.facing.norm() > 1e-12) out.facing = m.facing.normalized();
  const std::vector<Eigen::Vector3f> samples(m.pos.begin(),
                                             m.pos.begin() + static_cast<long>(m.samples));
  if (const auto eye = detail::captureViewpoint(samples, cells.row, cells.col)) {
    out.has_capture_eye = true;
    out.capture_eye = eye->eye;
    out.capture_up = eye->up;
  }
  return out;
}

namespace {

// Per point, the splat's radius: splat_scale times the distance to the 6th nearest neighbour,
// clamped around the median.
std::vector<float> splatRadii(const Cloud& finite, const SurfaceParams& params) {
  const NeighbourTable table = nearestNeighbours(finite, 7);
  std::vector<float> r(finite.size(), 0.0f);
  for (std::size_t i = 0; i < finite.size(); ++i) {
    const int* row = table.row(i);
    const float* d = table.rowDists(i);
    float far = 0.0f;
    for (int j = 0; j < table.k; ++j) {
      if (row[j] >= 0) far = std::max(far, d[j]);
    }
    r[i] = static_cast<float>(params.splat_scale) * std::sqrt(far);
  }
  std::vector<float> sorted = r;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const float med = std::max(sorted[sorted.size() / 2], 1e-5f);
  for (float& v : r) v = std::clamp(v, 0.5f * med, 3.0f * med);
  return r;
}

}  // namespace

BuiltSurface splatSurface(vtkPolyData* points, const Cloud& finite,
                          const std::vector<Eigen::Vector3f>& normals,
                          const SurfaceParams& params) {
  BuiltSurface out;
  const std::size_t n = finite.size();
  if (n < 3 || normals.size() != n || static_cast<std::size_t>(points->GetNumberOfPoints()) != n) {
    return out;
  }
  const std::vector<float> radius = splatRadii(finite, params);
  const int rim = splatRim(n);
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(rim * n));
  vtkNew<vtkFloatArray> nrm;
  nrm->SetName("normals");
  nrm->SetNumberOfComponents(3);
  nrm->SetNumberOfTuples(static_cast<vtkIdType>(rim * n));
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(static_cast<vtkIdType>((rim - 2) * n),
                       static_cast<vtkIdType>(3 * (rim - 2) * n));
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f z = normals[i];
    if (!z.allFinite() || z.squaredNorm() < 1e-12f) z = Eigen::Vector3f::UnitZ();
    z.normalize();
    const Eigen::Vector3f u = z.unitOrthogonal();
    const Eigen::Vector3f v = z.cross(u);  // (u, v, z) right-handed: the rim runs counter-clockwise
    const Eigen::Vector3f c = finite[i].getVector3fMap();
    const vtkIdType base = static_cast<vtkIdType>(rim * i);
    // The polygon's inscribed circle has the splat's radius; each turned by the golden angle
    // from the last, so neighbours' corners do not line up.
    const float corner = radius[i] / static_cast<float>(std::cos(M_PI / rim));
    const double spin = static_cast<double>(i) * M_PI * (3.0 - std::sqrt(5.0));
    for (int j = 0; j < rim; ++j) {
      const float a = static_cast<float>(spin + 2.0 * M_PI * j / rim);
      const Eigen::Vector3f p = c + corner * (std::cos(a) * u + std::sin(a) * v);
      pts->SetPoint(base + j, p.x(), p.y(), p.z());
      nrm->SetTypedTuple(base + j, z.data());
    }
    for (int j = 1; j + 1 < rim; ++j) {
      const vtkIdType ids[3] = {base, base + j, base + j + 1};
      polys->InsertNextCell(3, ids);
    }
  }
  out.poly = vtkSmartPointer<vtkPolyData>::New();
  out.poly->SetPoints(pts);
  out.poly->SetPolys(polys);
  // Every vertex of a splat carries its point's values (colours, labels, saliency).
  std::vector<vtkIdType> source(static_cast<std::size_t>(rim) * n);
  for (std::size_t k = 0; k < source.size(); ++k) source[k] = static_cast<vtkIdType>(k / rim);
  copyArrays(points->GetPointData(), source, out.poly->GetPointData());
  out.poly->GetPointData()->SetNormals(nrm);
  out.triangles = (rim - 2) * n;
  return out;
}

}  // namespace palpate::widgets::detail

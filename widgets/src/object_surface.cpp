#include "object_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>

#include "palpate/core/normals.h"

namespace palpate::widgets::detail {
namespace {

// A grid larger than this many cells (the object's bounding box on the grid) is not indexed
// densely; such a cloud is drawn as splats.
constexpr std::int64_t kMaxGridCells = 64ll * 1024 * 1024;
constexpr int kSplatRim = 6;  // vertices of a splat (a hexagon: 4 triangles)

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
  const std::vector<Eigen::Vector3f>& pos;
  const CloudGrid& cells;
  double ratio;
  std::int32_t r0 = 0, c0 = 0, rows = 0, cols = 0;
  std::vector<int> at;       // cell -> point, -1 = empty
  std::vector<float> pitch;  // per point: shortest edge to a grid neighbour (m), inf = none
  std::vector<char> used;
  vtkNew<vtkCellArray> polys;
  std::size_t triangles = 0;

  GridMesher(const std::vector<Eigen::Vector3f>& p, const CloudGrid& g, double r)
      : pos(p), cells(g), ratio(r) {}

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

BuiltSurface gridSurface(vtkPolyData* points, const CloudGrid& cells, const SurfaceParams& params) {
  BuiltSurface out;
  const std::vector<Eigen::Vector3f> pos = positionsOf(points);
  if (pos.size() < 3 || cells.size() != pos.size()) return out;
  GridMesher m(pos, cells, params.max_edge_ratio);
  if (!m.index()) return out;
  m.measurePitch();
  m.mesh();
  if (m.triangles == 0) return out;
  // Samples in no triangle are drawn as points (of the automatic size). Not every sample: a
  // point is lit from its normal's side only, so behind the surface they would mottle it.
  vtkNew<vtkCellArray> loose;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (m.used[k]) continue;
    const vtkIdType id = static_cast<vtkIdType>(k);
    loose->InsertNextCell(1, &id);
    ++out.loose_points;
  }
  out.poly = vtkSmartPointer<vtkPolyData>::New();
  out.poly->SetPoints(points->GetPoints());
  out.poly->GetPointData()->ShallowCopy(points->GetPointData());
  out.poly->SetPolys(m.polys);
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
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(kSplatRim * n));
  vtkNew<vtkFloatArray> nrm;
  nrm->SetName("normals");
  nrm->SetNumberOfComponents(3);
  nrm->SetNumberOfTuples(static_cast<vtkIdType>(kSplatRim * n));
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(static_cast<vtkIdType>((kSplatRim - 2) * n),
                       static_cast<vtkIdType>(3 * (kSplatRim - 2) * n));
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f z = normals[i];
    if (!z.allFinite() || z.squaredNorm() < 1e-12f) z = Eigen::Vector3f::UnitZ();
    z.normalize();
    const Eigen::Vector3f u = z.unitOrthogonal();
    const Eigen::Vector3f v = z.cross(u);  // (u, v, z) right-handed: the rim runs counter-clockwise
    const Eigen::Vector3f c = finite[i].getVector3fMap();
    const vtkIdType base = static_cast<vtkIdType>(kSplatRim * i);
    for (int j = 0; j < kSplatRim; ++j) {
      const float a = static_cast<float>(2.0 * M_PI * j / kSplatRim);
      const Eigen::Vector3f p = c + radius[i] * (std::cos(a) * u + std::sin(a) * v);
      pts->SetPoint(base + j, p.x(), p.y(), p.z());
      nrm->SetTypedTuple(base + j, z.data());
    }
    for (int j = 1; j + 1 < kSplatRim; ++j) {
      const vtkIdType ids[3] = {base, base + j, base + j + 1};
      polys->InsertNextCell(3, ids);
    }
  }
  out.poly = vtkSmartPointer<vtkPolyData>::New();
  out.poly->SetPoints(pts);
  out.poly->SetPolys(polys);
  // Every vertex of a splat carries its point's values (colours, labels, saliency).
  vtkPointData* src = points->GetPointData();
  for (int a = 0; a < src->GetNumberOfArrays(); ++a) {
    vtkDataArray* from = src->GetArray(a);
    if (!from || from == src->GetNormals()) continue;
    vtkSmartPointer<vtkDataArray> to = vtkSmartPointer<vtkDataArray>::Take(from->NewInstance());
    to->SetName(from->GetName());
    to->SetNumberOfComponents(from->GetNumberOfComponents());
    to->SetNumberOfTuples(static_cast<vtkIdType>(kSplatRim * n));
    for (std::size_t i = 0; i < n; ++i) {
      for (int j = 0; j < kSplatRim; ++j) {
        to->SetTuple(static_cast<vtkIdType>(kSplatRim * i + j), static_cast<vtkIdType>(i), from);
      }
    }
    out.poly->GetPointData()->AddArray(to);
  }
  out.poly->GetPointData()->SetNormals(nrm);
  out.triangles = (kSplatRim - 2) * n;
  return out;
}

}  // namespace palpate::widgets::detail

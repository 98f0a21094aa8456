#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/types.h"

namespace palpate {

enum class Units { kMetres, kMillimetres };
Units unitsFromString(const std::string& text);  // "m" | "mm"; throws palpate::Error

struct LoadOptions {
  Units units = Units::kMetres;  // the file's units; clouds are always returned in metres
  // A cloud wider than this (m) is taken to be in millimetres and refused (remedy: --units mm).
  double max_extent = 20.0;
  // Meshes (PLY with faces, OBJ) are sampled into this many points, by area, with this seed.
  std::size_t mesh_samples = 20000;
  std::uint64_t seed = 1;
  // Memory the load may take (bytes); 0 = half of what the machine has available now. A file that
  // declares more points than fit is refused before it is read.
  std::uint64_t memory_budget_bytes = 0;
  // Per-point numeric fields to read besides the point (e.g. "saliency", "label" of an
  // annotation PLY): into LoadedCloud::scalars, as double, whatever their stored type; a field the
  // file lacks is left out of the map (point clouds only, not meshes).
  std::vector<std::string> scalar_fields;
};

struct LoadedCloud {
  CloudPtr cloud;                     // organized clouds keep width x height and their NaNs
  std::vector<std::uint32_t> labels;  // per point, when the file has a `label` field
  CloudGrid grid;  // per point, when the file has `grid_row` and `grid_col` fields (saveCloud)
  bool has_color = false;
  bool has_normals = false;  // false -> normals are NaN
  bool from_mesh = false;    // sampled from a mesh
  std::size_t finite_points = 0;
  std::string format;                  // "pcd ascii", "pcd binary", "ply", "obj mesh", ...
  std::map<std::string, std::vector<double>> scalars;  // LoadOptions::scalar_fields found
};

// Loads a PCD (ascii, binary, binary_compressed; organized or not), a PLY cloud, or a PLY/OBJ mesh
// (sampled by area). Throws palpate::Error naming the file and the fault: missing, unreadable,
// truncated, foreign format, no x/y/z fields, no finite point, or an extent that suggests
// millimetres.
LoadedCloud loadCloud(const std::string& path, const LoadOptions& options = {});

// Loads a PLY or OBJ triangle mesh (metres unless options.units says otherwise).
Mesh loadMesh(const std::string& path, const LoadOptions& options = {});

struct MeshSampling {
  std::size_t points = 20000;  // number of samples
  std::uint64_t seed = 1;      // std::mt19937_64 seed; same seed -> same cloud
};
// Uniform area-weighted samples with interpolated normals and colours.
CloudPtr sampleMesh(const Mesh& mesh, const MeshSampling& params = {});

// Saves as binary-compressed PCD or binary PLY (by the extension .pcd / .ply). A non-empty grid
// (one cell per point) is written as two more int32 fields, grid_row and grid_col, of a PCD;
// loadCloud reads them back. Throws palpate::Error when the file cannot be written, for a grid
// whose size differs from the cloud's, and for a grid with a .ply path (remedy: .pcd).
void saveCloud(const std::string& path, const Cloud& cloud, const CloudGrid& grid = {});

// Number of points whose x, y and z are finite.
std::size_t countFinite(const Cloud& cloud);

}  // namespace palpate

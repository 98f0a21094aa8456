#include "palpate/core/cloud_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include <pcl/PolygonMesh.h>
#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "cloud_file_check.h"
#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/system_limits.h"

namespace fs = std::filesystem;

namespace palpate {
namespace {

// PCL prints warnings for every field a point type has and a file lacks; we report faults
// ourselves.
class QuietPcl {
 public:
  QuietPcl() : saved_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(saved_); }

 private:
  pcl::console::VERBOSITY_LEVEL saved_;
};

[[noreturn]] void fail(const std::string& path, const std::string& fault) {
  throw Error("cannot read '" + path + "': " + fault);
}

bool blobHasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// One numeric field of every point as double (field count 1; the first element otherwise).
std::vector<double> readScalarField(const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& f) {
  const std::size_t points = static_cast<std::size_t>(blob.width) * blob.height;
  std::vector<double> out(points);
  for (std::size_t i = 0; i < points; ++i) {
    const std::uint8_t* at = blob.data.data() + i * blob.point_step + f.offset;
    auto read = [at](auto v) {
      std::memcpy(&v, at, sizeof(v));
      return static_cast<double>(v);
    };
    switch (f.datatype) {
      case pcl::PCLPointField::INT8:
        out[i] = read(std::int8_t{});
        break;
      case pcl::PCLPointField::UINT8:
        out[i] = read(std::uint8_t{});
        break;
      case pcl::PCLPointField::INT16:
        out[i] = read(std::int16_t{});
        break;
      case pcl::PCLPointField::UINT16:
        out[i] = read(std::uint16_t{});
        break;
      case pcl::PCLPointField::INT32:
        out[i] = read(std::int32_t{});
        break;
      case pcl::PCLPointField::UINT32:
        out[i] = read(std::uint32_t{});
        break;
      case pcl::PCLPointField::FLOAT32:
        out[i] = read(float{});
        break;
      case pcl::PCLPointField::FLOAT64:
        out[i] = read(double{});
        break;
      default:
        out[i] = std::numeric_limits<double>::quiet_NaN();
        break;
    }
  }
  return out;
}

void readScalarFields(const pcl::PCLPointCloud2& blob, const std::vector<std::string>& names,
                      std::map<std::string, std::vector<double>>& out) {
  for (const std::string& name : names) {
    for (const pcl::PCLPointField& f : blob.fields) {
      if (f.name == name) out[name] = readScalarField(blob, f);
    }
  }
}

const pcl::PCLPointField* blobField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// The grid_row / grid_col fields saveCloud writes (int32, one of each per point); empty without.
CloudGrid readGrid(const std::string& path, const pcl::PCLPointCloud2& blob) {
  const pcl::PCLPointField* r = blobField(blob, "grid_row");
  const pcl::PCLPointField* c = blobField(blob, "grid_col");
  CloudGrid grid;
  if (!r && !c) return grid;
  if (!r || !c || r->datatype != pcl::PCLPointField::INT32 ||
      c->datatype != pcl::PCLPointField::INT32) {
    throw Error("cannot read '" + path +
                "': its grid_row / grid_col fields are incomplete or not int32; save the cloud "
                "again with palpate (or drop both fields)");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  grid.row.resize(n);
  grid.col.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    std::memcpy(&grid.row[i], p + r->offset, 4);
    std::memcpy(&grid.col[i], p + c->offset, 4);
  }
  return grid;
}

// The cloud with the grid's two fields appended, as PCL writes it.
pcl::PCLPointCloud2 withGrid(const Cloud& cloud, const CloudGrid& grid) {
  pcl::PCLPointCloud2 points, cells, out;
  pcl::toPCLPointCloud2(cloud, points);
  cells.width = points.width;
  cells.height = points.height;
  cells.point_step = 8;
  cells.row_step = cells.point_step * cells.width;
  cells.is_dense = points.is_dense;
  for (const char* name : {"grid_row", "grid_col"}) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = cells.fields.empty() ? 0 : 4;
    f.datatype = pcl::PCLPointField::INT32;
    f.count = 1;
    cells.fields.push_back(f);
  }
  cells.data.resize(static_cast<std::size_t>(cells.point_step) * grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    std::memcpy(cells.data.data() + 8 * i, &grid.row[i], 4);
    std::memcpy(cells.data.data() + 8 * i + 4, &grid.col[i], 4);
  }
  pcl::concatenateFields(points, cells, out);
  return out;
}

void markMissingNormals(Cloud& cloud) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : cloud.points) {
    p.normal_x = p.normal_y = p.normal_z = nan;
    p.curvature = nan;
  }
}

void scale(Cloud& cloud, float factor) {
  for (auto& p : cloud.points) {
    p.x *= factor;
    p.y *= factor;
    p.z *= factor;
  }
}

void checkExtent(const std::string& path, const Cloud& cloud, const LoadOptions& options) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : cloud.points) {
    if (!pcl::isFinite(p)) continue;
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  const double extent = (hi - lo).maxCoeff();
  if (extent > options.max_extent) {
    std::ostringstream os;
    os.precision(4);
    os << "the cloud spans " << extent << " m";
    if (options.units == Units::kMillimetres) os << " (read as millimetres, --units mm)";
    os << ", more than the " << options.max_extent << " m a tabletop scene can; ";
    // Millimetres explain the size only when metres would be too large and millimetres would fit.
    if (options.units == Units::kMetres && extent * 1e-3 <= options.max_extent) {
      os << "the file is probably in millimetres: pass --units mm "
            "(LoadOptions::units = Units::kMillimetres)";
    } else {
      os << "its points reach from (" << lo.x() << ", " << lo.y() << ", " << lo.z() << ") to ("
         << hi.x() << ", " << hi.y() << ", " << hi.z()
         << ") m, so it holds stray points far from the scene (or is in other units): crop them "
            "out (a crop box, a depth limit) or check how the file was written";
    }
    fail(path, os.str());
  }
}

// Refuses a file whose declared points would not fit in memory, before a parser allocates them
// (a header can claim 200 million points over a sparse file of holes).
void checkMemory(const std::string& path, const detail::FileSummary& summary,
                 const LoadOptions& options) {
  const std::uint64_t budget =
      options.memory_budget_bytes > 0 ? options.memory_budget_bytes : availableMemoryBytes() / 2;
  if (budget == 0) return;  // the machine did not say
  // The parser's copy of the file's points, and the cloud converted from it, with one more copy
  // for the first processing step.
  const std::uint64_t need =
      static_cast<std::uint64_t>(summary.points) * (summary.point_bytes + 2 * sizeof(PointT));
  if (need > budget) {
    fail(path, "its " + std::to_string(summary.points) + " points need about " + bytesText(need) +
                   " of memory to load, more than the " + bytesText(budget) +
                   " this command may use (half of what the machine has available); "
                   "downsample the cloud (a voxel grid), crop it, or free memory");
  }
}

// PCL's parsers can hand back a blob whose data is shorter than its width x height x point_step
// (e.g. a PLY mesh without a `vertex` element, found by fuzzing), or one with no point at all;
// converting that reads through a null or short buffer.
void checkBlob(const std::string& path, const pcl::PCLPointCloud2& blob) {
  const std::uint64_t points = static_cast<std::uint64_t>(blob.width) * blob.height;
  // Zero points too: PCL's conversion takes a reference to point 0 of the empty cloud.
  if (points == 0) fail(path, "it declares no points (POINTS 0, or 'element vertex 0')");
  const std::uint64_t need = points * blob.point_step;
  if (blob.data.size() < need || blob.point_step == 0) {
    fail(path, "the parser returned " + std::to_string(blob.data.size()) + " bytes for " +
                   std::to_string(points) + " points of " + std::to_string(blob.point_step) +
                   " bytes (malformed file: check its header)");
  }
}

Mesh meshFromPcl(const std::string& path, const pcl::PolygonMesh& pm) {
  Mesh mesh;
  pcl::PointCloud<PointT> pts;
  checkBlob(path, pm.cloud);
  pcl::fromPCLPointCloud2(pm.cloud, pts);
  const bool has_normals = blobHasField(pm.cloud, "normal_x");
  const bool has_color = blobHasField(pm.cloud, "rgb") || blobHasField(pm.cloud, "rgba");
  mesh.vertices.reserve(pts.size());
  for (const auto& p : pts.points) {
    mesh.vertices.emplace_back(p.x, p.y, p.z);
    if (has_normals) mesh.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    if (has_color) mesh.colors.emplace_back(p.r, p.g, p.b);
  }
  const std::size_t n = mesh.vertices.size();
  for (const auto& poly : pm.polygons) {
    const auto& v = poly.vertices;
    for (const std::uint32_t idx : v) {
      // Unsigned: PCL turns a malformed or negative index into a huge one (found by fuzzing), which
      // as an int looked negative and passed a signed check.
      if (idx >= n) {
        fail(path, "a face refers to vertex " +
                       std::to_string(static_cast<std::int64_t>(static_cast<std::int32_t>(idx))) +
                       " (0-based) but there are only " + std::to_string(n) +
                       " vertices (corrupt face line?)");
      }
    }
    for (std::size_t k = 2; k < v.size(); ++k) {  // fan triangulation of polygons
      mesh.triangles.emplace_back(v[0], v[k - 1], v[k]);
    }
  }
  return mesh;
}

// Runs one of PCL's parsers: besides its return code, a parser may throw on malformed text (its
// OBJ reader indexes an 'mtllib' line's words with vector::at: std::out_of_range, found by
// fuzz_cloud_io), which becomes the file's error. Out of memory stays itself (main's message):
// a thrown std::bad_alloc, and a failure with errno ENOMEM (PCL maps a binary file's data, and
// returns -1 when the address-space limit refuses the mapping; docs/robustness.md).
template <typename Parse>
int parseWithPcl(const std::string& path, Parse parse) {
  try {
    errno = 0;
    const int rc = parse();
    if (rc < 0 && errno == ENOMEM) throw std::bad_alloc();
    return rc;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, std::string("the parser rejected its data (") + e.what() + ")");
  }
}

Mesh readMesh(const std::string& path, const detail::FileSummary& summary) {
  QuietPcl quiet;
  pcl::PolygonMesh pm;
  const int rc = parseWithPcl(path, [&] {
    return summary.kind == detail::FileKind::kObj ? pcl::io::loadOBJFile(path, pm)
                                                  : pcl::io::loadPLYFile(path, pm);
  });
  if (rc < 0) fail(path, "the mesh parser rejected it (malformed data)");
  return meshFromPcl(path, pm);
}

}  // namespace

Units unitsFromString(const std::string& text) {
  if (text == "m") return Units::kMetres;
  if (text == "mm") return Units::kMillimetres;
  throw Error("unknown units '" + text + "': use m or mm");
}

std::size_t countFinite(const Cloud& cloud) {
  return static_cast<std::size_t>(std::count_if(cloud.points.begin(), cloud.points.end(),
                                                [](const PointT& p) { return pcl::isFinite(p); }));
}

Mesh loadMesh(const std::string& path, const LoadOptions& options) {
  const auto summary = detail::checkCloudFile(path);
  checkMemory(path, summary, options);
  if (summary.kind == detail::FileKind::kPcd) fail(path, "a PCD file holds points, not a mesh");
  if (summary.faces == 0) fail(path, "the file has no faces: it is a point cloud, not a mesh");
  if (!detail::hasField(summary, "x") || !detail::hasField(summary, "y") ||
      !detail::hasField(summary, "z")) {
    fail(path,
         "the mesh's vertices have no x, y, z properties (a PLY needs 'element vertex' "
         "with x, y, z)");
  }
  Mesh mesh = readMesh(path, summary);
  if (mesh.triangles.empty()) fail(path, "no triangle could be read from its faces");
  if (options.units == Units::kMillimetres) {
    for (auto& v : mesh.vertices) v *= 0.001f;
  }
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) fail(path, "a vertex has a non-finite coordinate");
  }
  return mesh;
}

CloudPtr sampleMesh(const Mesh& mesh, const MeshSampling& params) {
  if (mesh.triangles.empty()) throw Error("sampleMesh: the mesh has no triangles");
  if (params.points == 0) throw Error("sampleMesh: ask for at least one point");
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[i] = total;
  }
  if (!(total > 0.0)) throw Error("sampleMesh: the mesh has zero surface area");
  std::mt19937_64 rng(params.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto cloud = std::make_shared<Cloud>();
  cloud->points.resize(params.points);
  for (auto& p : cloud->points) {
    const double r = uni(rng) * total;
    const std::size_t ti = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
        mesh.triangles.size() - 1);
    const auto& t = mesh.triangles[ti];
    double u = uni(rng), v = uni(rng);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const float w0 = static_cast<float>(1.0 - u - v), w1 = static_cast<float>(u),
                w2 = static_cast<float>(v);
    const Eigen::Vector3f pos =
        w0 * mesh.vertices[t[0]] + w1 * mesh.vertices[t[1]] + w2 * mesh.vertices[t[2]];
    p.getVector3fMap() = pos;
    Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                            .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                            .normalized();
    if (!mesh.normals.empty()) {
      const Eigen::Vector3f vn =
          w0 * mesh.normals[t[0]] + w1 * mesh.normals[t[1]] + w2 * mesh.normals[t[2]];
      if (vn.norm() > 1e-6f) n = vn.normalized();
    }
    p.getNormalVector3fMap() = n;
    p.curvature = 0.0f;
    if (!mesh.colors.empty()) {
      const Eigen::Vector3f col = w0 * mesh.colors[t[0]].cast<float>() +
                                  w1 * mesh.colors[t[1]].cast<float>() +
                                  w2 * mesh.colors[t[2]].cast<float>();
      p.r = static_cast<std::uint8_t>(std::lround(col[0]));
      p.g = static_cast<std::uint8_t>(std::lround(col[1]));
      p.b = static_cast<std::uint8_t>(std::lround(col[2]));
    } else {
      p.r = p.g = p.b = 200;
    }
    p.a = 255;
  }
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

LoadedCloud loadCloud(const std::string& path, const LoadOptions& options) {
  const auto summary = detail::checkCloudFile(path);
  if (summary.faces == 0) checkMemory(path, summary, options);
  LoadedCloud out;
  const float factor = options.units == Units::kMillimetres ? 0.001f : 1.0f;

  if (summary.faces > 0) {  // a mesh: sample it by area
    Mesh mesh = loadMesh(path, options);
    out.cloud = sampleMesh(mesh, {options.mesh_samples, options.seed});
    out.from_mesh = true;
    out.has_normals = true;
    out.has_color = !mesh.colors.empty();
    out.format = summary.kind == detail::FileKind::kObj ? "obj mesh" : "ply mesh";
  } else {
    if (summary.kind == detail::FileKind::kObj) fail(path, "an OBJ file without faces");
    if (!detail::hasField(summary, "x") || !detail::hasField(summary, "y") ||
        !detail::hasField(summary, "z")) {
      std::string fields;
      for (const auto& f : summary.fields) fields += (fields.empty() ? "" : " ") + f;
      fail(path, "the points have no x, y, z fields (fields: " + fields + ")");
    }
    QuietPcl quiet;
    pcl::PCLPointCloud2 blob;
    const int rc = parseWithPcl(path, [&] {
      if (summary.kind == detail::FileKind::kPcd) return pcl::PCDReader().read(path, blob);
      return pcl::PLYReader().read(path, blob);
    });
    out.format = (summary.kind == detail::FileKind::kPcd ? "pcd " : "ply ") + summary.encoding;
    if (rc < 0) fail(path, "the parser rejected its data (corrupt or truncated file)");
    if (blob.width * blob.height != summary.points) {
      fail(path, "read " + std::to_string(blob.width * blob.height) + " points, the header says " +
                     std::to_string(summary.points));
    }
    checkBlob(path, blob);
    out.cloud = std::make_shared<Cloud>();
    pcl::fromPCLPointCloud2(blob, *out.cloud);
    out.has_normals = blobHasField(blob, "normal_x");
    out.has_color = blobHasField(blob, "rgb") || blobHasField(blob, "rgba");
    if (!out.has_normals) markMissingNormals(*out.cloud);
    if (!out.has_color) {
      for (auto& p : out.cloud->points) p.r = p.g = p.b = 200;
    }
    out.grid = readGrid(path, blob);
    validateGrid(*out.cloud, out.grid, "cannot read '" + path + "'");
    if (blobHasField(blob, "label")) {
      pcl::PointCloud<pcl::Label> labels;
      pcl::fromPCLPointCloud2(blob, labels);
      out.labels.reserve(labels.size());
      for (const auto& l : labels.points) out.labels.push_back(l.label);
    }
    readScalarFields(blob, options.scalar_fields, out.scalars);
  }
  if (factor != 1.0f) scale(*out.cloud, factor);
  out.finite_points = countFinite(*out.cloud);
  if (out.finite_points == 0) {
    fail(path, "none of its " + std::to_string(out.cloud->size()) +
                   " points has finite x, y, z (empty capture?)");
  }
  checkExtent(path, *out.cloud, options);
  return out;
}

void saveCloud(const std::string& path, const Cloud& cloud, const CloudGrid& grid) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw Error("cannot write '" + path + "': the folder " + parent.string() + " does not exist");
  }
  if (cloud.empty()) throw Error("cannot write '" + path + "': the cloud is empty");
  if (ext != ".pcd" && ext != ".ply") {
    throw Error("cannot write '" + path + "': use the extension .pcd or .ply");
  }
  validateGrid(cloud, grid, "cannot write '" + path + "'");
  if (!grid.empty() && ext != ".pcd") {
    throw Error("cannot write '" + path + "': a cloud with its depth grid is saved as .pcd");
  }
  QuietPcl quiet;
  // PCL's writers leave a partial (or 0-byte) file when they fail: write a temporary one.
  writeFileAtomically(path, [&](const std::string& tmp) {
    int rc = -1;
    errno = 0;
    try {
      if (ext == ".pcd" && !grid.empty()) {
        rc = pcl::PCDWriter().writeBinaryCompressed(tmp, withGrid(cloud, grid));
      } else if (ext == ".pcd") {
        rc = pcl::io::savePCDFileBinaryCompressed(tmp, cloud);
      } else {
        rc = pcl::io::savePLYFileBinary(tmp, cloud);
      }
    } catch (const pcl::PCLException& e) {
      // PCL's text names its own function ("Error during raw_fallocate ()!"); the system's
      // reason (File too large, No space left on device) is what the user can act on.
      const int err = errno;
      throw Error(err ? std::strerror(err) : e.what());
    }
    if (rc < 0) throw Error(errno ? std::strerror(errno) : "the PCL writer failed");
  });
}

}  // namespace palpate

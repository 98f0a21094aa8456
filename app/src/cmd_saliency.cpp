// palpate saliency CLOUD --out DIR: the tactile saliency map and tactile grasp poses of one object
// (paper III-B, III-C; docs/method.md "Command-line outputs").

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/saliency.h"
#include "palpate/core/scene.h"
#include "palpate/core/tactile_poses.h"

namespace palpate::app {
namespace {

struct SaliencyOptions {
  std::string input;
  std::string out;
  std::string units = "m";
  int object = -1;
  std::string camera_pose;
  ScenePrep::Segmentation segmentation = ScenePrep{}.segmentation;
  MethodParams method;  // the saliency section is this command's
};

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// Binary little-endian PLY: x y z nx ny nz red green blue [saliency salient label], and
// optionally edges (the pose axes), so any viewer (CloudCompare, MeshLab, Open3D) reads it.
struct PlyVertex {
  Eigen::Vector3f p, n;
  Rgb c;
  float saliency = 0.f;
  std::uint8_t salient = 0;
  std::int32_t label = -1;
};

template <typename T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

void writePly(const std::string& path, const std::vector<PlyVertex>& vertices, bool with_saliency,
              const std::vector<std::pair<int, int>>& edges = {},
              const std::vector<Rgb>& edge_colors = {}) {
  std::ostringstream out(std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment palpate saliency\n"
      << "element vertex " << vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (with_saliency) out << "property float saliency\nproperty uchar salient\nproperty int label\n";
  if (!edges.empty()) {
    out << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  out << "end_header\n";
  for (const PlyVertex& v : vertices) {
    for (int k = 0; k < 3; ++k) put<float>(out, v.p[k]);
    for (int k = 0; k < 3; ++k) put<float>(out, std::isfinite(v.n[k]) ? v.n[k] : 0.f);
    put(out, v.c.r);
    put(out, v.c.g);
    put(out, v.c.b);
    if (with_saliency) {
      put<float>(out, v.saliency);
      put<std::uint8_t>(out, v.salient);
      put<std::int32_t>(out, v.label);
    }
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    put<std::int32_t>(out, edges[e].first);
    put<std::int32_t>(out, edges[e].second);
    put(out, edge_colors[e].r);
    put(out, edge_colors[e].g);
    put(out, edge_colors[e].b);
  }
  writeTextAtomically(path, out.str());
}

Rgb label(int l) {
  Rgb c;
  labelColor(l, c.r, c.g, c.b);
  return c;
}

// Blue (0) -> cyan -> green -> yellow -> red (1).
Rgb heat(float v) {
  v = std::min(1.f, std::max(0.f, v));
  const float r = std::min(1.f, std::max(0.f, 4.f * v - 2.f));
  const float g = std::min(1.f, std::max(0.f, v < 0.5f ? 4.f * v : 4.f - 4.f * v));
  const float b = std::min(1.f, std::max(0.f, 2.f - 4.f * v));
  return {static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * g),
          static_cast<std::uint8_t>(255 * b)};
}

void writeMaps(const std::string& dir, const Cloud& cloud, const SaliencyMap& map) {
  namespace fs = std::filesystem;
  const Rgb edge{60, 60, 60}, grey{170, 170, 170};
  std::vector<PlyVertex> regions, svs, sal;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    PlyVertex v;
    v.p = p.getVector3fMap();
    v.n = map.normals.normal[i];
    const int r = map.regions.labels[i];
    v.label = r;
    v.c = r < 0 ? edge : label(r);  // Fig. 1: one colour per smooth region
    regions.push_back(v);
    const int s = map.supervoxels.point_supervoxel[i];
    v.label = s;
    v.c = s >= 0 ? label(s) : (r >= 0 ? grey : edge);  // Fig. 2: small regions grey
    svs.push_back(v);
    v.label = map.labels[i];
    v.saliency = map.saliency[i];
    v.salient = map.salient[i];
    v.c = heat(map.saliency[i]);
    sal.push_back(v);
  }
  writePly((fs::path(dir) / "regions.ply").string(), regions, true);
  writePly((fs::path(dir) / "supervoxels.ply").string(), svs, true);
  writePly((fs::path(dir) / "saliency.ply").string(), sal, true);
}

// Fig. 3: each pose as little axes (approach 2 cm, closing and hand axis 1 cm), green from small
// regions, blue from supervoxels; points along the lines plus edge elements.
void writePoses(const std::string& path, const std::vector<TactilePose>& poses) {
  std::vector<PlyVertex> vertices;
  std::vector<std::pair<int, int>> edges;
  std::vector<Rgb> colors;
  for (const TactilePose& pose : poses) {
    const Rgb main = pose.origin == TactileOrigin::kRegion ? Rgb{0, 200, 0} : Rgb{0, 80, 255};
    const Rgb dim{static_cast<std::uint8_t>(main.r / 2), static_cast<std::uint8_t>(main.g / 2),
                  static_cast<std::uint8_t>(main.b / 2)};
    const Eigen::Vector3d o = pose.frame.translation();
    const double lengths[3] = {0.02, 0.01, 0.01};
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d d = pose.frame.linear().col(axis);
      // The approach points into the object: draw it ending at the surface point.
      const Eigen::Vector3d start = axis == 0 ? Eigen::Vector3d(o - d * lengths[0]) : o;
      const int first = static_cast<int>(vertices.size());
      const int steps = 20;
      for (int k = 0; k <= steps; ++k) {
        PlyVertex v;
        v.p = (start + d * (lengths[axis] * k / steps)).cast<float>();
        v.n = d.cast<float>();
        v.c = axis == 0 ? main : dim;
        v.label = pose.id;
        vertices.push_back(v);
      }
      edges.emplace_back(first, first + steps);
      colors.push_back(axis == 0 ? main : dim);
    }
  }
  writePly(path, vertices, false, edges, colors);
}

void runSaliency(const SaliencyOptions& o) {
  namespace fs = std::filesystem;
  LoadOptions load;
  load.units = unitsFromString(o.units);
  const LoadedCloud loaded = loadCloud(o.input, load);
  PipelineOptions run;
  run.pool = false;
  run.selection = false;
  run.input_name = "'" + o.input + "'";
  std::string source = "object";
  if (o.object >= 0) {
    ScenePrep prep;
    prep.object_index = o.object;
    prep.segmentation = o.segmentation;
    if (!o.camera_pose.empty()) prep.base_from_camera = loadPose(o.camera_pose);
    run.scene = prep;
    source = "scene object " + std::to_string(o.object);
  }
  const PipelineResult result = runTactilePipeline(loaded.cloud, o.method, run);
  const CloudPtr object = result.object;
  const SaliencyMap& map = *result.saliency;
  const std::vector<TactilePose>& poses = result.tactile_poses;
  const double poses_ms = result.timings.poses;

  ensureDirectory(o.out);
  writeMaps(o.out, *object, map);
  writePoses((fs::path(o.out) / "tactile_poses.ply").string(), poses);
  saveTactilePoses((fs::path(o.out) / "tactile_poses.json").string(), poses);
  if (o.object >= 0) saveCloud((fs::path(o.out) / "object.pcd").string(), *object);

  nlohmann::json summary = saliencyRunJson(map, poses.size(), poses_ms, o.method.saliency);
  summary["input"] = o.input;
  summary["source"] = source;
  writeJsonFile((fs::path(o.out) / "summary.json").string(), summary);

  const SaliencyTimings& tm = map.timings;
  const std::size_t large = map.regions.large(), small = map.regions.small();
  const double pct = map.finite_points ? 100.0 * map.salient_points / map.finite_points : 0.0;
  std::cout << fs::path(o.input).filename().string() << ": " << map.finite_points
            << " points, regions " << large << " large / " << small << " small, "
            << map.regions.edge_points << " edge points, " << map.supervoxels.supervoxels.size()
            << " supervoxels, " << map.salient_points << " salient points (" << std::fixed
            << std::setprecision(1) << pct << "%), " << poses.size() << " tactile poses; ms: "
            << "neighbours " << tm.neighbours << ", normals " << tm.normals << ", regions "
            << tm.regions << ", areas " << tm.areas << ", voxels " << tm.voxels << ", fpfh "
            << tm.fpfh << ", supervoxels " << tm.supervoxels << ", saliency " << tm.saliency
            << ", poses " << poses_ms << ", total " << tm.total + poses_ms << " -> " << o.out
            << "\n";
}

const RegisterCommand kRegister("saliency", [](CLI::App& parent) {
  auto o = std::make_shared<SaliencyOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "saliency", "Tactile saliency map and tactile grasp poses of an object cloud");
  cmd->add_option("cloud", o->input, "Object cloud (.pcd, .ply), or a scene with --object")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--units", o->units, "Units of the file: m or mm")->capture_default_str();
  cmd->add_option("--object", o->object,
                  "Treat the input as a scene: segment it and use object N (0 = largest)")
      ->check(wholeNumberIn(0, kMaxObjectIndex, "an object index, 0 = the largest"));
  cmd->add_option("--camera-pose", o->camera_pose,
                  "With --object: base_from_camera as a 4x4 row-major matrix file")
      ->check(CLI::ExistingFile);
  addSegmentationFlag(cmd, o->segmentation);
  for (const char* flag : {"--normal-k", "--normal-radius", "--interconnection-radius",
                           "--interconnection-k", "--supervoxel-boundaries", "--thinning"}) {
    addMethodFlag(cmd, o->method, flag);
  }
  cmd->callback([o] { runSaliency(*o); });
});

}  // namespace
}  // namespace palpate::app

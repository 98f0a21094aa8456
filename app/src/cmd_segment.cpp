// palpate segment SCENE --out DIR: from an RGB-D capture to the objects on the table (paper III-A).

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/scene.h"

namespace palpate::app {
namespace {

struct SegmentOptions {
  std::vector<std::string> inputs;
  std::string out;
  std::string units = "m";
  std::string camera_pose;
  std::vector<double> camera_xyz_rpy;
  int object = -1;
  std::string seed_point;
  bool no_crop = false;
  double max_depth = 1.5;
  ScenePrep::Segmentation segmentation = ScenePrep{}.segmentation;
};

struct SegmentRow {
  std::string file;
  std::size_t points = 0, finite = 0, objects = 0;
  int interest_points = 0;
  Eigen::Vector3d interest_size = Eigen::Vector3d::Zero();
  double ms = 0;
};

SegmentRow segmentOne(const SegmentOptions& o, const std::string& input, const std::string& out,
                      bool print) {
  const auto t0 = std::chrono::steady_clock::now();
  checkWritableFolder(out, "output");  // before any work: an unwritable folder is said first
  LoadOptions load;
  load.units = unitsFromString(o.units);
  const LoadedCloud loaded = loadCloud(input, load);
  ScenePrep prep;
  if (!o.camera_pose.empty()) prep.base_from_camera = loadPose(o.camera_pose);
  if (!o.camera_xyz_rpy.empty()) {
    const auto& v = o.camera_xyz_rpy;
    constexpr double kDeg = M_PI / 180.0;
    prep.base_from_camera =
        poseFromXyzRpy({v[0], v[1], v[2]}, {v[3] * kDeg, v[4] * kDeg, v[5] * kDeg});
  }
  if (o.object >= 0) prep.object_index = o.object;
  if (!o.seed_point.empty()) prep.seed_point = parseVector3(o.seed_point, "--seed-point");
  prep.crop_to_table = !o.no_crop;
  prep.max_depth = o.max_depth;
  prep.segmentation = o.segmentation;
  const Scene scene = prepareScene(*loaded.cloud, prep);

  ensureDirectory(out);
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  Cloud coloured;
  for (const auto& obj : scene.objects) {
    files.push_back("object_" + std::to_string(obj.index) + ".pcd");
    // With each point's cell of the organized input (if it is), so the view draws the object as
    // a surface (docs/architecture.md "The object's depth grid").
    saveCloud((fs::path(out) / files.back()).string(), *obj.cloud,
              gridCells(*loaded.cloud, obj.indices));
    for (PointT p : obj.cloud->points) {
      labelColor(obj.index, p.r, p.g, p.b);
      coloured.push_back(p);
    }
  }
  if (!coloured.empty()) saveCloud((fs::path(out) / "objects.ply").string(), coloured);
  nlohmann::json summary = sceneSummaryJson(scene, files);
  summary["input"] = input;
  summary["format"] = loaded.format;
  summary["points"] = loaded.cloud->size();
  summary["finite_points"] = loaded.finite_points;
  writeJsonFile((fs::path(out) / "summary.json").string(), summary);

  SegmentRow row;
  row.file = fs::path(input).filename().string();
  row.points = loaded.cloud->size();
  row.finite = loaded.finite_points;
  row.objects = scene.objects.size();
  row.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (scene.object_of_interest >= 0) {
    const auto& obj = scene.objects[scene.object_of_interest];
    row.interest_points = static_cast<int>(obj.indices.size());
    row.interest_size = obj.extent();
  }
  if (print) {
    std::cout << row.file << ": " << row.finite << " of " << row.points << " points finite, "
              << row.objects << " object(s) on the table";
    if (scene.object_of_interest >= 0) {
      const Eigen::Vector3d e = row.interest_size * 100.0;
      std::cout << std::fixed << std::setprecision(1) << "; object of interest "
                << scene.object_of_interest << ": " << row.interest_points << " points, " << e.x()
                << " x " << e.y() << " x " << e.z() << " cm";
    }
    std::cout << " -> " << out << "\n";
  }
  return row;
}

void runSegment(const SegmentOptions& o) {
  namespace fs = std::filesystem;
  if (o.inputs.size() == 1) {
    const SegmentRow row = segmentOne(o, o.inputs[0], o.out, true);
    if (row.objects == 0) {
      throw Error("no object found above the table in '" + o.inputs[0] +
                  "'; check the capture, or pass --no-crop if the table edge is out of view");
    }
    return;
  }
  // Several scenes: one folder each, and a table.
  std::cout << std::left << std::setw(38) << "file" << std::right << std::setw(9) << "points"
            << std::setw(9) << "finite" << std::setw(9) << "objects" << std::setw(10) << "OOI pts"
            << "  " << std::left << std::setw(22) << "OOI size (cm)" << std::right << std::setw(8)
            << "ms"
            << "\n";
  // One folder per scene, named by the file's stem; scenes with the same stem (x1/scene.pcd,
  // x2/scene.pcd) get their extension, then their folder's name, then their whole path, so no
  // scene's results overwrite another's. Checked before any scene is read.
  std::vector<std::vector<std::string>> candidates;
  for (const auto& input : o.inputs) {
    const fs::path p = fs::absolute(input).lexically_normal();
    const std::string stem = p.stem().string();
    std::string flat = p.relative_path().generic_string();
    std::replace(flat.begin(), flat.end(), '/', '_');
    candidates.push_back({stem, stem + "_" + p.extension().string().substr(p.has_extension()),
                          p.parent_path().filename().string() + "_" + stem, flat});
  }
  std::vector<std::string> keys;
  for (const auto& input : o.inputs) {
    keys.push_back(fs::absolute(input).lexically_normal().string());
  }
  const std::vector<std::string> names = injectiveNames(keys, candidates);
  int failures = 0;
  for (std::size_t k = 0; k < o.inputs.size(); ++k) {
    const std::string& input = o.inputs[k];
    const std::string out = (fs::path(o.out) / names[k]).string();
    try {
      const SegmentRow r = segmentOne(o, input, out, false);
      std::ostringstream size;
      size << std::fixed << std::setprecision(1) << r.interest_size.x() * 100 << " x "
           << r.interest_size.y() * 100 << " x " << r.interest_size.z() * 100;
      std::cout << std::left << std::setw(38) << r.file << std::right << std::setw(9) << r.points
                << std::setw(9) << r.finite << std::setw(9) << r.objects << std::setw(10)
                << r.interest_points << "  " << std::left << std::setw(22)
                << (r.objects ? size.str() : "-") << std::right << std::setw(8) << std::fixed
                << std::setprecision(0) << r.ms << "\n";
      if (r.objects == 0) ++failures;
    } catch (const Error& e) {
      ++failures;
      std::cout << std::left << std::setw(38) << fs::path(input).filename().string()
                << " failed: " << e.what() << "\n";
    }
  }
  if (failures > 0) {
    throw Error(std::to_string(failures) + " of " + std::to_string(o.inputs.size()) +
                " scenes gave no object (see the table above)");
  }
}

const RegisterCommand kRegister("segment", [](CLI::App& parent) {
  auto o = std::make_shared<SegmentOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "segment", "Level a scene by its table, remove the table and cluster the objects");
  cmd->add_option("scenes", o->inputs, "Scene cloud(s) (.pcd, .ply); several give a table")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder (one sub-folder per scene when several)")
      ->required();
  cmd->add_option("--units", o->units, "Units of the file: m or mm")->capture_default_str();
  cmd->add_option("--camera-pose", o->camera_pose,
                  "base_from_camera as a 4x4 row-major matrix (text or JSON file); without it the "
                  "scene is levelled by the table plane")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera-xyz-rpy", o->camera_xyz_rpy,
                  "base_from_camera as x,y,z (m),roll,pitch,yaw (deg; fixed X-Y-Z axes, as URDF)")
      ->expected(6)
      ->delimiter(',')
      ->excludes("--camera-pose");
  cmd->add_option("--object", o->object, "Object of interest by index (0 = largest)")
      ->check(wholeNumberIn(0, kMaxObjectIndex, "an object index, 0 = the largest"));
  cmd->add_option("--seed-point", o->seed_point,
                  "Object of interest nearest to this base-frame point 'x,y,z' (m)");
  cmd->add_option("--max-depth", o->max_depth,
                  "Ignore points farther than this from the camera (m); 0 = no limit")
      ->check(numberIn(0, 100, "a depth in metres, 0 = no limit"))
      ->capture_default_str();
  cmd->add_flag("--no-crop", o->no_crop, "Do not crop to the table's convex hull");
  addSegmentationFlag(cmd, o->segmentation);
  cmd->callback([o] { runSegment(*o); });
});

}  // namespace
}  // namespace palpate::app

// palpate grasps OBJECT --out DIR: the grasp pool on an object cloud (paper III-C, docs/method.md
// "Grasp pool"): DIR/pool.json, DIR/pool.csv and DIR/grippers.ply (gripper outlines).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/pad_footprint.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/safe_files.h"

namespace palpate::app {
namespace {

struct GraspsOptions {
  std::string input;
  std::string out;
  std::string units = "m";
  std::string hand;
  std::string table;
  MethodParams method;  // the pool section is this command's
  bool no_table = false;
  bool on_table = false;
};

Eigen::Vector4d parsePlane(const std::string& text) {
  std::string s = text;
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream is(s);
  Eigen::Vector4d v;
  if (!(is >> v[0] >> v[1] >> v[2] >> v[3]) || !v.allFinite() || v.head<3>().norm() < 1e-9) {
    throw Error("--table: '" + text +
                "' is not a plane 'a,b,c,d' (a x + b y + c z + d = 0, "
                "normal up, base frame)");
  }
  return v;
}

// Wireframes of every grasp's gripper boxes, coloured from green (best) to red (worst).
void writeGripperPly(const std::string& path, const GraspPool& pool, const HandGeometry& hand) {
  std::ostringstream vertices, edges;
  std::size_t nv = 0, ne = 0;
  static const int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                    {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  vertices << std::setprecision(6) << std::fixed;
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    const Grasp& g = pool.grasps[i];
    const double t = pool.grasps.size() > 1 ? double(i) / double(pool.grasps.size() - 1) : 0.0;
    const int r = static_cast<int>(255 * t), gr = static_cast<int>(255 * (1 - t));
    for (const HandPart& part : hand.parts(g.width)) {
      const std::size_t base = nv;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d v =
            g.frame * part.box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
        vertices << v.x() << " " << v.y() << " " << v.z() << " " << r << " " << gr << " 0\n";
        ++nv;
      }
      for (const auto& e : kEdges) {
        edges << base + e[0] << " " << base + e[1] << "\n";
        ++ne;
      }
    }
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment palpate grasp pool: gripper boxes per grasp, metres, "
         "base frame\nelement vertex "
      << nv << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << ne << "\nproperty int vertex1\nproperty int vertex2\nend_header\n"
      << vertices.str() << edges.str();
  writeTextAtomically(path, out.str());
}

void runGrasps(const GraspsOptions& o) {
  checkWritableFolder(o.out, "output");  // before any work: an unwritable folder is said first
  LoadOptions load;
  load.units = unitsFromString(o.units);
  const LoadedCloud loaded = loadCloud(o.input, load);
  const HandGeometry hand = o.hand.empty() ? robotiqHandE() : loadHandGeometry(o.hand);
  MethodParams method = o.method;
  method.pool.use_table = !o.no_table;
  if (!o.table.empty()) method.pool.table_plane = parsePlane(o.table);
  PipelineOptions run;
  run.rest_on_table = o.on_table;
  run.saliency = false;
  run.selection = false;
  run.hand = hand;
  run.input_name = "'" + o.input + "'";
  PipelineResult result;
  try {
    result = runTactilePipeline(loaded.cloud, method, run);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("below the table") == std::string::npos) throw;
    throw Error("'" + o.input + "': " + what + " (here: --on-table puts the lowest point on " +
                "z = 0, --no-table skips the check)");
  }
  const GraspPool& pool = *result.pool;
  const PoolDiagnostics& diag = result.pool_diagnostics;
  const Cloud& cloud = *result.object;
  const PoolParams& params = method.pool;

  ensureDirectory(o.out);
  namespace fs = std::filesystem;
  saveGraspPoolJson((fs::path(o.out) / "pool.json").string(), pool);
  saveGraspPoolCsv((fs::path(o.out) / "pool.csv").string(), pool);
  writeGripperPly((fs::path(o.out) / "grippers.ply").string(), pool, hand);
  // The cloud the pool was planned on, in the pool's frame (after --on-table): what `palpate
  // select` and `palpate saliency` must be given so that poses and grasps share one frame.
  saveCloud((fs::path(o.out) / "object.pcd").string(), cloud);

  std::cout << fs::path(o.input).filename().string() << ": " << diag.cloud_points
            << " points; sampled " << pool.stats.sampled << " ("
            << pool.stats.sampled / static_cast<std::size_t>(params.orientations) << " x "
            << params.orientations << "), feasible " << pool.stats.feasible << ", after duplicates "
            << pool.stats.feasible - diag.duplicates << ", kept " << pool.stats.kept << " in "
            << std::fixed << std::setprecision(1) << pool.stats.time_ms << " ms -> " << o.out
            << "\n";
  // Where the pads face the object (core/pad_footprint.h): the median pad offset along the
  // approach (> 0: the material lies towards the fingertips) and the median pad coverage.
  if (!pool.grasps.empty()) {
    std::vector<double> offset, coverage;
    const std::vector<PadFootprint> pads = padFootprints(cloud, pool.grasps, hand, params.threads);
    for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
      if (std::isfinite(pads[i].offset_m)) offset.push_back(pads[i].offset_m);
      coverage.push_back(pool.grasps[i].scores.pad_coverage);
    }
    auto median = [](std::vector<double> v) {
      if (v.empty()) return std::nan("");
      std::sort(v.begin(), v.end());
      const std::size_t n = v.size();
      return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    std::cout << "pads: median offset " << std::setprecision(1) << median(offset) * 1000.0
              << " mm over " << offset.size() << " grasps, median coverage " << std::setprecision(2)
              << median(coverage) << "\n";
  }
  if (pool.stats.kept < params.min_grasps) {
    throw Error("only " + std::to_string(pool.stats.kept) + " grasps, fewer than --min " +
                std::to_string(params.min_grasps) +
                " (files written anyway); the object may be wider than "
                "the gripper's stroke, or not in the base frame (Z up, table at z = 0: try "
                "--on-table), or give more --samples");
  }
}

const RegisterCommand kRegister("grasps", [](CLI::App& parent) {
  auto o = std::make_shared<GraspsOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "grasps", "Generate a pool of feasible parallel-jaw grasps on an object cloud");
  cmd->add_option("object", o->input, "Object cloud in the base frame, Z up (.pcd, .ply, mesh)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder")->required();
  for (const char* flag :
       {"--samples", "--min", "--max", "--seed", "--threads", "--centre-on-pads"}) {
    addMethodFlag(cmd, o->method, flag);
  }
  cmd->add_option("--hand", o->hand, "Gripper geometry JSON (default: Robotiq Hand-E with pads)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--units", o->units, "Units of the file: m or mm")->capture_default_str();
  cmd->add_option("--table", o->table,
                  "Table plane 'a,b,c,d' in the cloud's frame (default z = 0)");
  cmd->add_flag("--no-table", o->no_table, "No table: skip the table check");
  cmd->add_flag("--on-table", o->on_table,
                "Shift the cloud so that its lowest point is on the table (for object files "
                "not in a base frame)");
  cmd->callback([o] { runGrasps(*o); });
});

}  // namespace
}  // namespace palpate::app

// palpate select OBJECT --pool POOL.json --out DIR (or --tactile-poses POSES.json instead of
// computing them from OBJECT): the algorithm's grasp set (paper III-C): for each tactile pose, the pool grasps within its radius ranked by phi
// (eq. 3), the first n kept, the union written as DIR/selection.json with its provenance.

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/saliency.h"
#include "palpate/core/selection.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/tactile_poses.h"
#include "palpate/core/version.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kRadToDeg = 57.29577951308232;

// --- Command -------------------------------------------------------------------------------------

struct SelectOptions {
  std::string object;
  std::string pool;
  std::string tactile_poses;
  std::string out;
  MethodParams method;  // the selection section is this command's
  std::string units = "m";
  bool include_unreachable = false;
};

void runSelect(const SelectOptions& o) {
  if (o.tactile_poses.empty() && o.object.empty()) {
    throw Error("select: give the object cloud (its tactile poses are computed from it) or "
                "--tactile-poses tactile_poses.json from 'palpate saliency'");
  }
  const GraspPool pool = loadGraspPool(o.pool);
  MethodParams method = o.method;
  method.selection.reachable_only = !o.include_unreachable;
  PipelineOptions run;
  run.given_pool = &pool;
  std::vector<TactilePose> given;
  CloudPtr cloud;
  if (!o.tactile_poses.empty()) {
    given = loadTactilePoses(o.tactile_poses);
    run.tactile_poses = &given;
    cloud = std::make_shared<Cloud>();  // the stages that need a cloud do not run
  } else {
    LoadOptions load;
    load.units = unitsFromString(o.units);
    cloud = loadCloud(o.object, load).cloud;
  }
  const PipelineResult result = runTactilePipeline(cloud, method, run);
  const std::vector<TactilePose>& poses = result.tactile_poses;
  if (result.saliency) {
    const SaliencyMap& map = *result.saliency;
    std::cout << "select: saliency on " << fs::path(o.object).filename().string() << ": "
              << map.regions.regions.size() << " regions, " << map.supervoxels.supervoxels.size()
              << " supervoxels, " << poses.size() << " tactile poses (" << std::fixed
              << std::setprecision(0) << map.timings.total << " ms)\n";
    if (poses.empty()) {
      throw Error("select: the saliency map of '" + o.object + "' gives no tactile pose; check "
                  "that it is one object's cloud in metres (palpate saliency shows the map)");
    }
  }
  const SelectionParams& params = method.selection;
  if (!result.selection) checkSelectionInputs(poses, pool, params);  // throws what is missing
  const Selection& s = *result.selection;

  std::size_t without = 0;
  for (const PoseSelection& p : s.poses) without += p.chosen_ids.empty();
  ensureDirectory(o.out);
  saveSelection((fs::path(o.out) / "selection.json").string(), s, pool, params,
                {{"object", o.object}, {"pool", o.pool}, {"tactile_poses", o.tactile_poses}});

  double mean_phi = 0.0;
  std::size_t votes = 0;
  for (const auto& g : s.grasps)
    for (const auto& v : g.votes) {
      mean_phi += v.phi;
      ++votes;
    }
  std::cout << "select: " << poses.size() << " tactile poses, " << pool.grasps.size()
            << " pool grasps -> n_a = " << s.n_a();
  if (params.max_grasps > 0) std::cout << " (" << s.n_a_before_cap << " before --max-grasps)";
  std::cout << " (" << without
            << " pose(s) without a grasp in reach";
  if (votes) {
    std::cout << ", mean phi " << std::fixed << std::setprecision(1) << mean_phi / votes * kRadToDeg
              << " deg";
  }
  std::cout << ") -> " << (fs::path(o.out) / "selection.json").string() << "\n";
  if (s.n_a() == 0) {
    throw Error(
        "select: no pool grasp lies within the radius of any tactile pose; check that "
        "the pool and the poses are in the same frame and units");
  }
}

const RegisterCommand kRegister("select", [](CLI::App& parent) {
  auto o = std::make_shared<SelectOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "select", "Select the algorithm's grasps from a pool by the tactile poses (paper III-C)");
  cmd->add_option("object", o->object, "Object cloud the poses and pool were computed on")
      ->check(CLI::ExistingFile);
  cmd->add_option("--pool", o->pool, "pool.json from 'palpate grasps'")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--tactile-poses", o->tactile_poses, "tactile_poses.json from 'palpate saliency'")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--units", o->units, "Units of the object cloud: m or mm")->capture_default_str();
  for (const char* flag : {"--per-pose", "--radius", "--ranking", "--max-grasps"}) {
    addMethodFlag(cmd, o->method, flag);
  }
  cmd->add_flag("--include-unreachable", o->include_unreachable,
                "Also select grasps the arm cannot reach");
  cmd->callback([o] { runSelect(*o); });
});

}  // namespace
}  // namespace palpate::app

// palpate probe --object MESH --grasps POOL.json --ids 3,7 --out DIR: executes grasps on the
// simulated robot (Gen3 + Hand-E + tactile pads, docs/method.md "Prehensile probing") and writes one
// probe file per grasp (file_formats.h, the layout external runners write; the device's detail
// under "device") plus the pads' mean pressure images as PNG, and summary.json.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/scene.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/mesh_bvh.h"
#include "palpate/hardware/sim/sim_rig.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ProbeOptions {
  std::string object;
  std::string grasps;
  std::string ids;
  std::string out;
  std::string units = "m";
  std::string object_pose;
  std::string base_pose;
  double squeeze_mm = 0.0;        // 0 = force-limited
  double squeeze_force_n = 20.0;  // the Hand-E's grip force setting
  int frames = 10;
  std::uint64_t seed = 7;
};

void runProbe(const ProbeOptions& o) {
  LoadOptions load;
  load.units = unitsFromString(o.units);
  const Mesh mesh = loadMesh(o.object, load);
  auto bvh = std::make_shared<const hw::MeshBvh>(mesh);
  const std::vector<Grasp> pool = loadGraspPool(o.grasps).grasps;
  std::map<int, Grasp> by_id;
  for (const auto& g : pool) by_id[g.id] = g;
  std::vector<int> ids = o.ids.empty() ? std::vector<int>{} : parseGraspIdList(o.ids, "--ids");
  if (o.ids.empty()) {
    for (const auto& g : pool) ids.push_back(g.id);
  }
  if (ids.empty()) throw Error("no grasp to probe: the pool '" + o.grasps + "' is empty");
  // Each grasp once: the outputs are named by grasp id, so a repeated id would overwrite its own
  // record and the summary would count probes that were not kept.
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto n = std::count(ids.begin(), ids.end(), ids[i]);
    if (n > 1 && std::find(ids.begin(), ids.end(), ids[i]) == ids.begin() + i) {
      throw Error("--ids: grasp " + std::to_string(ids[i]) + " is listed " + std::to_string(n) +
                  " times; list each grasp once (e.g. --ids 3,7)");
    }
  }
  for (int id : ids) {
    if (!by_id.count(id)) {
      throw Error("--ids: grasp " + std::to_string(id) + " is not in '" + o.grasps + "' (" +
                  std::to_string(pool.size()) + " grasps)");
    }
  }
  if (!(o.squeeze_mm >= 0 && o.squeeze_mm <= 10)) {
    throw Error("--squeeze-mm " + std::to_string(o.squeeze_mm) + " is outside [0, 10] mm");
  }
  if (!(o.squeeze_force_n >= 20 && o.squeeze_force_n <= 130)) {
    throw Error("--squeeze-force " + std::to_string(o.squeeze_force_n) +
                " N is outside the Hand-E's [20, 130] N; give a force in that range");
  }
  if (o.frames < 1) throw Error("--frames must be >= 1");

  hw::SimRigParams rig_params;
  if (!o.object_pose.empty()) rig_params.world_from_object = loadPose(o.object_pose);
  if (!o.base_pose.empty()) rig_params.kinematics.world_from_base = loadPose(o.base_pose);
  rig_params.tactile.seed = o.seed;
  hw::SimRig rig = hw::makeSimRig(bvh, rig_params);
  hw::ProbeParams params;
  params.squeeze = o.squeeze_mm * 1e-3;
  params.squeeze_force = o.squeeze_force_n;
  params.frames = o.frames;
  params.foam = rig_params.tactile.foam;
  if (o.frames > hw::maxRecordFrames(params)) {
    throw Error("--frames " + std::to_string(o.frames) + ": at " +
                std::to_string(static_cast<int>(hw::toMilliseconds(params.frame_period))) +
                " ms per frame the recording would outlast the probe's " +
                std::to_string(static_cast<int>(hw::toMilliseconds(params.record_timeout))) +
                " ms record timeout; use at most --frames " +
                std::to_string(hw::maxRecordFrames(params)));
  }

  ensureDirectory(o.out);
  json summary = json::array();
  int contact = 0, none = 0, faults = 0;
  for (int id : ids) {
    const hw::ProbeRecord rec = hw::probeGrasp(rig.devices(), by_id.at(id), params);
    ProbeFile probe_file = hw::probeFileOf(rec, "");  // outside a study: no trial id
    for (int k = 0; k < 2; ++k) {
      // A probe that faulted while recording has frames but no mean: no image, no file.
      if (rec.pads[k].frames.empty() || rec.pads[k].mean.kpa.empty()) continue;
      const std::string image = "probe_" + std::to_string(id) + "_pad" + std::to_string(k) + ".png";
      hw::writePressurePng((fs::path(o.out) / image).string(), rec.pads[k].mean,
                           rig_params.tactile.nominal.full_scale_kpa);
      probe_file.device["pads"][k]["image"] = image;
    }
    const std::string file = probeFileName(id);
    writeProbeFile((fs::path(o.out) / file).string(), probe_file);
    json item = {{"grasp_id", id},
                 {"outcome", hw::toString(rec.outcome)},
                 {"file", file},
                 {"contacts", {rec.pads[0].contacts.size(), rec.pads[1].contacts.size()}},
                 {"contact_width_m", rec.contact_width}};
    if (rec.outcome == hw::ProbeOutcome::kFault) {
      item["fault"] = {{"code", hw::toString(rec.fault.code)},
                       {"message", rec.fault.message},
                       {"step", hw::toString(rec.fault_step)}};
      ++faults;
      // The simulated operator clears the fault before the next grasp (a real one must check).
      for (hw::Device* d : std::vector<hw::Device*>{rig.arm.get(), rig.gripper.get(),
                                                    rig.pads[0].get(), rig.pads[1].get()}) {
        if (d->state() == hw::LifecycleState::kError) d->recover();
      }
    } else if (rec.outcome == hw::ProbeOutcome::kContact) {
      ++contact;
    } else {
      ++none;
    }
    summary.push_back(item);
  }
  writeJsonFile((fs::path(o.out) / "summary.json").string(),
                {{"object", o.object},
                 {"grasps", o.grasps},
                 {"backend", "sim"},
                 {"seed", o.seed},
                 {"squeeze_m", params.squeeze},
                 {"squeeze_force_n", params.squeeze_force},
                 {"frames", params.frames},
                 {"world_from_base", matrixJson(rig_params.kinematics.world_from_base)},
                 {"world_from_object", matrixJson(rig_params.world_from_object)},
                 {"probes", summary}});
  std::cout << "probed " << ids.size() << " grasp(s) of " << fs::path(o.object).filename().string()
            << " on the simulated robot: " << contact << " with contact, " << none << " without, "
            << faults << " fault(s) -> " << o.out << "\n";
}

const RegisterCommand kRegister("probe", [](CLI::App& parent) {
  auto o = std::make_shared<ProbeOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "probe", "Execute grasps on the simulated robot and record the tactile pads");
  cmd->add_option("--object", o->object, "Object mesh (.ply, .obj), in the world frame")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--grasps", o->grasps, "Grasp pool (pool.json of 'palpate grasps')")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--ids", o->ids, "Grasp ids to probe, e.g. 3,7 (default: all)");
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--units", o->units, "Units of the mesh: m or mm")->capture_default_str();
  cmd->add_option("--object-pose", o->object_pose,
                  "world_from_object as a 4x4 row-major matrix (text or JSON); default identity");
  cmd->add_option("--base-pose", o->base_pose,
                  "world_from_base of the robot (4x4); default 0.5 m behind the origin along -Y");
  cmd->add_option("--squeeze-mm", o->squeeze_mm,
                  "Squeeze after contact (mm); 0 = close until the grip force stops the jaws")
      ->check(numberIn(0, 10, "a squeeze in mm"))
      ->capture_default_str();
  cmd->add_option("--squeeze-force", o->squeeze_force_n,
                  "Grip force of the squeeze (N, 20-130, the Hand-E's force register)")
      ->check(numberIn(20, 130, "a grip force in N"))
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "Tactile frames recorded per pad")
      ->check(wholeNumberIn(1, 100000, "frames per pad"))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the simulated sensor noise")
      ->check(seedNumber("the seed of the sensor noise"))
      ->capture_default_str();
  cmd->callback([o] { runProbe(*o); });
});

}  // namespace
}  // namespace palpate::app

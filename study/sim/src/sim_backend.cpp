#include "palpate/study/sim/sim_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/trial_metrics.h"
#include "palpate/hardware/camera.h"
#include "palpate/hardware/clock.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/sim/sim_rig.h"
#include "palpate/study/method_steps.h"

namespace palpate::study {

namespace {

using nlohmann::json;

constexpr std::pair<SimFaultKind, const char*> kKindNames[] = {
    {SimFaultKind::kArmAbort, "arm_abort"},
    {SimFaultKind::kEmergencyStop, "emergency_stop"},
    {SimFaultKind::kPoseNotReached, "pose_not_reached"},
    {SimFaultKind::kOutsideWorkspace, "outside_workspace"},
    {SimFaultKind::kGripperFault, "gripper_fault"},
    {SimFaultKind::kGripperTimeout, "gripper_timeout"},
    {SimFaultKind::kTactileDropout, "tactile_dropout"},
    {SimFaultKind::kTactileSaturation, "tactile_saturation"},
    {SimFaultKind::kCameraEmpty, "camera_empty"},
};

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

const char* toString(SimFaultKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

SimFaultKind simFaultKindFromString(const std::string& text) {
  std::string known;
  for (const auto& [k, name] : kKindNames) {
    if (text == name) return k;
    known += (known.empty() ? "" : ", ") + std::string(name);
  }
  throw Error("unknown simulator fault '" + text + "' (known: " + known + ")");
}

SimBackendParams simBackendParams(const StudyDefinition& def) {
  SimBackendParams p;
  p.method = methodParamsFromJson(def.method);
  p.analysis = analysisSettingsFromJson(def.analysis);
  if (!def.hand_geometry.empty()) p.hand = loadHandGeometry(def.hand_geometry);
  const json& bp = def.backend_params;
  if (bp.contains("sim_faults")) {
    const json& list = bp.at("sim_faults");
    if (!list.is_array()) throw Error("backend_params.sim_faults must be a list of faults");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const json& f = list[i];
      const std::string where = "backend_params.sim_faults[" + std::to_string(i) + "]";
      try {
        SimFault fault;
        fault.object = f.at("object").get<std::string>();
        fault.trial = f.value("trial", 1);
        fault.kind = simFaultKindFromString(f.at("kind").get<std::string>());
        fault.grasp_id = f.value("grasp_id", -1);
        const bool known = std::any_of(def.objects.begin(), def.objects.end(),
                                       [&](const ObjectSpec& o) { return o.name == fault.object; });
        if (!known) throw Error("object '" + fault.object + "' is not in the study");
        if (fault.trial < 1 || fault.trial > def.trials_per_object) {
          throw Error("trial must be in [1, " + std::to_string(def.trials_per_object) + "]");
        }
        p.faults.push_back(fault);
      } catch (const json::exception& e) {
        throw Error(where + ": needs object (text), kind (text), optional trial and grasp_id (" +
                    std::string(e.what()) + ")");
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
    }
  }
  if (bp.contains("sim_fault_rate")) {
    const json& r = bp.at("sim_fault_rate");
    if (!r.is_number() || !(r.get<double>() >= 0 && r.get<double>() <= 1)) {
      throw Error("backend_params.sim_fault_rate must be a number in [0, 1]");
    }
    p.fault_rate = r.get<double>();
  }
  if (bp.contains("sim_fault_kinds")) {
    p.fault_kinds.clear();
    for (const auto& k : bp.at("sim_fault_kinds")) {
      if (!k.is_string()) throw Error("backend_params.sim_fault_kinds must be a list of names");
      const SimFaultKind kind = simFaultKindFromString(k.get<std::string>());
      if (kind == SimFaultKind::kCameraEmpty) {
        throw Error("backend_params.sim_fault_kinds: camera_empty is a capture fault; list it in "
                    "sim_faults with its object and trial");
      }
      p.fault_kinds.push_back(kind);
    }
    if (p.fault_kinds.empty()) throw Error("backend_params.sim_fault_kinds is empty");
  }
  return p;
}

SimTrialBackend::SimTrialBackend(const StudyDefinition& def, SimBackendParams params)
    : def_(def), params_(std::move(params)) {
  params_.method.pool.validate();
  for (const auto& o : def_.objects) {
    if (o.capture != "sim") {
      throw Error("object '" + o.name + "': the sim backend renders objects from their mesh, but "
                  "its capture is '" + o.capture + "'; set capture: sim or use the real backend");
    }
    if (o.mesh.empty()) {
      throw Error("object '" + o.name + "' has no mesh; the simulator needs one (mesh: PATH)");
    }
  }
}

json SimTrialBackend::provenance() const {
  json faults = json::array();
  for (const auto& f : params_.faults) {
    faults.push_back({{"object", f.object}, {"trial", f.trial}, {"kind", toString(f.kind)},
                      {"grasp_id", f.grasp_id}});
  }
  return {{"backend", "sim"},
          {"hand", handGeometryJson(params_.hand)},
          {"camera_distance_m", params_.camera_distance},
          {"camera_height_m", params_.camera_height},
          {"squeeze_m", params_.probe.squeeze},
          {"squeeze_force_n", params_.method.probe.squeeze_force},
          {"foam_spread_m", params_.probe.foam.spread},
          {"frames", params_.probe.frames},
          {"reachability", params_.method.reachability},
          {"faults", faults},
          {"fault_rate", params_.fault_rate}};
}

std::shared_ptr<const hw::MeshBvh> SimTrialBackend::mesh(int object_index) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = meshes_.find(object_index);
  if (it != meshes_.end()) return it->second;
  if (object_index < 0 || object_index >= static_cast<int>(def_.objects.size())) {
    throw Error("sim backend: object index " + std::to_string(object_index) + " is not in the study");
  }
  const Mesh m = loadMesh(def_.objects[object_index].mesh);
  auto bvh = std::make_shared<const hw::MeshBvh>(m);
  meshes_[object_index] = bvh;
  return bvh;
}

std::string SimTrialBackend::encodeSource(const std::string& mesh_name, const SourceInfo& info) {
  const Eigen::Quaterniond q(info.base_from_object.linear());
  const Eigen::Vector3d t = info.base_from_object.translation();
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "sim:%s object=%d trial=%d pose=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                mesh_name.c_str(), info.object_index, info.trial_index, t.x(), t.y(), t.z(), q.w(),
                q.x(), q.y(), q.z());
  return buf;
}

SimTrialBackend::SourceInfo SimTrialBackend::decodeSource(const std::string& source) {
  const auto bad = [&] {
    return Error("capture source '" + source + "' was not written by the sim backend; the trial "
                 "was captured by another backend: redo its capture with this one");
  };
  const auto obj = source.find(" object="), pose = source.find(" pose=");
  if (source.rfind("sim:", 0) != 0 || obj == std::string::npos || pose == std::string::npos) {
    throw bad();
  }
  SourceInfo info;
  double v[7];
  if (std::sscanf(source.c_str() + obj, " object=%d trial=%d pose=%lf,%lf,%lf,%lf,%lf,%lf,%lf",
                  &info.object_index, &info.trial_index, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                  &v[6]) != 9) {
    throw bad();
  }
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (!(std::abs(q.norm() - 1.0) < 1e-6)) throw bad();
  info.base_from_object = Pose::Identity();
  info.base_from_object.linear() = q.normalized().toRotationMatrix();
  info.base_from_object.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return info;
}

const SimFault* SimTrialBackend::faultFor(const SourceInfo& where, bool capture,
                                          int grasp_id) const {
  const std::string& name = def_.objects.at(where.object_index).name;
  for (const auto& f : params_.faults) {
    if (f.object != name || f.trial != where.trial_index + 1) continue;
    if ((f.kind == SimFaultKind::kCameraEmpty) != capture) continue;
    if (capture || f.grasp_id < 0 || f.grasp_id == grasp_id) return &f;
  }
  return nullptr;
}

CaptureResult SimTrialBackend::capture(const CaptureRequest& request) {
  if (!request.object) throw InternalError("sim backend: capture without an object");
  auto bvh = mesh(request.object_index);
  SourceInfo info;
  info.object_index = request.object_index;
  info.trial_index = request.trial_index;
  // Rest the mesh on the table at the requested position and yaw (its own origin may be anywhere).
  const Eigen::Vector3d at = request.base_from_object.translation();
  const Eigen::Matrix3d r = request.base_from_object.linear();
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  info.base_from_object = hw::restingPose(*bvh, at.x(), at.y(), yaw);

  // The wrist camera above the table between the robot and the object, looking at the object.
  Eigen::Vector2d towards_base = -at.head<2>();
  towards_base = towards_base.norm() > 1e-6 ? towards_base.normalized() : Eigen::Vector2d(0, 1);
  const Eigen::Vector3d target(at.x(), at.y(), 0.04);
  const Eigen::Vector3d eye(at.x() + params_.camera_distance * towards_base.x(),
                            at.y() + params_.camera_distance * towards_base.y(),
                            params_.camera_height);
  hw::SimCameraParams cam;
  cam.world_from_camera = hw::lookAt(eye, target);
  cam.world_from_object = info.base_from_object;
  cam.seed = splitmix(request.seed ^ splitmix(static_cast<std::uint64_t>(request.attempt) + 1));
  cam.table_length = params_.table_length;
  cam.table_depth = params_.table_depth;
  auto clock = std::make_shared<hw::ManualClock>();
  hw::SimDepthCamera camera(bvh, clock, cam);
  hw::Capture shot;
  hw::Status s = camera.bringUp();
  if (s) s = camera.capture(shot);
  if (!s) throw Error("sim camera: " + s.message);
  const std::string mesh_name = std::filesystem::path(request.object->mesh).filename().string();
  if (request.attempt == 0 && faultFor(info, /*capture=*/true)) {
    // Injected: the camera returns an empty cloud (a USB drop-out on the real one).
    shot.cloud = std::make_shared<Cloud>();
  }
  if (!shot.cloud || countFinite(*shot.cloud) == 0) {
    throw Error("sim camera returned an empty cloud for '" + request.object->name +
                "' (attempt " + std::to_string(request.attempt) +
                "); check the camera connection and redo the capture");
  }
  ScenePrep prep = params_.scene;
  prep.base_from_camera = cam.world_from_camera;
  prep.seed_point = target;
  Scene scene = prepareScene(*shot.cloud, prep);
  if (scene.object_of_interest < 0) {
    throw Error("no object found on the table in the capture of '" + request.object->name +
                "'; redo the capture");
  }
  CaptureResult out;
  out.cloud = scene.objects[scene.object_of_interest].cloud;
  out.grid = gridCells(*shot.cloud, scene.objects[scene.object_of_interest].indices);
  out.base_from_camera = scene.base_from_camera;
  out.source = encodeSource(mesh_name, info);
  return out;
}

GraspPool SimTrialBackend::computePool(const CaptureResult& capture, std::uint64_t seed) {
  return methodPool(capture, params_.method, params_.hand, params_.probe.pre_grasp_distance, seed);
}

AlgorithmSelection SimTrialBackend::selectAlgorithm(const CaptureResult& capture,
                                                    const GraspPool& pool) {
  return methodSelection(capture, pool, params_.method);
}

ProbeResult SimTrialBackend::probe(const CaptureResult& capture, const Grasp& grasp,
                                   std::uint64_t seed) {
  const SourceInfo where = decodeSource(capture.source);
  hw::SimRigParams rig_params;
  rig_params.kinematics = hw::Gen3Params{};  // base frame = world frame
  rig_params.world_from_object = where.base_from_object;
  rig_params.tactile.seed = seed;
  // The jaws open as wide as the hand file says (offset fingers shift the whole stroke).
  rig_params.jaws.geometry.open_width = params_.hand.max_width;
  rig_params.jaws.geometry.closed_width = params_.hand.min_width;
  hw::ProbeParams pp = params_.probe;
  pp.squeeze_force = params_.method.probe.squeeze_force;  // the study's method.probe section
  // Approach with the jaws wide open: a grasp planned on a one-sided view underestimates the
  // object's width there, and the planned width plus a centimetre often meets the far side.
  pp.open_clearance = std::max(pp.open_clearance, params_.hand.max_width);

  const SimFault* fault = faultFor(where, /*capture=*/false, grasp.id);
  std::optional<SimFaultKind> kind;
  if (fault) kind = fault->kind;
  if (!kind && params_.fault_rate > 0) {
    const std::uint64_t h = splitmix(seed ^ 0x5eedfa17ULL);
    if (static_cast<double>(h >> 11) * 0x1.0p-53 < params_.fault_rate) {
      kind = params_.fault_kinds[splitmix(h) % params_.fault_kinds.size()];
    }
  }
  if (kind) {
    switch (*kind) {
      case SimFaultKind::kArmAbort:
        rig_params.arm.faults.push_back({hw::SimArmFaultKind::kAbort, 1, 0.5});
        break;
      case SimFaultKind::kEmergencyStop:
        rig_params.arm.faults.push_back({hw::SimArmFaultKind::kEmergencyStop, 1, 0.5});
        break;
      case SimFaultKind::kPoseNotReached:
        rig_params.arm.faults.push_back({hw::SimArmFaultKind::kPoseNotReached, 1, 0.7});
        break;
      case SimFaultKind::kOutsideWorkspace:
        rig_params.arm.faults.push_back({hw::SimArmFaultKind::kOutsideWorkspace, 0, 0.0});
        break;
      case SimFaultKind::kGripperFault:
        rig_params.jaws.fault_on_contact = 0x0E;  // overcurrent while gripping
        break;
      case SimFaultKind::kGripperTimeout:
        pp.gripper_timeout = std::chrono::milliseconds(1);
        break;
      case SimFaultKind::kTactileDropout:
        rig_params.tactile.fail_after_reads = pp.tare_frames + 2;
        break;
      case SimFaultKind::kTactileSaturation:
        // The arrays fail after the tare: every taxel stuck at full scale.
        rig_params.tactile.stuck_after_reads = pp.tare_frames;
        break;
      case SimFaultKind::kCameraEmpty:
        break;
    }
  }
  pp.foam = rig_params.tactile.foam;
  hw::SimRig rig = hw::makeSimRig(mesh(where.object_index), rig_params);
  const hw::ProbeRecord rec = hw::probeGrasp(rig.devices(), grasp, pp);

  ProbeResult out = rec.observation;
  const double full_scale = rig_params.tactile.nominal.full_scale_kpa;
  for (int k = 0; k < 2; ++k) {
    const PadObservation& dst = out.pads[k];
    // Taxels clipped at full scale are data (the pad saturates per taxel, as the real array
    // does). Only a pad at full scale on every taxel is a sensor fault: no contact can be told
    // from such an image, and at the default 20 N grip it cannot happen (a pad carries 57 N
    // before all of it clips: docs/tactile_model.md "Squeeze"). Checked first: a failed array
    // also fakes an early contact. (Within 1% of full scale: the mean of tared, quantized
    // frames sits just below it.)
    const int saturated = static_cast<int>((dst.pressure_kpa.array() >= 0.99 * full_scale).count());
    const int taxels = static_cast<int>(dst.pressure_kpa.size());
    if (out.ok && saturated == taxels) {
      out.ok = false;
      out.fault_step = "squeeze";
      std::ostringstream os;
      os << "tactile: pad " << k << " saturated on all " << taxels << " taxels (full scale "
         << full_scale << " kPa), contact or not; check the pad's calibration and connection";
      out.fault = os.str();
    }
  }
  // The object already between the pads when the close began (wider than the opening there):
  // the real arm would have hit it on the approach.
  const double opening = std::min(params_.hand.max_width, grasp.width + pp.open_clearance);
  if (out.ok && rec.outcome == hw::ProbeOutcome::kContact &&
      rec.contact_width >= opening - 0.0005) {
    out.ok = false;
    out.fault_step = "approach";
    std::ostringstream os;
    os << "collision: the object filled the open jaws (" << opening * 1000.0
       << " mm) before they closed; it is wider than the opening at this grasp";
    out.fault = os.str();
  }
  return out;
}

std::vector<MatchMetrics> SimTrialBackend::compare(
    const std::vector<Grasp>& reference, const std::vector<ProbeResult>& reference_probes,
    const std::vector<Grasp>& compared, const std::vector<ProbeResult>& compared_probes) {
  return methodCompare(reference, reference_probes, compared, compared_probes, params_.analysis);
}

}  // namespace palpate::study

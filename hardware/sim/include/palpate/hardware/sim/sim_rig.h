#pragma once

#include <array>
#include <memory>

#include "palpate/core/types.h"
#include "palpate/hardware/clock.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/probe.h"
#include "palpate/hardware/sim/hande_model.h"
#include "palpate/hardware/sim/mesh_bvh.h"
#include "palpate/hardware/sim/sim_arm.h"
#include "palpate/hardware/sim/sim_contact.h"
#include "palpate/hardware/sim/sim_hande.h"

namespace palpate::hw {

// The whole simulated robot of one trial: Gen3 + Hand-E + two tactile pads, on one manual clock,
// touching one object. Every part is the ordinary simulated backend; the rig only wires them.
struct SimRigParams {
  Gen3Params kinematics = defaultKinematics();
  SimArmParams arm;
  HandEModelParams jaws;
  HandEGripperParams gripper;
  SimTactileParams tactile;
  Pose world_from_object = Pose::Identity();
  double max_slide = 0.03;  // m the object may slide along the closing axis (SimWorld)

  // The robot base 0.5 m behind the world origin (the object) along -Y, on the table, so objects
  // placed around the origin are in easy reach.
  static Gen3Params defaultKinematics();
};

struct SimRig {
  std::shared_ptr<ManualClock> clock;
  std::shared_ptr<Gen3Kinematics> kinematics;
  std::shared_ptr<SimArm> arm;
  std::shared_ptr<HandEModel> jaws;
  std::shared_ptr<SimHandE> gripper;
  std::shared_ptr<SimContact> contact;
  std::array<std::shared_ptr<SimTactilePad>, 2> pads;

  ProbeRig devices() const;
};

// `object` may be null (empty air).
SimRig makeSimRig(std::shared_ptr<const MeshBvh> object, const SimRigParams& params = {});

}  // namespace palpate::hw

#include "palpate/hardware/sim/sim_rig.h"

namespace palpate::hw {

Gen3Params SimRigParams::defaultKinematics() {
  Gen3Params p;
  p.world_from_base = Pose::Identity();
  p.world_from_base.translation() = Eigen::Vector3d(0.0, -0.5, 0.0);
  return p;
}

ProbeRig SimRig::devices() const {
  ProbeRig r;
  r.arm = arm.get();
  r.gripper = gripper.get();
  r.pads = {pads[0].get(), pads[1].get()};
  r.kinematics = kinematics.get();
  return r;
}

SimRig makeSimRig(std::shared_ptr<const MeshBvh> object, const SimRigParams& params) {
  SimRig rig;
  rig.clock = makeManualClock();
  rig.kinematics = std::make_shared<Gen3Kinematics>(params.kinematics);
  rig.arm = std::make_shared<SimArm>(rig.kinematics, rig.clock, params.arm);
  rig.jaws = std::make_shared<HandEModel>(rig.clock, params.jaws);
  HandEGripperParams gp = params.gripper;
  gp.geometry = params.jaws.geometry;
  rig.gripper = std::make_shared<SimHandE>(rig.jaws, rig.clock, gp);
  SimWorld world{std::move(object), params.world_from_object, params.max_slide};
  rig.contact = std::make_shared<SimContact>(world, rig.arm, params.tactile.geometry,
                                             params.tactile.foam, gp.geometry.open_width);
  rig.jaws->setLoad(rig.contact);
  for (int k = 0; k < 2; ++k) {
    rig.pads[k] =
        std::make_shared<SimTactilePad>(k, rig.clock, rig.contact, rig.jaws, params.tactile);
  }
  return rig;
}

}  // namespace palpate::hw

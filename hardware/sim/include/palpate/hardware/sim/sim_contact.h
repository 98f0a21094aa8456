#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "palpate/core/types.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/sim/hande_model.h"
#include "palpate/hardware/sim/mesh_bvh.h"
#include "palpate/hardware/tactile.h"

namespace palpate::hw {

class SimArm;

// What the simulated robot touches: one rigid object mesh resting in the world. No object =
// empty air. A grasp planned on a one-sided view is rarely centred on the object: the first pad
// to touch pushes a light object along the closing axis until the other pad meets it (the
// Hand-E's fingers are coupled; the paper's objects stand free on the table). The simulator
// models that slide, up to max_slide; 0 fixes the object in place (only the pad that reaches it
// first touches).
struct SimWorld {
  std::shared_ptr<const MeshBvh> object;  // may be null
  Pose world_from_object = Pose::Identity();
  double max_slide = 0.03;  // m along the closing axis, >= 0
};

// Pad-object contact of the simulated gripper. For the arm's current TCP pose it casts one ray per
// taxel across the open jaws (along the closing axis, from the open pad position inwards) and
// keeps where the object surface starts; the penetration of a taxel at jaw width w is then
// pad_position(w) - surface, i.e. the foam compression. The same surfaces drive the jaw load (the
// force at which the Hand-E stops, gOBJ = 2) and the simulated pressure, so they agree.
class SimContact final : public JawLoad {
 public:
  SimContact(SimWorld world, std::shared_ptr<const SimArm> arm, PadGeometry geometry,
             FoamModel foam, double open_width);

  // N: the larger of the two pads' foam forces; +inf once a taxel bottoms out (rigid finger).
  double force(double width) const override;
  // Per taxel (row-major) compression of the foam (m, >= 0, not capped) at jaw width `width`.
  std::vector<double> penetration(int pad, double width) const;
  const PadGeometry& geometry() const { return geometry_; }
  const FoamModel& foam() const { return foam_; }
  const SimWorld& world() const { return world_; }

 private:
  // Surface positions along the TCP y axis (m), NaN where the ray misses; cached per arm pose.
  std::array<std::vector<double>, 2> surfaces() const;
  SimWorld world_;
  std::shared_ptr<const SimArm> arm_;
  PadGeometry geometry_;
  FoamModel foam_;
  double open_width_;
  mutable std::mutex mutex_;
  mutable bool cached_ = false;
  mutable JointVector cached_q_ = JointVector::Zero();
  mutable std::array<std::vector<double>, 2> cache_;
};

struct SimTactileParams {
  PadGeometry geometry;
  FoamModel foam;
  TaxelCalibration nominal;     // what the sensor ships with (no offsets: tare it)
  double offset_mean = 1000.0;  // counts, per-taxel baseline mean (what tare removes)
  double offset_sigma = 60.0;   // counts, spread of the baselines across taxels
  double noise_sigma = 6.0;     // counts, white noise per reading (~0.015 kPa)
  std::uint64_t seed = 7;       // std::mt19937_64 seed (pad index is mixed in)
  int fail_after_reads = -1;    // injected fault: reads after this many fail (kCommunication)
  // Injected fault: reads after this many report full scale on every taxel (a failed array whose
  // readings are stuck at the top of the range), -1 = never.
  int stuck_after_reads = -1;
};

// A simulated tactile array on one finger: compression -> pressure (FoamModel), saturation at
// full scale (5 psi), 14-bit quantization with baseline offsets and seeded noise, timestamps from
// the injected clock.
class SimTactilePad final : public TactileSensor {
 public:
  SimTactilePad(int pad, ClockPtr clock, std::shared_ptr<const SimContact> contact,
                std::shared_ptr<HandEModel> jaws, SimTactileParams params = {});
  Status read(TactileFrame& frame) override;
  int reads() const { return reads_; }

 private:
  std::shared_ptr<const SimContact> contact_;
  std::shared_ptr<HandEModel> jaws_;
  SimTactileParams params_;
  std::vector<double> offsets_;
  std::mt19937_64 rng_;
  int reads_ = 0;
};

}  // namespace palpate::hw

#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate::hw {

constexpr int kGen3Joints = 7;
using JointVector = Eigen::Matrix<double, kGen3Joints, 1>;

// Flange -> TCP for the Robotiq Hand-E with the tactile pads. The TCP is the grasp frame of
// docs/method.md ("Grasp frame"): origin midway between the pad centres, x = approach (the flange's
// z), y = closing direction (the flange's y), z = hand axis (x cross y = the flange's -x).
// `pad_centre_depth` is the distance from the flange face to the pad centres along the flange z
// (m). 0.135 m is an estimate for the Hand-E on Kinova's coupling: about 0.16 m from the flange to
// the fingertips minus half the 55 mm pad; measure it on the rig and pass the measured value.
Pose handEFlangeFromTcp(double pad_centre_depth = 0.135);

// The Kinova Gen3 7-DoF with a tool, placed in the world. "World" is the frame of the clouds and
// grasps: the robot base when the camera pose is known (then world_from_base = identity), or the
// levelled table frame of prepareScene when it is not (then this is the robot's pose on the table).
struct Gen3Params {
  Pose world_from_base = Pose::Identity();
  Pose flange_from_tcp = handEFlangeFromTcp();
  // Joint limits (rad). Joints 1, 3, 5, 7 are continuous (+-inf); J2 +-2.24, J4 +-2.57, J6 +-2.09.
  JointVector lower = (JointVector() << -kInf, -2.24, -kInf, -2.57, -kInf, -2.09, -kInf).finished();
  JointVector upper = (JointVector() << kInf, 2.24, kInf, 2.57, kInf, 2.09, kInf).finished();
  double joint_speed = 0.8727;      // rad/s, every joint (Gen3 limit), > 0
  double joint_acceleration = 2.0;  // rad/s^2 for the simulator's trapezoidal profiles, > 0
  double cartesian_speed = 0.5;     // m/s, TCP speed limit of linear moves, > 0

  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

struct IkParams {
  int random_seeds = 12;                // restarts from seeded random configurations after the
                                        // caller's seed and home fail, >= 0
  std::uint64_t seed = 1;               // std::mt19937_64 seed of the restarts
  double position_tolerance = 2e-4;     // m, accepted FK(IK(p)) error
  double orientation_tolerance = 2e-3;  // rad, accepted FK(IK(p)) error
  int max_iterations = 300;             // per restart (KDL Levenberg-Marquardt), > 0
};

// Whether a grasp can be executed: pre-grasp (backed off along -approach) and grasp both have IK
// solutions within the joint limits; the grasp is solved from the pre-grasp solution so that the
// approach is a short joint motion.
struct ReachParams {
  double pre_grasp_distance = 0.10;  // m, back-off along -approach, >= 0
  IkParams ik;
};

// Joint solutions tried before the usual seeds, e.g. a reachability map's stored ones
// (reachability_map.h). They only move where the search starts: every answer is still checked by
// FK against the tolerances and the limits.
struct ReachWarmStart {
  std::optional<JointVector> pre_grasp;  // tried before home for the pre-grasp
  std::optional<JointVector> grasp;      // tried after the pre-grasp solution for the grasp
};

struct GraspReach {
  bool reachable = false;
  JointVector pre_grasp = JointVector::Zero();
  JointVector grasp = JointVector::Zero();
  double config_distance = 0.0;  // |q_grasp - home| (rad), for the pool's ranking cost
};

// Forward and inverse kinematics on KDL, from the DH table of docs/method.md ("Hardware facts").
// Owns the KDL chain; every call is const and thread-safe (solvers are made per call).
class Gen3Kinematics {
 public:
  explicit Gen3Kinematics(const Gen3Params& params = {});
  ~Gen3Kinematics();
  Gen3Kinematics(const Gen3Kinematics&) = delete;
  Gen3Kinematics& operator=(const Gen3Kinematics&) = delete;

  // Kinova's "Home" position: (0, 15, 180, -130, 0, 55, 90) degrees.
  static JointVector home();

  Pose baseFromFlange(const JointVector& q) const;
  Pose baseFromTcp(const JointVector& q) const;
  Pose worldFromTcp(const JointVector& q) const;
  // baseFromTcp of many configurations with one solver (the reachability map's build).
  std::vector<Pose> baseFromTcp(const std::vector<JointVector>& qs) const;

  // A joint solution reaching base_from_tcp within the tolerances and limits, tried from `seed`,
  // then home, then seeded random restarts; continuous joints are wrapped to the nearest turn of
  // the seed. std::nullopt when none is found (outside the workspace or the limits).
  std::optional<JointVector> inverse(const Pose& base_from_tcp, const JointVector& seed,
                                     const IkParams& params = {}) const;
  // The same search with `seeds` tried in their order before home and the restarts (a seed equal
  // to one tried before is skipped: the solver is deterministic); continuous joints wrap to the
  // nearest turn of `wrap_near`.
  std::optional<JointVector> inverse(const Pose& base_from_tcp,
                                     const std::vector<JointVector>& seeds,
                                     const JointVector& wrap_near, const IkParams& params) const;

  // The grasp is in the world frame (Grasp::frame is world_from_grasp = world_from_tcp). The
  // pre-grasp is solved from `warm.pre_grasp` (if any), then home; the grasp from the pre-grasp
  // solution, then `warm.grasp` (if any), then home.
  GraspReach reach(const Grasp& grasp, const ReachParams& params = {},
                   const ReachWarmStart& warm = {}) const;

  bool withinLimits(const JointVector& q) const;
  // Upper bound of |TCP - base| over all joint positions (m): the sum of the chain's offsets.
  double reachBound() const;
  const Gen3Params& params() const { return params_; }
  Pose baseFromWorld() const { return params_.world_from_base.inverse(); }

 private:
  struct Impl;
  Gen3Params params_;
  std::unique_ptr<Impl> impl_;
};

// The predicate generateGraspPool takes for optional reachability (docs/method.md "Grasp pool").
std::function<bool(const Grasp&)> reachabilityPredicate(
    std::shared_ptr<const Gen3Kinematics> kinematics, const ReachParams& params = {});

// The pre-grasp of a grasp pose: backed off `distance` m along -approach (the pose's x axis).
Pose preGraspPose(const Pose& grasp, double distance);

// Position (m) and rotation angle (rad) between two poses.
double positionError(const Pose& a, const Pose& b);
double rotationError(const Pose& a, const Pose& b);

}  // namespace palpate::hw

#include "palpate/hardware/kinematics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "palpate/core/error.h"

namespace palpate::hw {
namespace {

// Classic DH rows of the Gen3 7-DoF (theta offset, d, alpha), a = 0 everywhere (docs/method.md).
struct DhRow {
  double theta_offset, d, alpha;
};
constexpr DhRow kGen3Dh[kGen3Joints + 0] = {{0.0, -0.2848, M_PI / 2},  {M_PI, -0.0118, M_PI / 2},
                                            {M_PI, -0.4208, M_PI / 2}, {M_PI, -0.0128, M_PI / 2},
                                            {M_PI, -0.3143, M_PI / 2}, {M_PI, 0.0, M_PI / 2},
                                            {M_PI, -0.1674, M_PI}};

Pose toPose(const KDL::Frame& f) {
  Pose p = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.linear()(r, c) = f.M(r, c);
    p.translation()[r] = f.p[r];
  }
  return p;
}

KDL::Frame toFrame(const Pose& p) {
  KDL::Rotation m(p.linear()(0, 0), p.linear()(0, 1), p.linear()(0, 2), p.linear()(1, 0),
                  p.linear()(1, 1), p.linear()(1, 2), p.linear()(2, 0), p.linear()(2, 1),
                  p.linear()(2, 2));
  return KDL::Frame(m, KDL::Vector(p.translation().x(), p.translation().y(), p.translation().z()));
}

bool isContinuous(double lower, double upper) {
  return !std::isfinite(lower) || !std::isfinite(upper);
}

void checkParams(const Gen3Params& p) {
  auto bad = [](const std::string& what) { throw Error("Gen3Params." + what); };
  if (!p.world_from_base.matrix().allFinite()) bad("world_from_base is not finite");
  if (!p.flange_from_tcp.matrix().allFinite()) bad("flange_from_tcp is not finite");
  for (int i = 0; i < kGen3Joints; ++i) {
    if (!(p.lower[i] < p.upper[i])) {
      std::ostringstream os;
      os << "lower/upper of joint " << i + 1 << " = " << p.lower[i] << "/" << p.upper[i]
         << ": lower must be below upper (rad; +-inf for continuous joints)";
      bad(os.str());
    }
  }
  if (!(p.joint_speed > 0)) bad("joint_speed must be > 0 rad/s");
  if (!(p.joint_acceleration > 0)) bad("joint_acceleration must be > 0 rad/s^2");
  if (!(p.cartesian_speed > 0)) bad("cartesian_speed must be > 0 m/s");
}

}  // namespace

Pose handEFlangeFromTcp(double pad_centre_depth) {
  if (!std::isfinite(pad_centre_depth) || pad_centre_depth < 0 || pad_centre_depth > 0.5) {
    throw Error("handEFlangeFromTcp: pad_centre_depth = " + std::to_string(pad_centre_depth) +
                " m is outside [0, 0.5] m; give the flange-to-pad-centre distance in metres");
  }
  Pose p = Pose::Identity();
  p.linear().col(0) = Eigen::Vector3d::UnitZ();   // approach = flange z
  p.linear().col(1) = Eigen::Vector3d::UnitY();   // closing = flange y
  p.linear().col(2) = -Eigen::Vector3d::UnitX();  // hand axis = approach x closing
  p.translation() = Eigen::Vector3d(0, 0, pad_centre_depth);
  return p;
}

struct Gen3Kinematics::Impl {
  KDL::Chain chain;
  double reach = 0.0;  // upper bound of |TCP - base| (m), for a quick workspace reject
};

Gen3Kinematics::Gen3Kinematics(const Gen3Params& params)
    : params_(params), impl_(std::make_unique<Impl>()) {
  checkParams(params_);
  // docs/method.md "Verified": a fixed base->0 segment DH(0, pi, 0, 0), then per row a RotZ joint
  // followed by DH(a = 0, alpha, d, theta offset).
  impl_->chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame::DH(0, M_PI, 0, 0)));
  for (const DhRow& row : kGen3Dh) {
    impl_->chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                         KDL::Frame::DH(0, row.alpha, row.d, row.theta_offset)));
    impl_->reach += std::abs(row.d);
  }
  impl_->chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::None), toFrame(params_.flange_from_tcp)));
  impl_->reach += params_.flange_from_tcp.translation().norm();
}

Gen3Kinematics::~Gen3Kinematics() = default;

JointVector Gen3Kinematics::home() {
  constexpr double d = M_PI / 180.0;
  return (JointVector() << 0.0, 15 * d, 180 * d, -130 * d, 0.0, 55 * d, 90 * d).finished();
}

Pose Gen3Kinematics::baseFromFlange(const JointVector& q) const {
  return baseFromTcp(q) * params_.flange_from_tcp.inverse();
}

Pose Gen3Kinematics::baseFromTcp(const JointVector& q) const {
  if (!q.allFinite()) throw Error("Gen3Kinematics: joint vector has non-finite entries");
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::JntArray jq(kGen3Joints);
  for (int i = 0; i < kGen3Joints; ++i) jq(i) = q[i];
  KDL::Frame f;
  fk.JntToCart(jq, f);
  return toPose(f);
}

std::vector<Pose> Gen3Kinematics::baseFromTcp(const std::vector<JointVector>& qs) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::JntArray jq(kGen3Joints);
  KDL::Frame f;
  std::vector<Pose> out;
  out.reserve(qs.size());
  for (const JointVector& q : qs) {
    if (!q.allFinite()) throw Error("Gen3Kinematics: joint vector has non-finite entries");
    for (int i = 0; i < kGen3Joints; ++i) jq(i) = q[i];
    fk.JntToCart(jq, f);
    out.push_back(toPose(f));
  }
  return out;
}

Pose Gen3Kinematics::worldFromTcp(const JointVector& q) const {
  return params_.world_from_base * baseFromTcp(q);
}

bool Gen3Kinematics::withinLimits(const JointVector& q) const {
  for (int i = 0; i < kGen3Joints; ++i) {
    if (!std::isfinite(q[i]) || q[i] < params_.lower[i] - 1e-9 || q[i] > params_.upper[i] + 1e-9)
      return false;
  }
  return true;
}

std::optional<JointVector> Gen3Kinematics::inverse(const Pose& target, const JointVector& seed,
                                                   const IkParams& ik) const {
  return inverse(target, std::vector<JointVector>{seed}, seed, ik);
}

std::optional<JointVector> Gen3Kinematics::inverse(const Pose& target,
                                                   const std::vector<JointVector>& first_seeds,
                                                   const JointVector& wrap_near,
                                                   const IkParams& ik) const {
  if (!target.matrix().allFinite())
    throw Error("Gen3Kinematics::inverse: the target pose is not finite");
  if (!wrap_near.allFinite())
    throw Error("Gen3Kinematics::inverse: the seed has non-finite entries");
  for (const JointVector& s : first_seeds) {
    if (!s.allFinite()) throw Error("Gen3Kinematics::inverse: the seed has non-finite entries");
  }
  if (ik.random_seeds < 0 || ik.max_iterations <= 0 || !(ik.position_tolerance > 0) ||
      !(ik.orientation_tolerance > 0)) {
    throw Error("IkParams: random_seeds >= 0, max_iterations > 0 and positive tolerances needed");
  }
  if (target.translation().norm() > impl_->reach) return std::nullopt;

  // Position and rotation weigh alike: an arm of ~1 m makes 1 rad and 1 m comparable.
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
  KDL::ChainIkSolverPos_LMA solver(impl_->chain, weights, 1e-9, ik.max_iterations, 1e-15);
  const KDL::Frame goal = toFrame(target);

  std::vector<JointVector> seeds = first_seeds;
  seeds.push_back(home());
  std::mt19937_64 rng(ik.seed);
  for (int k = 0; k < ik.random_seeds; ++k) {
    JointVector s;
    for (int i = 0; i < kGen3Joints; ++i) {
      const double lo = isContinuous(params_.lower[i], params_.upper[i]) ? -M_PI : params_.lower[i];
      const double hi = isContinuous(params_.lower[i], params_.upper[i]) ? M_PI : params_.upper[i];
      s[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    seeds.push_back(s);
  }
  KDL::JntArray in(kGen3Joints), out(kGen3Joints);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const JointVector& s = seeds[k];
    // LMA is deterministic: a seed tried before gives the same failure again.
    if (std::find(seeds.begin(), seeds.begin() + k, s) != seeds.begin() + k) continue;
    for (int i = 0; i < kGen3Joints; ++i) in(i) = s[i];
    solver.CartToJnt(in, goal, out);  // the result is checked below whatever the return code
    JointVector q;
    for (int i = 0; i < kGen3Joints; ++i) {
      const double v = out(i);
      // Same physical configuration, nearest turn: continuous joints near `wrap_near`, limited
      // joints in (-pi, pi] where their limits live.
      q[i] = isContinuous(params_.lower[i], params_.upper[i])
                 ? wrap_near[i] + std::remainder(v - wrap_near[i], 2 * M_PI)
                 : std::remainder(v, 2 * M_PI);
    }
    if (!q.allFinite() || !withinLimits(q)) continue;
    const Pose reached = baseFromTcp(q);
    if (positionError(reached, target) <= ik.position_tolerance &&
        rotationError(reached, target) <= ik.orientation_tolerance) {
      return q;
    }
  }
  return std::nullopt;
}

double Gen3Kinematics::reachBound() const { return impl_->reach; }

Pose preGraspPose(const Pose& grasp, double distance) {
  Pose pre = grasp;
  pre.translation() -= distance * grasp.linear().col(0);
  return pre;
}

GraspReach Gen3Kinematics::reach(const Grasp& grasp, const ReachParams& params,
                                 const ReachWarmStart& warm) const {
  if (!(params.pre_grasp_distance >= 0) || !std::isfinite(params.pre_grasp_distance)) {
    throw Error("ReachParams.pre_grasp_distance must be a finite distance >= 0 m");
  }
  GraspReach r;
  const Pose base_from_grasp = baseFromWorld() * grasp.frame;
  const Pose base_from_pre = preGraspPose(base_from_grasp, params.pre_grasp_distance);
  std::vector<JointVector> seeds;
  if (warm.pre_grasp) seeds.push_back(*warm.pre_grasp);
  seeds.push_back(home());
  const auto pre = inverse(base_from_pre, seeds, home(), params.ik);
  if (!pre) return r;
  seeds = {*pre};
  if (warm.grasp) seeds.push_back(*warm.grasp);
  const auto at = inverse(base_from_grasp, seeds, *pre, params.ik);
  if (!at) return r;
  r.reachable = true;
  r.pre_grasp = *pre;
  r.grasp = *at;
  r.config_distance = (*at - home()).norm();
  return r;
}

std::function<bool(const Grasp&)> reachabilityPredicate(
    std::shared_ptr<const Gen3Kinematics> kinematics, const ReachParams& params) {
  if (!kinematics) throw Error("reachabilityPredicate: no kinematics given");
  return [kinematics, params](const Grasp& g) { return kinematics->reach(g, params).reachable; };
}

double positionError(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

double rotationError(const Pose& a, const Pose& b) {
  const Eigen::AngleAxisd d(a.linear().transpose() * b.linear());
  return std::abs(d.angle());
}

}  // namespace palpate::hw

#include "palpate/hardware/sim/sim_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "palpate/core/error.h"
#include "palpate/hardware/sim/foam_spread.h"
#include "palpate/hardware/sim/sim_arm.h"

namespace palpate::hw {
namespace {
constexpr double kRayMargin = 0.002;  // m beyond the open pad where the rays start
}

SimContact::SimContact(SimWorld world, std::shared_ptr<const SimArm> arm, PadGeometry geometry,
                       FoamModel foam, double open_width)
    : world_(std::move(world)),
      arm_(std::move(arm)),
      geometry_(geometry),
      foam_(foam),
      open_width_(open_width) {
  if (!arm_) throw Error("SimContact: no arm given");
  if (!(foam_.thickness > 0) || !(foam_.stiffness > 0)) {
    throw Error("FoamModel: thickness (m) and stiffness (kPa/m) must be > 0");
  }
  if (!(open_width_ > 0)) throw Error("SimContact: open_width must be > 0 m");
  if (!(world_.max_slide >= 0 && world_.max_slide < 1.0)) {
    throw Error("SimWorld: max_slide must be in [0, 1) m; 0 fixes the object in place");
  }
}

std::array<std::vector<double>, 2> SimContact::surfaces() const {
  const ArmState s = arm_->readState();
  std::lock_guard<std::mutex> lock(mutex_);
  if (cached_ && s.q == cached_q_) return cache_;
  const int n = geometry_.taxels();
  std::array<std::vector<double>, 2> out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out[0].assign(n, nan);
  out[1].assign(n, nan);
  if (world_.object) {
    const Pose world_from_tcp = arm_->kinematics().params().world_from_base * s.base_from_tcp;
    const Pose object_from_tcp = world_.world_from_object.inverse() * world_from_tcp;
    const double start = 0.5 * open_width_ + kRayMargin;
    for (int pad = 0; pad < 2; ++pad) {
      const Pose tcp_from_pad = tcpFromPad(pad, 2 * start);  // pads at the ray start
      const double dir = pad == 0 ? 1.0 : -1.0;              // along +y from pad 0, -y from 1
      const Eigen::Vector3f d =
          (object_from_tcp.linear() * Eigen::Vector3d(0, dir, 0)).cast<float>();
      for (int r = 0; r < geometry_.rows; ++r) {
        for (int c = 0; c < geometry_.cols; ++c) {
          const Eigen::Vector3f o =
              (object_from_tcp * (tcp_from_pad * geometry_.taxelCentre3d(r, c))).cast<float>();
          MeshBvh::Hit hit;
          if (world_.object->intersect(o, d, 0.0f, static_cast<float>(2 * start), hit)) {
            out[pad][r * geometry_.cols + c] = dir * (-start + hit.t);
          }
        }
      }
    }
  }
  // The object slides along the closing axis until both pads touch at the same width. Pad 0
  // (at y = -w/2) first meets its most negative surface, pad 1 (at +w/2) its most positive one;
  // shifting every surface by delta makes the two symmetric about the grasp centre.
  if (world_.max_slide > 0) {
    double near0 = std::numeric_limits<double>::infinity();
    double near1 = -std::numeric_limits<double>::infinity();
    for (double v : out[0]) {
      if (!std::isnan(v)) near0 = std::min(near0, v);
    }
    for (double v : out[1]) {
      if (!std::isnan(v)) near1 = std::max(near1, v);
    }
    if (std::isfinite(near0) && std::isfinite(near1) && near0 < near1) {
      const double delta =
          std::clamp(-0.5 * (near0 + near1), -world_.max_slide, world_.max_slide);
      for (auto& pad : out) {
        for (double& v : pad) v += delta;
      }
    }
  }
  cache_ = out;
  cached_q_ = s.q;
  cached_ = true;
  return out;
}

std::vector<double> SimContact::penetration(int pad, double width) const {
  if (pad != 0 && pad != 1) throw Error("SimContact: pad must be 0 or 1");
  const auto surf = surfaces();
  std::vector<double> pen(surf[pad].size(), 0.0);
  for (std::size_t i = 0; i < pen.size(); ++i) {
    const double s = surf[pad][i];
    if (std::isnan(s)) continue;
    // Pad 0 sits at y = -w/2 moving +y, pad 1 at +w/2 moving -y.
    pen[i] = std::max(0.0, pad == 0 ? -0.5 * width - s : s - 0.5 * width);
  }
  return pen;
}

double SimContact::force(double width) const {
  double worst = 0.0;
  for (int pad = 0; pad < 2; ++pad) {
    double f = 0.0;
    for (double p : penetration(pad, width)) {
      if (p >= foam_.thickness) return std::numeric_limits<double>::infinity();
      f += foam_.pressureKpa(p) * 1e3 * geometry_.taxelArea();  // kPa -> Pa, x m^2 -> N
    }
    worst = std::max(worst, f);
  }
  return worst;
}

SimTactilePad::SimTactilePad(int pad, ClockPtr clock, std::shared_ptr<const SimContact> contact,
                             std::shared_ptr<HandEModel> jaws, SimTactileParams params)
    : TactileSensor("sim_pad" + std::to_string(pad), std::move(clock), pad, params.geometry,
                    params.nominal),
      contact_(std::move(contact)),
      jaws_(std::move(jaws)),
      params_(params),
      rng_(params.seed * 1000003ULL + static_cast<std::uint64_t>(pad)) {
  if (!contact_ || !jaws_) throw Error("SimTactilePad: contact model and jaws are required");
  if (pad != 0 && pad != 1) throw Error("SimTactilePad: pad must be 0 or 1");
  if (params_.noise_sigma < 0 || params_.offset_sigma < 0) {
    throw Error("SimTactileParams: noise_sigma and offset_sigma must be >= 0 counts");
  }
  std::normal_distribution<double> spread(params_.offset_mean, params_.offset_sigma);
  offsets_.resize(static_cast<std::size_t>(params_.geometry.taxels()));
  for (double& o : offsets_) o = std::max(0.0, spread(rng_));
}

Status SimTactilePad::read(TactileFrame& frame) {
  if (Status s = requireActive("read"); !s) return s;
  if (params_.fail_after_reads >= 0 && reads_ >= params_.fail_after_reads) {
    return fault(FaultCode::kCommunication,
                 name() + ": no frame from the tactile array (injected link failure after " +
                     std::to_string(params_.fail_after_reads) + " reads)");
  }
  const bool stuck = params_.stuck_after_reads >= 0 && reads_ >= params_.stuck_after_reads;
  ++reads_;
  const auto& g = params_.geometry;
  const auto& cal = params_.nominal;
  const std::vector<double> pen = contact_->penetration(pad(), jaws_->width());
  std::vector<double> local(pen.size());
  for (std::size_t i = 0; i < pen.size(); ++i) local[i] = params_.foam.pressureKpa(pen[i]);
  const std::vector<double> spread = spreadLoad(local, g, params_.foam.spread);
  std::normal_distribution<double> noise(0.0, params_.noise_sigma);
  frame.pad = pad();
  frame.rows = g.rows;
  frame.cols = g.cols;
  frame.stamp = clock()->now();
  frame.counts.resize(pen.size());
  for (std::size_t i = 0; i < pen.size(); ++i) {
    // Each taxel saturates on its own at the array's full scale (5 psi): a clipped taxel is a
    // reading at full scale, as the real array reports it.
    const double kpa = stuck ? cal.full_scale_kpa : std::min(spread[i], cal.full_scale_kpa);
    const double counts = offsets_[i] + kpa / cal.kpa_per_count + noise(rng_);
    frame.counts[i] = static_cast<std::uint16_t>(
        std::clamp<long>(std::lround(counts), 0L, static_cast<long>(cal.max_count)));
  }
  return {};
}

}  // namespace palpate::hw

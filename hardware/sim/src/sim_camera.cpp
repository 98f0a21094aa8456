#include "palpate/hardware/sim/sim_camera.h"

#include <cmath>
#include <limits>
#include <random>

#include "palpate/core/error.h"

namespace palpate::hw {
namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
double uniform(std::uint64_t& state) {
  state = splitmix(state);
  return ((state >> 11) + 0.5) * (1.0 / 9007199254740992.0);  // (0, 1)
}

void checkParams(const SimCameraParams& p) {
  const auto& k = p.intrinsics;
  validateIntrinsics(k, "SimCameraParams.intrinsics");
  if (k.hasDistortion()) {
    throw Error("SimCameraParams.intrinsics: the simulator casts pinhole rays; set distortion to 0");
  }
  if (!(p.min_range >= 0) || !(p.max_range > p.min_range)) {
    throw Error("SimCameraParams: 0 <= min_range < max_range (m)");
  }
  if (!p.world_from_camera.matrix().allFinite())
    throw Error("SimCameraParams.world_from_camera is not finite");
  if (!(p.placement_radius >= 0) || !(p.table_length > 0) || !(p.table_depth > 0)) {
    throw Error("SimCameraParams: placement_radius >= 0 and a positive table size (m)");
  }
  if (!(p.depth_noise_base >= 0) || !(p.depth_noise_quadratic >= 0) ||
      !(p.grazing_end > p.grazing_start)) {
    throw Error("SimCameraParams: noise >= 0 and grazing_end > grazing_start (rad)");
  }
}

}  // namespace

Pose restingPose(const MeshBvh& mesh, double x, double y, double yaw) {
  const Eigen::Vector3d lo = mesh.boundsMin().cast<double>(), hi = mesh.boundsMax().cast<double>();
  const Eigen::Vector3d centre(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, 0.0) - p.linear() * centre;
  return p;
}

SimDepthCamera::SimDepthCamera(std::shared_ptr<const MeshBvh> object, ClockPtr clock,
                               SimCameraParams params)
    : DepthCamera("sim_camera", std::move(clock)), object_(std::move(object)), params_(params) {
  checkParams(params_);
  if (!object_) throw Error("SimDepthCamera: no object mesh given");
  if (params_.world_from_object) {
    world_from_object_ = *params_.world_from_object;
  } else {
    std::mt19937_64 rng(params_.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double r = params_.placement_radius * std::sqrt(unit(rng));
    const double phi = 2 * M_PI * unit(rng);
    const double yaw = params_.random_yaw ? 2 * M_PI * unit(rng) : 0.0;
    world_from_object_ = restingPose(*object_, r * std::cos(phi), r * std::sin(phi), yaw);
  }
}

Status SimDepthCamera::capture(Capture& out) {
  if (Status s = requireActive("capture"); !s) return s;
  const auto& k = params_.intrinsics;
  const auto& p = params_;
  const Pose& wc = p.world_from_camera;
  const Pose object_from_world = world_from_object_.inverse();
  const Eigen::Matrix3f r_wc = wc.linear().cast<float>();
  const Eigen::Vector3f eye_w = wc.translation().cast<float>();
  const Eigen::Matrix3f r_ow = object_from_world.linear().cast<float>();
  const Eigen::Vector3f eye_o = (object_from_world * wc.translation()).cast<float>();
  const std::uint64_t frame_seed = splitmix(p.seed ^ splitmix(++captures_));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double cos_start = std::cos(p.grazing_start), cos_end = std::cos(p.grazing_end);

  auto cloud = std::make_shared<Cloud>(k.width, k.height);
  cloud->is_dense = false;
#pragma omp parallel for schedule(static)
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      PointT& pt = (*cloud)(u, v);
      pt.x = pt.y = pt.z = nan;
      pt.normal_x = pt.normal_y = pt.normal_z = nan;
      pt.curvature = 0;
      pt.r = pt.g = pt.b = 0;
      const Eigen::Vector3f ray_c(static_cast<float>((u - k.cx) / k.fx),
                                  static_cast<float>((v - k.cy) / k.fy), 1.0f);
      const float ray_len = ray_c.norm();
      const Eigen::Vector3f d_c = ray_c / ray_len;
      const Eigen::Vector3f d_w = r_wc * d_c;
      float best = static_cast<float>(p.max_range);
      bool hit_any = false;
      float cos_inc = 1.0f;
      Eigen::Vector3f colour = p.table_color;
      // Table: the z = 0 plane, within its rectangle.
      if (d_w.z() < 0 && eye_w.z() > 0) {
        const float t = -eye_w.z() / d_w.z();
        const Eigen::Vector3f q = eye_w + t * d_w;
        if (t < best && std::abs(q.x()) <= 0.5 * p.table_length &&
            std::abs(q.y()) <= 0.5 * p.table_depth) {
          best = t;
          hit_any = true;
          cos_inc = -d_w.z();
        }
      }
      MeshBvh::Hit hit;
      const Eigen::Vector3f d_o = r_ow * d_w;
      if (object_->intersect(eye_o, d_o, 1e-4f, best, hit)) {
        best = hit.t;
        hit_any = true;
        cos_inc = std::abs(object_->normal(hit).dot(d_o));
        colour = object_->color(hit, p.object_color);
      }
      if (!hit_any || best < p.min_range) continue;
      std::uint64_t rng = splitmix(frame_seed ^ (static_cast<std::uint64_t>(v) * k.width + u));
      if (cos_inc < cos_end) continue;
      if (cos_inc < cos_start) {
        const double inc = std::acos(std::clamp<double>(cos_inc, -1.0, 1.0));
        if (uniform(rng) < (inc - p.grazing_start) / (p.grazing_end - p.grazing_start)) continue;
      }
      const double z = best / ray_len;  // depth along the optical axis
      const double sigma = p.depth_noise_base + p.depth_noise_quadratic * z * z;
      const double g = std::sqrt(-2.0 * std::log(uniform(rng))) * std::cos(2 * M_PI * uniform(rng));
      const float zn = static_cast<float>(z + sigma * g);
      pt.x = ray_c.x() * zn;
      pt.y = ray_c.y() * zn;
      pt.z = zn;
      pt.r = static_cast<std::uint8_t>(std::clamp(colour.x(), 0.0f, 255.0f));
      pt.g = static_cast<std::uint8_t>(std::clamp(colour.y(), 0.0f, 255.0f));
      pt.b = static_cast<std::uint8_t>(std::clamp(colour.z(), 0.0f, 255.0f));
    }
  }
  out.cloud = cloud;
  out.base_from_camera = wc;
  out.stamp = clock()->now();
  out.source = "sim";
  return {};
}

}  // namespace palpate::hw

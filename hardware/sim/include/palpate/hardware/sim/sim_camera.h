#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "palpate/hardware/camera.h"
#include "palpate/hardware/sim/mesh_bvh.h"

namespace palpate::hw {

struct SimCameraParams {
  // The Kinova vision module's depth stream (docs/method.md "Wrist camera"), to two decimals as
  // the simulated studies were calibrated with; no distortion (the simulator casts pinhole rays).
  CameraIntrinsics intrinsics{480, 270, 360.01, 360.01, 243.87, 137.92, {}};
  double min_range = 0.18;  // m, nearer returns are missing, >= 0
  double max_range = 3.0;   // m, > min_range
  // Camera in the world (table) frame: 0.35 m in front of and 0.40 m above the table origin,
  // looking at the object (about 0.5 m away, 45 degrees down), as a wrist camera over a table.
  Pose world_from_camera = lookAt(Eigen::Vector3d(0.0, -0.35, 0.40), Eigen::Vector3d(0, 0, 0.04));
  // The object rests on the table (z = 0) with its bounding-box centre at a seeded random point
  // within `placement_radius` of the origin and a seeded random yaw; or at a fixed pose.
  std::optional<Pose> world_from_object;
  double placement_radius = 0.05;  // m, >= 0
  bool random_yaw = true;
  std::uint64_t seed = 1;     // placement and noise (per pixel, per capture)
  double table_length = 1.2;  // m along x, centred on the origin, > 0
  double table_depth = 0.8;   // m along y, > 0
  Eigen::Vector3f table_color{150.0f, 120.0f, 90.0f};  // RGB 0-255
  Eigen::Vector3f object_color{200.0f, 60.0f, 40.0f};  // when the mesh has no colours
  // Depth noise sigma = base + quadratic * z^2 (m), as stereo depth error grows with range^2.
  double depth_noise_base = 0.0005;
  double depth_noise_quadratic = 0.004;
  // Returns fade out at grazing incidence: kept below start, dropped above end (rad), linearly
  // more often in between.
  double grazing_start = 70.0 * M_PI / 180.0;
  double grazing_end = 85.0 * M_PI / 180.0;
};

// The simulated wrist camera: ray-casts an organized depth + colour view of one mesh on a table.
// Colour is registered to the depth grid (the real colour stream is 1280 x 720; registration is
// the driver's job). Deterministic for a seed, for any number of OpenMP threads.
class SimDepthCamera final : public DepthCamera {
 public:
  SimDepthCamera(std::shared_ptr<const MeshBvh> object, ClockPtr clock,
                 SimCameraParams params = {});
  Status capture(Capture& out) override;
  const Pose& worldFromObject() const { return world_from_object_; }
  const SimCameraParams& params() const { return params_; }

 private:
  std::shared_ptr<const MeshBvh> object_;
  SimCameraParams params_;
  Pose world_from_object_;
  std::uint64_t captures_ = 0;
};

// The pose that rests `mesh` upright on the table (its lowest point at z = 0) with its
// bounding-box centre at (x, y) and turned by `yaw` about z.
Pose restingPose(const MeshBvh& mesh, double x, double y, double yaw);

}  // namespace palpate::hw

#pragma once

#include <optional>
#include <string>
#include <vector>

#include "palpate/core/camera_file.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/types.h"
#include "palpate/hardware/device.h"

namespace palpate::hw {

// One RGB-D capture: an organized cloud in the camera's optical frame (x right, y down, z
// forward; NaN where there is no return), plus the camera pose when it is known. It is what
// palpate::prepareScene takes: ScenePrep::base_from_camera = base_from_camera.
struct Capture {
  CloudPtr cloud;
  std::optional<Pose> base_from_camera;
  TimePoint stamp{};
  std::string source;  // file name, or "sim"
};

class DepthCamera : public Device {
 public:
  using Device::Device;
  virtual Status capture(Capture& out) = 0;
};

// Replays recorded captures (PCD/PLY, organized or not) in order; past the last one, capture()
// returns kInvalidCommand. The camera pose, when given, is attached to every capture.
class FileCamera final : public DepthCamera {
 public:
  FileCamera(std::vector<std::string> paths, ClockPtr clock,
             std::optional<Pose> base_from_camera = std::nullopt, LoadOptions load = {});
  Status capture(Capture& out) override;
  std::size_t remaining() const { return paths_.size() - next_; }

 protected:
  Status onConfigure() override;
  Status onCleanup() override {
    next_ = 0;
    return {};
  }

 private:
  std::vector<std::string> paths_;
  std::optional<Pose> base_from_camera_;
  LoadOptions load_;
  std::size_t next_ = 0;
};

// A look-at pose in the optical convention (z towards `target`, y down as close to -up as
// possible). Throws palpate::Error when eye == target or the view is parallel to `up`.
Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
            const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace palpate::hw

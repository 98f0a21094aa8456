#pragma once

// A study file's `camera:` section (docs/camera.md "In a study file"): the Kinova wrist camera a
// study captures from (the `kinova` perception of the external backend), its calibration and its
// pose in the robot base. Validated when the study file is loaded.
//
// camera:
//   host: rtsp://192.168.1.10        # or color_url and depth_url
//   calibration: camera.json         # a camera file (camera_file.h); relative to the study file
//   depth: {width, height, fx, fy, cx, cy, distortion, min_range_m, max_range_m}   # overrides
//   color: {width, height, fx, fy, cx, cy, distortion}                             # overrides
//   depth_in_color_m: [x, y, z]
//   base_from_camera: [16 numbers] or FILE       # or arm_pose and wrist_extrinsics (each
//   arm_pose: ..., wrist_extrinsics: ...         # 16 numbers or a file): base_from_camera =
//                                                # arm_pose x wrist_extrinsics
//   frames: 1, timeout_s: 5, sync_tolerance_s: 0.1, latency_ms: 30, transport: auto

#include <string>

#include <nlohmann/json.hpp>

#include "palpate/hardware/kinova_camera.h"

namespace palpate::study {

// The camera's params from the section (as JSON) of the study file `study_path` (relative paths
// are relative to its folder). Defaults: Kinova's calibration, the camera file's calibration
// over them, the inline depth/color/depth_in_color_m over that. Throws palpate::Error
// "field 'camera.KEY': problem; remedy" for an unknown key (listing the known ones), a missing
// host, a bad value or file.
hw::KinovaCameraParams cameraSettings(const nlohmann::json& section, const std::string& study_path);

}  // namespace palpate::study

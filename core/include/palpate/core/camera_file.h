#pragma once

// The camera model and the camera file ("palpate camera 1", camera.json; docs/camera.md "The
// camera file"): the pinhole intrinsics of an RGB-D module's depth and colour streams, where the
// depth frame lies in the colour frame, and what one capture recorded (URLs, frames averaged,
// stamps, the camera pose). `palpate capture` writes it, `palpate capture --calibration` and a
// study file's camera section read it; hardware's cameras convert to and from these structs.

#include <array>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "palpate/core/types.h"

namespace palpate {

// Pinhole intrinsics of one image stream (depth or colour).
struct CameraIntrinsics {
  int width = 0, height = 0;  // px, > 0
  double fx = 0, fy = 0;      // focal lengths (px), > 0
  double cx = 0, cy = 0;      // principal point (px), finite
  // Brown-Conrady coefficients k1, k2, p1, p2, k3 on normalized image coordinates (x/z, y/z);
  // all zero = no distortion (the Kinova module's streams are rectified).
  std::array<double, 5> distortion{};

  bool hasDistortion() const;
  // The pixel (u, v) a point of the stream's optical frame (z > 0, metres) projects to.
  Eigen::Vector2d project(const Eigen::Vector3d& point) const;
  // The ray (x/z, y/z) through pixel (u, v), distortion removed (fixed-point iteration).
  Eigen::Vector2d ray(double u, double v) const;
};

// Throws palpate::Error "WHAT.FIELD = VALUE ...; remedy" when a size, focal length, principal
// point or distortion coefficient is out of range.
void validateIntrinsics(const CameraIntrinsics& k, const std::string& what);

// Kinova's default calibration of the Gen3 vision module (docs/camera.md).
CameraIntrinsics kinovaDepthIntrinsics();  // 480 x 270, fx = fy = 360.013, cx 243.872, cy 137.922
CameraIntrinsics kinovaColorIntrinsics();  // 1280 x 720, fx 1297.673, fy 1298.631, cx 620.914,
                                           // cy 238.280, no distortion

// An RGB-D module's calibration. Defaults: Kinova's.
struct CameraCalibration {
  CameraIntrinsics depth = kinovaDepthIntrinsics();
  CameraIntrinsics color = kinovaColorIntrinsics();
  // Where the depth frame's origin lies in the colour frame (m); no rotation between them:
  // p_colour = p_depth + depth_in_color.
  Eigen::Vector3d depth_in_color{-0.0195, -0.005, 0.0};
  double min_range = 0.18;  // m, nearer depth returns are missing, >= 0
  double max_range = 3.0;   // m, farther ones too, > min_range
};
// Throws palpate::Error naming `what` and the field.
void validateCalibration(const CameraCalibration& c, const std::string& what);

// One camera file. Only the calibration is needed to read one back (as an override); the rest
// describes the capture it came with.
struct CameraFile {
  CameraCalibration calibration;
  std::string color_url, depth_url;      // the streams, "" when unknown
  int frames = 1;                        // depth frames averaged, >= 1
  std::optional<Pose> base_from_camera;  // the depth sensor in the robot base, when given
  std::optional<double> depth_stamp_s;   // steady clock (s) of the (last) depth frame
  std::optional<double> color_stamp_s;   // ... and of the colour frame
  std::size_t points = 0, finite_points = 0;
  std::string software;  // "palpate VERSION" of the writer
};

// The JSON of a camera file (format, software, depth, color, depth_in_color_m, color_url,
// depth_url, frames, frame, base_from_camera or null, stamps, points, finite_points).
nlohmann::json cameraFileJson(const CameraFile& file);
// Writes it atomically (a temporary file renamed). Throws palpate::Error.
void writeCameraFile(const std::string& path, const CameraFile& file);

// Reads a camera file. Every key is optional (an absent one keeps Kinova's default or is
// unknown); an unknown key, a wrong format, a missing or non-numeric intrinsics field, a
// non-rigid base_from_camera throw palpate::Error "camera file 'PATH': field 'F': problem;
// remedy".
CameraFile readCameraFile(const std::string& path);
// The same on parsed JSON; `what` names it in messages ("camera file 'x.json'").
CameraFile cameraFileFromJson(const nlohmann::json& j, const std::string& what);

// One stream's intrinsics from {width, height, fx, fy, cx, cy[, distortion]} (all six required;
// distortion: 5 numbers or "none"), the object at `field` ("depth") of `what` ("camera file
// 'x.json'"); `extra` keys are allowed besides (e.g. min_range_m) and left to the caller. Throws
// palpate::Error "WHAT: field 'FIELD.KEY': problem; remedy".
CameraIntrinsics cameraIntrinsicsFromJson(const nlohmann::json& j, const std::string& what,
                                          const std::string& field,
                                          std::initializer_list<const char*> extra = {});
nlohmann::json cameraIntrinsicsJson(const CameraIntrinsics& k);

}  // namespace palpate

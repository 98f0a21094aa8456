#pragma once

#include <string>

#include "palpate/core/types.h"

namespace palpate {

// Grasp pool files (docs/method.md "Command-line outputs"). Coordinates in the base frame, metres.
//
// JSON: {"grasps": [{"id", "position" [x,y,z], "quaternion_wxyz" [w,x,y,z], "approach" [3],
//   "closing" [3], "axis" [3], "width", "score", "antipodal", "reachable", plus
//   "approach_angle_rad", "config_distance_rad", "source"}], "stats": {"sampled", "feasible",
//   "kept", "time_ms"}}.
// CSV: one row per grasp, header
//   id,position_x,position_y,position_z,quaternion_w,quaternion_x,quaternion_y,quaternion_z,
//   approach_x,approach_y,approach_z,closing_x,closing_y,closing_z,axis_x,axis_y,axis_z,width,
//   score,antipodal,reachable,approach_angle_rad,config_distance_rad,source
// Numbers are written with 17 significant digits, so save -> load gives back the same doubles.
//
// Loading accepts files written by other tools with the same keys / columns: columns in any
// order, extra ones ignored; required are id, position, width and an orientation (approach +
// closing, or the quaternion). With approach and closing the frame is rebuilt from them (axis =
// approach x closing); a quaternion given as well must agree within 1e-4 rad. Missing scores
// default to 0, reachable to true, source to "imported" for files without one.
// Errors (palpate::Error) name the file and the grasp index (JSON) or line number (CSV).

void saveGraspPoolJson(const std::string& path, const GraspPool& pool);
void saveGraspPoolCsv(const std::string& path, const GraspPool& pool);
GraspPool loadGraspPoolJson(const std::string& path);
GraspPool loadGraspPoolCsv(const std::string& path);
// By extension: .json or .csv.
GraspPool loadGraspPool(const std::string& path);
void saveGraspPool(const std::string& path, const GraspPool& pool);

}  // namespace palpate

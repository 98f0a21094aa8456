#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace palpate {

// The object cloud: position (m), colour and normal. Normals are NaN until computed.
using PointT = pcl::PointXYZRGBNormal;
using Cloud = pcl::PointCloud<PointT>;
using CloudPtr = Cloud::Ptr;
using CloudConstPtr = Cloud::ConstPtr;

// Rigid transforms. `a_from_b` maps coordinates in frame b to frame a.
using Pose = Eigen::Isometry3d;

// Where a grasp came from.
enum class GraspSource { kPool, kTactile, kHuman, kAlgorithm, kImported };
const char* toString(GraspSource source);
GraspSource graspSourceFromString(const std::string& text);  // throws palpate::Error

// Scores of a pool grasp; lower cost is better, antipodal quality in [0, 1].
struct GraspScores {
  double score = 0.0;          // ranking cost (dimensionless, lower is better)
  double antipodal = 0.0;      // fraction of contact normals inside the friction cones, [0, 1]
  double approach_angle = 0.0; // angle between approach and straight down (rad)
  double config_distance = 0.0;// joint-space distance from the arm's home (rad); 0 without IK
  double pad_coverage = 0.0;   // fraction of the pad area facing object points, [0, 1]
                               // (core/pad_footprint.h; 0 when unknown)
};

// A parallel-jaw grasp (docs/method.md "Grasp frame"): origin midway between the two pad centres,
// x = approach (towards the object), y = closing direction (finger to finger), z = hand axis.
struct Grasp {
  int id = -1;
  Pose frame = Pose::Identity();  // base_from_grasp
  double width = 0.0;             // opening width between the pads (m)
  GraspSource source = GraspSource::kPool;
  GraspScores scores;
  bool reachable = true;          // by the arm (true when no kinematics was given)

  Eigen::Vector3d position() const { return frame.translation(); }
  Eigen::Vector3d approach() const { return frame.linear().col(0); }
  Eigen::Vector3d closing() const { return frame.linear().col(1); }
  Eigen::Vector3d axis() const { return frame.linear().col(2); }
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(frame.linear()); }
};

// Builds a grasp frame from an approach and a closing direction (orthonormalized; the hand axis
// is approach x closing). Throws palpate::Error for non-finite or parallel input.
Pose graspFrame(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                const Eigen::Vector3d& closing);

struct GraspPoolStats {
  std::size_t sampled = 0;   // surface samples x orientations tried
  std::size_t feasible = 0;  // passing collision, width and table checks
  std::size_t kept = 0;      // after duplicate removal and the cut
  double time_ms = 0.0;
};

struct GraspPool {
  std::vector<Grasp> grasps;
  GraspPoolStats stats;
};

// A tactile grasp pose (paper III-C): one per small smooth region and per supervoxel.
enum class TactileOrigin { kRegion, kSupervoxel };
const char* toString(TactileOrigin origin);

struct TactilePose {
  int id = -1;
  Pose frame = Pose::Identity();  // same convention as Grasp::frame
  TactileOrigin origin = TactileOrigin::kSupervoxel;
  int source_label = -1;          // region or supervoxel label it came from
  double radius = 0.01;           // match radius for selection (m), clamped to [0.01, 0.05]
};

// A triangle mesh in metres (object models for sampling and the simulator).
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;      // per vertex; empty when the file has none
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colors;  // per vertex; empty when none
  std::vector<Eigen::Vector3i> triangles;
};

}  // namespace palpate

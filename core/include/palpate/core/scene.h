#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate {

// Parameters of scene preparation (paper III-A, docs/method.md "Preprocessing").
struct ScenePrep {
  // Known pose of the camera in the robot base frame. Without one, the scene is levelled by the
  // table plane: Z = plane normal towards the camera, origin on the plane below the scene centroid,
  // X = the camera's x axis projected on the plane.
  std::optional<Pose> base_from_camera;

  // Points farther than this from the camera (depth along its z axis, m) are ignored: tabletop
  // work happens within reach, and far depth is noisy and full of walls and floors. 0 = no limit.
  double max_depth = 1.5;

  // Table plane (RANSAC).
  double plane_distance = 0.01;       // inlier distance to the plane (m), > 0
  int plane_iterations = 1000;        // RANSAC iterations, > 0
  double plane_voxel = 0.01;          // RANSAC runs on a copy voxelized at this size (m); 0 = off
  // Without a camera pose the table is the plane with the most inliers. When the camera's rough up
  // direction is known (camera frame; e.g. -y for a level RGB-D camera), the table normal must lie
  // within max_plane_tilt of it, which rejects walls. A top-down wrist camera has no such hint.
  std::optional<Eigen::Vector3d> camera_up;
  double max_plane_tilt = 1.2;        // rad (~69 deg); with camera_up or a camera pose
  double min_height = 0.01;           // points lower than this above the table are table (m)
  double max_height = 0.5;            // ignore points higher above the table (m)
  bool crop_to_table = true;          // keep only points above the table's convex hull

  // Statistical outlier removal (k = 20, 2 sigma).
  int sor_k = 20;
  double sor_stddev = 2.0;

  // Euclidean clustering.
  double cluster_tolerance = 0.01;    // m
  int min_cluster_points = 200;
  int max_cluster_points = 1000000;
  // An object rests on the table: a cluster whose lowest point is higher than this above the
  // table is floating noise (stereo speckle, a reflection) and is dropped. < 0 disables the test.
  double max_base_height = 0.05;      // m

  // How clusters become objects (docs/method.md "Preprocessing"). kConvexity: each cluster that
  // rests on the table is cut into locally convex segments (LCCP over supervoxels, Stein et al.
  // 2014, PCL's LCCPSegmentation), so objects in contact come apart. A segment that is a fragment
  // (fewer than min_cluster_points points or convexity_min_supervoxels supervoxels) or the inside
  // of a container (concave as the camera sees it) joins the neighbouring segment it shares the
  // longest boundary with. kEuclidean: one object per cluster.
  enum class Segmentation { kEuclidean, kConvexity };
  Segmentation segmentation = Segmentation::kConvexity;
  double convexity_voxel = 0.0075;      // supervoxel voxel size (m), > 0
  double convexity_seed = 0.03;         // supervoxel seed spacing (m), >= convexity_voxel
  double convexity_tolerance_deg = 10;  // concave edges bent by less are kept (deg), [0, 90)
  bool convexity_sanity_check = true;   // LCCP's sanity criterion (cuts singular connections)
  int convexity_min_supervoxels = 3;    // >= 1
  // Mean curvature (1/m) above which a segment concave towards the camera is a container's
  // inside: 2 is a cylinder of 25 cm radius, a cup's inner wall is about 10. >= 0.
  double convexity_inside_curvature = 2.0;

  // Object of interest: by index (sorted by size, 0 = largest), or nearest to a point (base frame).
  std::optional<int> object_index;
  std::optional<Eigen::Vector3d> seed_point;
};

struct SceneObject {
  int index = 0;                       // rank by size, 0 = largest
  std::vector<int> indices;            // into the input cloud
  CloudPtr cloud;                      // base frame
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // base frame (m)
  Eigen::Vector3d min = Eigen::Vector3d::Zero();       // axis-aligned box, base frame (m)
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent() const { return max - min; }
};

struct Scene {
  CloudPtr levelled;                    // every input point in the base frame (NaNs kept)
  Pose base_from_camera = Pose::Identity();
  Eigen::Vector4d table_plane = Eigen::Vector4d(0, 0, 1, 0);  // a x + b y + c z + d = 0, base frame
  std::size_t table_inliers = 0;
  std::size_t finite_points = 0;
  std::size_t above_table = 0;          // after the height and hull crop
  std::size_t after_outliers = 0;       // after statistical outlier removal
  std::size_t floating_clusters = 0;    // clusters dropped for not resting on the table
  std::size_t clusters = 0;             // clusters resting on the table (before the convexity cut)
  std::vector<SceneObject> objects;     // largest first
  int object_of_interest = -1;          // index into objects; -1 when there is none
  struct Timings {
    double plane_ms = 0, crop_ms = 0, outliers_ms = 0, clustering_ms = 0;
    double convexity_ms = 0;  // supervoxels, LCCP and fragment merging (kConvexity only)
  } timings;
};

// Levels the scene, removes the table and outliers, clusters the objects and picks the object of
// interest. Throws palpate::Error on an empty or all-NaN cloud, no table plane (without a camera
// pose), or an object index out of range.
Scene prepareScene(const Cloud& camera_cloud, const ScenePrep& params = {});

// Reads a 4x4 row-major matrix (16 numbers, whitespace or commas, '#' comments) from a text file,
// or a JSON file with a 16-number array. Throws palpate::Error when it is not a rigid transform.
Pose loadPose(const std::string& path);
// A pose from a position (m) and roll, pitch, yaw (rad) about the fixed X, Y, Z axes, applied in
// that order (R = Rz(yaw) Ry(pitch) Rx(roll)), as URDF and ROS write them.
Pose poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
// Checks that a pose is finite and its rotation orthonormal; `what` names it in the error.
void validatePose(const Pose& pose, const std::string& what);

}  // namespace palpate

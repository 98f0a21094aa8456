// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "palpate/core/scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include <pcl/ModelCoefficients.h>
#include <pcl/common/centroid.h>
#include <pcl/common/point_tests.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/surface/convex_hull.h>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "convexity_segmentation.h"
#include "palpate/core/error.h"
#include "scene_filters.h"

namespace palpate {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A convex segment rests on the table when its lowest point is at most this much above the table
// band (min_height): depth noise, outlier removal and the supervoxel grid thin an object's foot.
constexpr double kSupportMargin = 0.01;  // m

void checkParams(const ScenePrep& p) {
  auto bad = [](const std::string& field, double value, const std::string& rule) {
    std::ostringstream os;
    os << "ScenePrep." << field << " = " << value << " is invalid: " << rule;
    throw Error(os.str());
  };
  if (!(p.plane_distance > 0)) bad("plane_distance", p.plane_distance, "must be > 0 m");
  if (p.plane_iterations <= 0) bad("plane_iterations", p.plane_iterations, "must be > 0");
  if (!(p.max_depth >= 0)) bad("max_depth", p.max_depth, "must be >= 0 m (0 = no limit)");
  if (!(p.plane_voxel >= 0)) bad("plane_voxel", p.plane_voxel, "must be >= 0 m");
  if (!(p.max_height > p.min_height)) bad("max_height", p.max_height, "must exceed min_height");
  if (p.sor_k < 0) bad("sor_k", p.sor_k, "must be >= 0 (0 disables outlier removal)");
  if (!(p.cluster_tolerance > 0)) bad("cluster_tolerance", p.cluster_tolerance, "must be > 0 m");
  if (p.min_cluster_points < 1) bad("min_cluster_points", p.min_cluster_points, "must be >= 1");
  if (p.camera_up && !(p.camera_up->norm() > 0)) bad("camera_up", 0, "must be non-zero");
  if (!(p.convexity_voxel > 0)) bad("convexity_voxel", p.convexity_voxel, "must be > 0 m");
  if (!(p.convexity_seed >= p.convexity_voxel)) {
    bad("convexity_seed", p.convexity_seed, "must be >= convexity_voxel (m)");
  }
  if (!(p.convexity_tolerance_deg >= 0 && p.convexity_tolerance_deg < 90)) {
    bad("convexity_tolerance_deg", p.convexity_tolerance_deg, "must be in [0, 90) deg");
  }
  if (p.convexity_min_supervoxels < 1) {
    bad("convexity_min_supervoxels", p.convexity_min_supervoxels, "must be >= 1");
  }
  if (!(p.convexity_inside_curvature >= 0)) {
    bad("convexity_inside_curvature", p.convexity_inside_curvature, "must be >= 0 (1/m)");
  }
}

struct PlaneFit {
  Eigen::Vector4d coefficients;  // unit normal
  pcl::PointCloud<pcl::PointXYZ>::Ptr inliers_sparse;
};

// RANSAC for a plane (perpendicular to `up` within max_plane_tilt when given), the coefficients
// refined on its inliers and the inliers selected again with them: what pcl::SACSegmentation
// does for SACMODEL_(PERPENDICULAR_)PLANE with SAC_RANSAC and optimized coefficients, step for
// step and with its fixed seed, without instantiating every other model it knows
// (docs/architecture.md "Build time"). Empty `inliers` and `coeffs` when no model was found.
void ransacPlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const ScenePrep& p,
                 const std::optional<Eigen::Vector3d>& up, pcl::PointIndices& inliers,
                 pcl::ModelCoefficients& coeffs) {
  pcl::Indices all(cloud->size());
  std::iota(all.begin(), all.end(), 0);
  pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr model;
  if (up) {
    auto perpendicular =
        std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(
            cloud, all, /*random=*/false);
    perpendicular->setAxis(up->normalized().cast<float>());
    perpendicular->setEpsAngle(p.max_plane_tilt);
    model = perpendicular;
  } else {
    model = std::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(cloud, all, false);
  }
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, p.plane_distance);
  if (p.plane_iterations != -1) ransac.setMaxIterations(p.plane_iterations);
  inliers.indices.clear();
  coeffs.values.clear();
  if (!ransac.computeModel(0)) return;
  ransac.getInliers(inliers.indices);
  Eigen::VectorXf coarse(model->getModelSize()), refined(model->getModelSize());
  ransac.getModelCoefficients(coarse);
  model->optimizeModelCoefficients(inliers.indices, coarse, refined);
  coeffs.values.assign(refined.data(), refined.data() + refined.size());
  model->selectWithinDistance(refined, p.plane_distance, inliers.indices);
}

// RANSAC for a plane whose normal is within max_tilt of `up`, on a voxelized copy, refined by a
// least-squares fit on all inliers of the full cloud.
PlaneFit fitTablePlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& xyz, const ScenePrep& p,
                       const std::optional<Eigen::Vector3d>& up) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr sparse(new pcl::PointCloud<pcl::PointXYZ>);
  if (p.plane_voxel > 0) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(xyz);
    const float leaf = static_cast<float>(p.plane_voxel);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.filter(*sparse);
  } else {
    *sparse = *xyz;
  }
  if (sparse->size() < 3) throw Error("scene: fewer than 3 distinct points; no table plane");
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  ransacPlane(sparse, p, up, inliers, coeffs);
  if (inliers.indices.size() < 3 || coeffs.values.size() != 4) {
    throw Error(std::string("scene: no table plane found") +
                (up ? " within " + std::to_string(p.max_plane_tilt * 180.0 / M_PI) +
                          " deg of the up direction"
                    : "") +
                "; check that the table is in view, or give the camera pose (--camera-pose)");
  }
  Eigen::Vector4d c(coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
  c /= c.head<3>().norm();
  // Least-squares refinement on the full-resolution inliers.
  Eigen::Matrix3d cov;
  Eigen::Vector4d centroid;
  pcl::PointCloud<pcl::PointXYZ> full_inliers;
  for (const auto& q : xyz->points) {
    if (std::abs(c.head<3>().dot(q.getVector3fMap().cast<double>()) + c[3]) < p.plane_distance) {
      full_inliers.push_back(q);
    }
  }
  if (full_inliers.size() >= 3 &&
      pcl::computeMeanAndCovarianceMatrix(full_inliers, cov, centroid) >= 3) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d n = eig.eigenvectors().col(0);
    if (n.dot(c.head<3>()) < 0) n = -n;
    c.head<3>() = n;
    c[3] = -n.dot(centroid.head<3>());
  }
  PlaneFit fit{c, pcl::PointCloud<pcl::PointXYZ>::Ptr(new pcl::PointCloud<pcl::PointXYZ>)};
  for (int i : inliers.indices) fit.inliers_sparse->push_back((*sparse)[i]);
  return fit;
}

Pose levelFromPlane(const Eigen::Vector4d& plane_cam, const Eigen::Vector3d& origin_cam) {
  Eigen::Vector3d z = plane_cam.head<3>();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z;
  if (x.norm() < 1e-3) x = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(z) * z;
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose camera_from_base = Pose::Identity();
  camera_from_base.linear().col(0) = x;
  camera_from_base.linear().col(1) = y;
  camera_from_base.linear().col(2) = z;
  camera_from_base.translation() =
      origin_cam - (z.dot(origin_cam) + plane_cam[3]) * z;  // projection onto the plane
  return camera_from_base.inverse();
}

}  // namespace

Pose poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  if (!xyz.allFinite() || !rpy.allFinite())
    throw Error("pose: x, y, z, roll, pitch, yaw must be finite");
  Pose pose = Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = xyz;
  return pose;
}

namespace {

// The indices of the finite points within max_depth; throws palpate::Error when none is. Sets
// scene.finite_points.
std::vector<int> finiteWithinDepth(const Cloud& camera_cloud, const ScenePrep& params,
                                   Scene& scene) {
  std::vector<int> finite;
  finite.reserve(camera_cloud.size());
  for (std::size_t i = 0; i < camera_cloud.size(); ++i) {
    if (pcl::isFinite(camera_cloud[i])) finite.push_back(static_cast<int>(i));
  }
  scene.finite_points = finite.size();
  if (params.max_depth > 0) {
    finite.erase(std::remove_if(finite.begin(), finite.end(),
                                [&](int i) { return camera_cloud[i].z > params.max_depth; }),
                 finite.end());
    if (finite.empty() && scene.finite_points > 0) {
      throw Error(
          "scene: every point is farther than max_depth = " + std::to_string(params.max_depth) +
          " m from the camera; raise it (--max-depth) or check the units");
    }
  }
  if (camera_cloud.empty()) throw Error("scene: the cloud is empty; capture or load a scene first");
  if (finite.empty()) {
    throw Error("scene: none of the " + std::to_string(camera_cloud.size()) +
                " points is finite (an empty capture?)");
  }
  return finite;
}

// The table plane in the work frame (the points `xyz`), its normal towards the camera (the camera
// sits above the table).
PlaneFit tablePlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& xyz, const ScenePrep& params,
                    const Pose& work_from_camera) {
  const std::optional<Eigen::Vector3d> up =
      params.base_from_camera ? std::optional<Eigen::Vector3d>(Eigen::Vector3d::UnitZ())
                              : params.camera_up;
  PlaneFit plane = fitTablePlane(xyz, params, up);
  const Eigen::Vector3d camera_in_work = work_from_camera.translation();
  if (plane.coefficients.head<3>().dot(camera_in_work) + plane.coefficients[3] < 0) {
    plane.coefficients = -plane.coefficients;
  }
  return plane;
}

double heightOver(const PlaneFit& plane, const pcl::PointXYZ& q) {
  return plane.coefficients.head<3>().dot(q.getVector3fMap().cast<double>()) +
         plane.coefficients[3];
}

// Crop: the points (indices into xyz) above the table within the height limits and, with
// crop_to_table, above the table's convex hull. Counts scene.table_inliers.
std::vector<int> cropAboveTable(const pcl::PointCloud<pcl::PointXYZ>::Ptr& xyz,
                                const PlaneFit& plane, const ScenePrep& params,
                                const Eigen::Vector3d& camera_in_work, Scene& scene) {
  std::vector<int> above;
  for (std::size_t k = 0; k < xyz->size(); ++k) {
    const double h = heightOver(plane, (*xyz)[k]);
    if (h > params.min_height && h < params.max_height) above.push_back(static_cast<int>(k));
    if (std::abs(h) < params.plane_distance) ++scene.table_inliers;
  }
  if (!params.crop_to_table || plane.inliers_sparse->size() < 3 || above.empty()) return above;
  pcl::PointCloud<pcl::PointXYZ>::Ptr projected(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& q : plane.inliers_sparse->points) {
    pcl::PointXYZ r;
    r.getVector3fMap() = q.getVector3fMap() - static_cast<float>(heightOver(plane, q)) *
                                                  plane.coefficients.head<3>().cast<float>();
    projected->push_back(r);
  }
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setInputCloud(projected);
  hull.setDimension(2);
  pcl::PointCloud<pcl::PointXYZ>::Ptr hull_points(new pcl::PointCloud<pcl::PointXYZ>);
  hull.reconstruct(*hull_points);
  if (hull_points->size() < 3) return above;
  pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
  prism.setInputCloud(xyz);
  pcl::IndicesPtr candidates(new std::vector<int>(above.begin(), above.end()));
  prism.setIndices(candidates);
  prism.setInputPlanarHull(hull_points);
  prism.setHeightLimits(params.min_height, params.max_height);
  prism.setViewPoint(camera_in_work.x(), camera_in_work.y(), camera_in_work.z());
  pcl::PointIndices inside;
  prism.segment(inside);
  above.assign(inside.indices.begin(), inside.indices.end());
  std::sort(above.begin(), above.end());
  return above;
}

// The base frame (the given camera pose, or one levelled on the table with its origin under the
// cropped points) and the table plane in it.
void baseFrame(const pcl::PointCloud<pcl::PointXYZ>& xyz, const PlaneFit& plane,
               const std::vector<int>& above, const ScenePrep& params, Scene& scene) {
  if (params.base_from_camera) {
    scene.base_from_camera = *params.base_from_camera;
    scene.table_plane = plane.coefficients;
    return;
  }
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (!above.empty()) {
    for (int k : above) origin += xyz[k].getVector3fMap().cast<double>();
    origin /= static_cast<double>(above.size());
  } else {
    for (const auto& q : plane.inliers_sparse->points) origin += q.getVector3fMap().cast<double>();
    origin /= static_cast<double>(plane.inliers_sparse->size());
  }
  scene.base_from_camera = levelFromPlane(plane.coefficients, origin);
  scene.table_plane = Eigen::Vector4d(0, 0, 1, 0);
}

// Euclidean clusters of the kept candidates that rest on the table. The test runs before the
// convexity cut: an object seen behind another one has its foot hidden, and its segment starts
// high above the table. Counts scene.floating_clusters and scene.clusters.
std::vector<std::vector<int>> restingClusters(const CloudPtr& candidates,
                                              const std::vector<int>& kept, const ScenePrep& params,
                                              Scene& scene) {
  auto clusters = detail::euclideanClusters(candidates, kept, params.cluster_tolerance,
                                            params.min_cluster_points, params.max_cluster_points);
  const Eigen::Vector4d table = scene.table_plane;
  const auto floating = [&](const std::vector<int>& cluster) {
    if (params.max_base_height < 0) return false;
    double lowest = std::numeric_limits<double>::max();
    for (int k : cluster) {
      const Eigen::Vector3d v = (*candidates)[k].getVector3fMap().cast<double>();
      lowest = std::min(lowest, table.head<3>().dot(v) + table[3]);
    }
    return lowest > params.max_base_height;
  };
  const std::size_t found = clusters.size();
  clusters.erase(std::remove_if(clusters.begin(), clusters.end(), floating), clusters.end());
  scene.floating_clusters = found - clusters.size();
  scene.clusters = clusters.size();
  return clusters;
}

// The convexity cut (docs/method.md "Preprocessing"): each cluster split into its convex
// segments; segments under min_cluster_points dropped; largest first.
std::vector<std::vector<int>> convexityCut(const CloudPtr& candidates,
                                           const std::vector<std::vector<int>>& clusters,
                                           const ScenePrep& params, const Scene& scene) {
  detail::ConvexityParams convexity;
  convexity.voxel = params.convexity_voxel;
  convexity.seed = params.convexity_seed;
  convexity.tolerance_deg = params.convexity_tolerance_deg;
  convexity.sanity_check = params.convexity_sanity_check;
  convexity.min_points = params.min_cluster_points;
  convexity.min_supervoxels = params.convexity_min_supervoxels;
  convexity.max_concave_curvature = params.convexity_inside_curvature;
  convexity.support_height = params.min_height + kSupportMargin;
  convexity.table = scene.table_plane;
  convexity.camera_from_points = scene.base_from_camera.inverse();
  std::vector<std::vector<int>> segments;
  for (const auto& cluster : clusters) {
    for (auto& segment : detail::convexSegments(candidates, cluster, convexity)) {
      // A small segment that had no neighbour to join is no object, as a small cluster is not.
      if (static_cast<int>(segment.size()) >= params.min_cluster_points) {
        segments.push_back(std::move(segment));
      }
    }
  }
  detail::sortBySize(segments);
  return segments;
}

// One object per cluster: its points, their indices in the camera cloud, centroid and bounds.
SceneObject sceneObject(const Cloud& candidates, const std::vector<int>& candidate_source,
                        const std::vector<int>& cluster, int index) {
  SceneObject obj;
  obj.index = index;
  obj.cloud = std::make_shared<Cloud>();
  obj.cloud->reserve(cluster.size());
  obj.min = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  obj.max = -obj.min;
  for (int k : cluster) {
    const PointT& q = candidates[k];
    obj.indices.push_back(candidate_source[k]);
    obj.cloud->push_back(q);
    const Eigen::Vector3d v = q.getVector3fMap().cast<double>();
    obj.centroid += v;
    obj.min = obj.min.cwiseMin(v);
    obj.max = obj.max.cwiseMax(v);
  }
  obj.centroid /= static_cast<double>(obj.indices.size());
  return obj;
}

// The object of interest: the one asked for by index, else the one nearest the seed point, else
// the largest. Throws palpate::Error for an index out of range or a seed that is not finite.
void chooseObjectOfInterest(const ScenePrep& params, Scene& scene) {
  if (params.object_index) {
    const int n = static_cast<int>(scene.objects.size());
    if (*params.object_index < 0 || *params.object_index >= n) {
      throw Error("scene: --object " + std::to_string(*params.object_index) +
                  " is out of range; the scene has " + std::to_string(n) +
                  " object(s), numbered 0 (largest) to " + std::to_string(n - 1));
    }
    scene.object_of_interest = *params.object_index;
  } else if (params.seed_point && !scene.objects.empty()) {
    if (!params.seed_point->allFinite()) throw Error("scene: the seed point is not finite");
    double best = std::numeric_limits<double>::max();
    for (const auto& obj : scene.objects) {
      for (const auto& q : obj.cloud->points) {
        const double d = (q.getVector3fMap().cast<double>() - *params.seed_point).squaredNorm();
        if (d < best) {
          best = d;
          scene.object_of_interest = obj.index;
        }
      }
    }
  } else if (!scene.objects.empty()) {
    scene.object_of_interest = 0;
  }
}

}  // namespace

Scene prepareScene(const Cloud& camera_cloud, const ScenePrep& params) {
  checkParams(params);
  Scene scene;
  const std::vector<int> finite = finiteWithinDepth(camera_cloud, params, scene);
  if (params.base_from_camera) validatePose(*params.base_from_camera, "camera pose");

  auto t0 = Clock::now();
  // Work frame for RANSAC: the base frame when the pose is known, else the camera frame.
  const Pose work_from_camera = params.base_from_camera.value_or(Pose::Identity());
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->reserve(finite.size());
  const Eigen::Affine3f wf = work_from_camera.cast<float>();
  for (int i : finite) {
    pcl::PointXYZ q;
    q.getVector3fMap() = wf * camera_cloud[i].getVector3fMap();
    xyz->push_back(q);
  }
  const PlaneFit plane = tablePlane(xyz, params, work_from_camera);
  scene.timings.plane_ms = msSince(t0);

  t0 = Clock::now();
  const std::vector<int> above =  // indices into xyz / finite
      cropAboveTable(xyz, plane, params, work_from_camera.translation(), scene);
  scene.above_table = above.size();
  baseFrame(*xyz, plane, above, params, scene);
  scene.levelled = std::make_shared<Cloud>();
  pcl::transformPointCloudWithNormals(camera_cloud, *scene.levelled,
                                      scene.base_from_camera.matrix().cast<float>(), true);
  scene.timings.crop_ms = msSince(t0);

  // Statistical outlier removal on the cropped points only (cheap: objects, not the room).
  t0 = Clock::now();
  CloudPtr candidates(new Cloud);
  candidates->reserve(above.size());
  std::vector<int> candidate_source;  // index into camera_cloud
  candidate_source.reserve(above.size());
  for (int k : above) {
    candidates->push_back((*scene.levelled)[finite[k]]);
    candidate_source.push_back(finite[k]);
  }
  const std::vector<int> kept =
      detail::removeStatisticalOutliers(candidates, params.sor_k, params.sor_stddev);
  scene.after_outliers = kept.size();
  scene.timings.outliers_ms = msSince(t0);

  t0 = Clock::now();
  auto clusters = restingClusters(candidates, kept, params, scene);
  scene.timings.clustering_ms = msSince(t0);
  if (params.segmentation == ScenePrep::Segmentation::kConvexity) {
    t0 = Clock::now();
    clusters = convexityCut(candidates, clusters, params, scene);
    scene.timings.convexity_ms = msSince(t0);
  }
  for (const auto& cluster : clusters) {
    scene.objects.push_back(sceneObject(*candidates, candidate_source, cluster,
                                        static_cast<int>(scene.objects.size())));
  }
  chooseObjectOfInterest(params, scene);
  return scene;
}

}  // namespace palpate

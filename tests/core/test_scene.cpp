// Scene preparation (paper III-A): levelling, table removal, clustering, object of interest.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/common/point_tests.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/scene.h"
#include "synthetic_scene.h"
#include "temp_dir.h"

namespace palpate {
namespace {

using testing::makeTabletop;
using testing::randomCameraPose;
using testing::toCameraCloud;

// Maps each found object to the synthetic object with the most of its points.
std::vector<int> matchObjects(const Scene& scene, const std::vector<int>& labels) {
  std::vector<int> match;
  for (const auto& obj : scene.objects) {
    std::map<int, int> votes;
    for (int i : obj.indices) ++votes[labels[i]];
    int best = -1, count = 0;
    for (auto [label, n] : votes)
      if (n > count) best = label, count = n;
    match.push_back(best);
  }
  return match;
}

TEST(PrepareScene, SyntheticTabletopInRandomCameraPosesGivesThreeObjectsAtKnownPlaces) {
  const auto truth = makeTabletop();
  std::mt19937_64 rng(7);
  const ScenePrep params;
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE("camera pose " + std::to_string(trial));
    const Pose world_from_camera = randomCameraPose(rng);
    std::vector<int> labels;
    const Cloud cloud = toCameraCloud(truth, world_from_camera, 0.001, rng, &labels);
    const Scene scene = prepareScene(cloud, params);

    // Z of the base frame is the table normal: compare it with the world's Z.
    const Pose world_from_base = world_from_camera * scene.base_from_camera.inverse();
    const double tilt =
        std::acos(std::min(1.0, world_from_base.linear().col(2).dot(Eigen::Vector3d::UnitZ())));
    EXPECT_LT(tilt * 180.0 / M_PI, 1.0);
    // The table is z = 0 in the base frame.
    EXPECT_NEAR(world_from_base.translation().z(), 0.0, 0.002);

    ASSERT_EQ(scene.objects.size(), 3u);
    const auto match = matchObjects(scene, labels);
    EXPECT_EQ(std::set<int>(match.begin(), match.end()), (std::set<int>{1, 2, 3}));
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      const Eigen::Vector3d expected =
          truth.objects[match[k] - 1].centroid_above(params.min_height,
                                                   world_from_camera.translation());
      const Eigen::Vector3d found = world_from_base * scene.objects[k].centroid;
      EXPECT_LT((found - expected).norm(), 0.005)
          << "object " << k << " at " << found.transpose() << ", expected " << expected.transpose();
    }
    EXPECT_EQ(scene.object_of_interest, 0);
    // The largest cluster is the tall box (object 1).
    EXPECT_EQ(match[0], 1);
  }
}

TEST(PrepareScene, KnownCameraPoseKeepsTheBaseFrame) {
  const auto truth = makeTabletop();
  std::mt19937_64 rng(11);
  const Pose world_from_camera = randomCameraPose(rng);
  const Cloud cloud = toCameraCloud(truth, world_from_camera, 0.0005, rng);
  ScenePrep params;
  params.base_from_camera = world_from_camera;
  const Scene scene = prepareScene(cloud, params);
  EXPECT_TRUE(scene.base_from_camera.isApprox(world_from_camera));
  EXPECT_NEAR(scene.table_plane[2], 1.0, 1e-3);
  EXPECT_NEAR(scene.table_plane[3], 0.0, 1e-3);
  ASSERT_EQ(scene.objects.size(), 3u);
  // Cylinder at (0.10, 0.14): the seed point picks it; its centroid is that of its visible side.
  params.seed_point = Eigen::Vector3d(0.10, 0.14, 0.2);
  const Scene picked = prepareScene(cloud, params);
  const auto& obj = picked.objects[picked.object_of_interest];
  const Eigen::Vector3d seen =
      truth.objects[2].centroid_above(params.min_height, world_from_camera.translation());
  EXPECT_NEAR(obj.centroid.x(), seen.x(), 0.005);
  EXPECT_NEAR(obj.centroid.y(), seen.y(), 0.005);
  EXPECT_GT(std::hypot(seen.x() - 0.10, seen.y() - 0.14), 0.01);  // the seen side, not the axis
}

TEST(PrepareScene, ObjectIndexSelectsAndOutOfRangeIsAnError) {
  const auto truth = makeTabletop();
  std::mt19937_64 rng(3);
  const Cloud cloud = toCameraCloud(truth, randomCameraPose(rng), 0.0, rng);
  ScenePrep params;
  params.object_index = 2;
  EXPECT_EQ(prepareScene(cloud, params).object_of_interest, 2);
  params.object_index = 3;
  try {
    prepareScene(cloud, params);
    FAIL() << "expected palpate::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 object(s)"), std::string::npos) << e.what();
  }
}

TEST(PrepareScene, FloatingClustersAreNotObjects) {
  auto truth = makeTabletop();
  // A 3 cm blob floating 20 cm above the table (stereo speckle).
  auto blob = testing::makeBox(0.0, -0.2, 0.03, 0.03, 0.03, 0.003);
  for (auto& p : blob.points) p.z() += 0.2;
  truth.objects.push_back(blob);
  std::mt19937_64 rng(5);
  const Cloud cloud = toCameraCloud(truth, randomCameraPose(rng), 0.0005, rng);
  const Scene scene = prepareScene(cloud);
  EXPECT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.floating_clusters, 1u);
  ScenePrep keep;
  keep.max_base_height = -1;
  EXPECT_EQ(prepareScene(cloud, keep).objects.size(), 4u);
}

TEST(PrepareScene, DeterministicForTheSameInput) {
  const auto truth = makeTabletop();
  std::mt19937_64 rng(9);
  const Cloud cloud = toCameraCloud(truth, randomCameraPose(rng), 0.001, rng);
  const Scene a = prepareScene(cloud), b = prepareScene(cloud);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  EXPECT_TRUE(a.base_from_camera.isApprox(b.base_from_camera, 0.0));
  for (std::size_t k = 0; k < a.objects.size(); ++k)
    EXPECT_EQ(a.objects[k].indices, b.objects[k].indices);
}

TEST(PrepareScene, BadInputGivesClearErrors) {
  auto expectError = [](const Cloud& cloud, const ScenePrep& params, const std::string& part) {
    try {
      prepareScene(cloud, params);
      ADD_FAILURE() << "expected an error containing '" << part << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  Cloud empty;
  expectError(empty, {}, "empty");
  Cloud nan_cloud;
  PointT nan_point;
  nan_point.x = nan_point.y = nan_point.z = std::nanf("");
  for (int i = 0; i < 100; ++i) nan_cloud.push_back(nan_point);
  expectError(nan_cloud, {}, "none of the 100 points is finite");
  Cloud one;
  PointT p;
  p.x = p.y = 0;
  p.z = 1;
  one.push_back(p);
  expectError(one, {}, "no table plane");
  Cloud far;
  p.z = 5;
  far.push_back(p);
  expectError(far, {}, "max_depth");
  ScenePrep bad_pose;
  bad_pose.base_from_camera = Pose::Identity();
  bad_pose.base_from_camera->matrix()(0, 0) = std::nan("");
  const auto truth = makeTabletop(0.01);
  std::mt19937_64 rng(1);
  const Cloud cloud = toCameraCloud(truth, randomCameraPose(rng), 0.0, rng);
  expectError(cloud, bad_pose, "non-finite");
  ScenePrep bad_params;
  bad_params.cluster_tolerance = -1;
  expectError(cloud, bad_params, "cluster_tolerance");
}

TEST(LoadPose, ReadsTextAndJsonAndRejectsNonRigid) {
  const testing::TempDir dir;
  const std::string text = dir / "pose.txt";
  const std::string json = dir / "pose.json";
  std::ofstream(text) << "# base_from_camera\n1 0 0 0.1\n0 0 -1 0.2\n0 1 0 0.3\n0 0 0 1\n";
  std::ofstream(json) << "[1,0,0,0.1, 0,0,-1,0.2, 0,1,0,0.3, 0,0,0,1]";
  const Pose a = loadPose(text), b = loadPose(json);
  EXPECT_TRUE(a.isApprox(b));
  EXPECT_NEAR(a.translation().z(), 0.3, 1e-12);
  std::ofstream(text) << "1 0 0 0\n0 2 0 0\n0 0 1 0\n0 0 0 1\n";
  EXPECT_THROW(loadPose(text), Error);
  std::ofstream(text) << "1 0 0\n";
  EXPECT_THROW(loadPose(text), Error);
  EXPECT_THROW(loadPose(dir / "no_such_pose.txt"), Error);
}

// ---- Real data ----------------------------------------------------------------------------------

struct Score {
  double precision = 0, recall = 0;
  double f1() const {
    return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0;
  }
};

// mOSD: labels 20, 21, ... are parts of object 2; merge by the tens digit. A found object matches
// a ground-truth object when their intersection over union is at least 0.5.
Score scoreAgainstLabels(const Scene& scene, const std::vector<std::uint32_t>& labels,
                         std::size_t min_points, int* gt_count = nullptr) {
  std::map<int, std::set<int>> truth;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] >= 10) truth[static_cast<int>(labels[i] / 10)].insert(static_cast<int>(i));
  }
  int gt_big = 0, gt_found = 0, pred_matched = 0;
  std::set<int> matched_truth;
  for (const auto& obj : scene.objects) {
    for (const auto& [id, members] : truth) {
      std::size_t inter = 0;
      for (int i : obj.indices) inter += members.count(i);
      const double iou = static_cast<double>(inter) / (obj.indices.size() + members.size() - inter);
      if (iou >= 0.5) {
        ++pred_matched;
        matched_truth.insert(id);
        break;
      }
    }
  }
  for (const auto& [id, members] : truth) {
    if (members.size() < min_points) continue;
    ++gt_big;
    gt_found += static_cast<int>(matched_truth.count(id));
  }
  if (gt_count) *gt_count = gt_big;
  Score s;
  s.precision =
      scene.objects.empty() ? 0 : static_cast<double>(pred_matched) / scene.objects.size();
  s.recall = gt_big == 0 ? 0 : static_cast<double>(gt_found) / gt_big;
  return s;
}

// The plain PCL pipeline the issue compares with: a RANSAC plane (1 cm) removed from the finite
// points, the rest clustered by PCL's EuclideanClusterExtraction (1 cm), clusters of 500+ points.
// Only the objects' indices (into the input cloud) are filled.
Scene plainPclSegmentation(const Cloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> source;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!pcl::isFinite(cloud[i])) continue;
    pcl::PointXYZ q;
    q.getVector3fMap() = cloud[i].getVector3fMap();
    xyz->push_back(q);
    source.push_back(static_cast<int>(i));
  }
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.01);
  sac.setMaxIterations(1000);
  sac.setInputCloud(xyz);
  pcl::PointIndices plane;
  pcl::ModelCoefficients coefficients;
  sac.segment(plane, coefficients);
  std::vector<bool> on_plane(xyz->size(), false);
  for (int i : plane.indices) on_plane[i] = true;
  pcl::IndicesPtr rest(new pcl::Indices);
  for (std::size_t i = 0; i < xyz->size(); ++i) {
    if (!on_plane[i]) rest->push_back(static_cast<int>(i));
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.01);
  ec.setMinClusterSize(500);
  ec.setSearchMethod(tree);
  ec.setInputCloud(xyz);
  ec.setIndices(rest);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  Scene scene;
  for (const auto& c : clusters) {
    SceneObject obj;
    for (int i : c.indices) obj.indices.push_back(source[i]);
    scene.objects.push_back(std::move(obj));
  }
  return scene;
}

// The four bundled mOSD scenes and the F1 below which the default pipeline has regressed: what
// the convexity cut scored when it landed (1.000, 1.000, 1.000, 0.857), rounded down. Euclidean
// clustering alone scored 1.000, 0.800, 0.889, 0.364: test31 and test43 hold objects in contact.
struct MosdCase {
  const char* file;
  double floor;
};
const MosdCase kMosdScenes[] = {
    {"test0.pcd", 0.95}, {"test31.pcd", 0.95}, {"test34.pcd", 0.95}, {"test43.pcd", 0.85}};

struct MosdScores {
  Score palpate, euclidean, plain;
  std::size_t found = 0;
  int labelled = 0;
};

MosdScores scoreMosd(const std::string& file) {
  const LoadedCloud loaded = loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/mosd/" + file);
  EXPECT_EQ(loaded.labels.size(), loaded.cloud->size());
  MosdScores s;
  const Scene scene = prepareScene(*loaded.cloud);
  s.found = scene.objects.size();
  s.palpate = scoreAgainstLabels(scene, loaded.labels, 500, &s.labelled);
  ScenePrep euclidean;
  euclidean.segmentation = ScenePrep::Segmentation::kEuclidean;
  s.euclidean = scoreAgainstLabels(prepareScene(*loaded.cloud, euclidean), loaded.labels, 500);
  s.plain = scoreAgainstLabels(plainPclSegmentation(*loaded.cloud), loaded.labels, 500);
  return s;
}

// Each scene against its floor, and issue 17's bar: mean object-level F1 >= 0.85 over the four
// scenes, none below 0.6. Scored beside Euclidean clustering alone and the plain PCL pipeline, by
// the same code (the figures of BENCHMARKS.md).
TEST(MosdScenes, MeanF1OfTheDefaultPipelineMeetsTheBar) {
  double sum = 0, lowest = 1, sum_euclidean = 0, sum_plain = 0;
  for (const auto& c : kMosdScenes) {
    SCOPED_TRACE(c.file);
    const MosdScores s = scoreMosd(c.file);
    std::printf(
        "[ mOSD     ] %s: %zu found, %d labelled objects of 500+ points, precision %.3f, "
        "recall %.3f, F1 %.3f; Euclidean only F1 %.3f; plain PCL pipeline F1 %.3f\n",
        c.file, s.found, s.labelled, s.palpate.precision, s.palpate.recall, s.palpate.f1(),
        s.euclidean.f1(), s.plain.f1());
    EXPECT_GE(s.palpate.f1(), c.floor);
    EXPECT_GT(s.plain.f1(), 0.0);
    sum += s.palpate.f1();
    lowest = std::min(lowest, s.palpate.f1());
    sum_euclidean += s.euclidean.f1();
    sum_plain += s.plain.f1();
  }
  const double n = std::size(kMosdScenes);
  std::printf("[ mOSD     ] mean F1 %.3f (lowest %.3f); Euclidean only %.3f; plain PCL %.3f\n",
              sum / n, lowest, sum_euclidean / n, sum_plain / n);
  EXPECT_GE(sum / n, 0.85);
  EXPECT_GE(lowest, 0.6);
}

TEST(RealScenes, PclMugSceneHasExactlyOneMugSizedObject) {
  const auto loaded =
      loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/pcl/table_scene_mug_stereo_textured.pcd");
  EXPECT_EQ(loaded.cloud->width, 640u);
  EXPECT_EQ(loaded.cloud->height, 480u);
  const Scene scene = prepareScene(*loaded.cloud);
  ASSERT_EQ(scene.objects.size(), 1u);
  const Eigen::Vector3d e = scene.objects[0].extent();
  // A mug: about 8-9 cm across the body (13 cm with the handle), 10 cm tall.
  EXPECT_GT(e.maxCoeff(), 0.08);
  EXPECT_LT(e.maxCoeff(), 0.16);
  EXPECT_NEAR(e.z(), 0.09, 0.02);
}

TEST(RealScenes, RealSenseCropsHaveOneObjectEach) {
  for (const char* name : {"mustard.pcd", "red_mug.pcd"}) {
    SCOPED_TRACE(name);
    const auto loaded = loadCloud(std::string(PALPATE_SAMPLES) + "/scenes/realsense/" + name);
    const Scene scene = prepareScene(*loaded.cloud);
    ASSERT_EQ(scene.objects.size(), 1u);
    EXPECT_GT(scene.objects[0].indices.size(), 5000u);
  }
}

}  // namespace
}  // namespace palpate

namespace palpate {
namespace {

TEST(PoseFromXyzRpy, FollowsTheUrdfConvention) {
  const Pose p = poseFromXyzRpy({1, 2, 3}, {0, 0, M_PI / 2});
  EXPECT_TRUE((p.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(p.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // Roll first, then pitch, then yaw, about fixed axes: R = Rz * Ry * Rx.
  const Pose q = poseFromXyzRpy({0, 0, 0}, {0.3, -0.2, 1.1});
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_TRUE(q.linear().isApprox(expected, 1e-12));
  EXPECT_THROW(poseFromXyzRpy({0, 0, std::nan("")}, {0, 0, 0}), Error);
}

}  // namespace
}  // namespace palpate

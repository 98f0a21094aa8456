// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "palpate/core/selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include <pcl/kdtree/kdtree_flann.h>

#include "palpate/core/error.h"
#include "palpate/core/rotation_metrics.h"

namespace palpate {

const char* toString(OrientationRanking ranking) {
  switch (ranking) {
    case OrientationRanking::kEulerPhi:
      return "phi";
    case OrientationRanking::kGeodesic:
      return "geodesic";
    case OrientationRanking::kJawSymmetric:
      return "jaw_symmetric";
  }
  return "unknown";
}

OrientationRanking orientationRankingFromString(const std::string& text) {
  for (auto r : {OrientationRanking::kEulerPhi, OrientationRanking::kGeodesic,
                 OrientationRanking::kJawSymmetric}) {
    if (text == toString(r)) return r;
  }
  throw Error("unknown orientation ranking '" + text + "': use phi, geodesic or jaw_symmetric");
}

std::vector<int> Selection::graspIds() const {
  std::vector<int> ids;
  ids.reserve(grasps.size());
  for (const auto& g : grasps) ids.push_back(g.grasp_id);
  return ids;
}

namespace {

struct Candidate {
  std::size_t pool_index;
  SelectionVote vote;
  double key;  // ranking value
};

double rankingKey(const SelectionVote& v, OrientationRanking ranking) {
  switch (ranking) {
    case OrientationRanking::kGeodesic:
      return v.geodesic;
    case OrientationRanking::kJawSymmetric:
      return v.jaw_symmetric;
    case OrientationRanking::kEulerPhi:
      break;
  }
  return v.phi;
}

}  // namespace

void checkSelectionInputs(const std::vector<TactilePose>& poses, const GraspPool& pool,
                          const SelectionParams& params) {
  if (poses.empty()) {
    throw Error("selection: no tactile poses; compute the saliency map and tactile poses first");
  }
  if (pool.grasps.empty()) {
    throw Error("selection: the grasp pool is empty; generate a pool of feasible grasps first");
  }
  if (params.per_pose < 1) {
    throw Error("selection: per_pose (n) is " + std::to_string(params.per_pose) +
                "; it must be at least 1 (paper: 3)");
  }
  if (params.max_grasps < 0) {
    throw Error("selection: max_grasps is " + std::to_string(params.max_grasps) +
                "; use 0 for no cap or a positive number of grasps");
  }
  if (!std::isfinite(params.radius_override) || params.radius_override < 0.0) {
    throw Error(
        "selection: radius_override must be 0 (use each pose's radius) or a positive "
        "number of metres");
  }
  std::map<int, std::size_t> ids;
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    const Grasp& g = pool.grasps[i];
    checkPose(g.frame, "selection: pool grasp " + std::to_string(g.id) + " (index " +
                           std::to_string(i) + ")");
    if (!ids.emplace(g.id, i).second) {
      throw Error("selection: grasp id " + std::to_string(g.id) + " appears twice in the pool " +
                  "(indices " + std::to_string(ids[g.id]) + " and " + std::to_string(i) +
                  "); give every pool grasp a unique id");
    }
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const TactilePose& p = poses[i];
    checkPose(p.frame, "selection: tactile pose " + std::to_string(p.id) + " (index " +
                           std::to_string(i) + ")");
    if (params.radius_override == 0.0 && !(std::isfinite(p.radius) && p.radius > 0.0)) {
      std::ostringstream os;
      os << "selection: tactile pose " << p.id << " has match radius " << p.radius
         << " m; it must be a positive number of metres (default: clamped to [0.01, 0.05])";
      throw Error(os.str());
    }
  }
}

Selection selectTactileGrasps(const std::vector<TactilePose>& poses, const GraspPool& pool,
                              const SelectionParams& params) {
  checkSelectionInputs(poses, pool, params);

  // Radius search on the grasp origins (the paper's "radius based nearest neighbour classifier").
  // The tree is in float; the search uses a small margin and the exact test is redone in double,
  // so a grasp exactly on the radius is included and the result does not depend on float rounding.
  pcl::PointCloud<pcl::PointXYZ>::Ptr origins(new pcl::PointCloud<pcl::PointXYZ>);
  origins->reserve(pool.grasps.size());
  for (const Grasp& g : pool.grasps) {
    const Eigen::Vector3d p = g.position();
    origins->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(/*sorted=*/false);
  tree.setInputCloud(origins);

  Selection selection;
  selection.poses.reserve(poses.size());
  std::map<int, std::size_t> chosen;  // grasp id -> index in selection.grasps
  pcl::Indices found;
  std::vector<float> sq;
  for (const TactilePose& pose : poses) {
    const double radius = params.radius_override > 0.0 ? params.radius_override : pose.radius;
    const Eigen::Vector3d c = pose.frame.translation();
    const pcl::PointXYZ query(static_cast<float>(c.x()), static_cast<float>(c.y()),
                              static_cast<float>(c.z()));
    found.clear();
    sq.clear();
    tree.radiusSearch(query, radius + 1e-4, found, sq);

    std::vector<Candidate> candidates;
    candidates.reserve(found.size());
    for (const auto idx : found) {
      const std::size_t i = static_cast<std::size_t>(idx);
      const Grasp& g = pool.grasps[i];
      if (params.reachable_only && !g.reachable) continue;
      const double distance = (g.position() - c).norm();
      if (distance > radius) continue;
      const OrientationDistance od = orientationDistance(pose.frame, g.frame);
      Candidate cand{i, SelectionVote{pose.id, 0, distance, od.phi, od.geodesic, od.jaw_symmetric},
                     0.0};
      cand.key = rankingKey(cand.vote, params.ranking);
      candidates.push_back(cand);
    }
    // Best orientation first; ties by distance, then pool order: a total order, so the result is
    // the same whatever order the tree returns its neighbours in.
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      if (a.key != b.key) return a.key < b.key;
      if (a.vote.distance != b.vote.distance) return a.vote.distance < b.vote.distance;
      return a.pool_index < b.pool_index;
    });

    PoseSelection ps;
    ps.tactile_pose_id = pose.id;
    ps.radius = radius;
    ps.candidates = candidates.size();
    const std::size_t keep = std::min<std::size_t>(candidates.size(), params.per_pose);
    for (std::size_t r = 0; r < keep; ++r) {
      Candidate& cand = candidates[r];
      cand.vote.rank = static_cast<int>(r);
      const Grasp& g = pool.grasps[cand.pool_index];
      ps.chosen_ids.push_back(g.id);
      auto [it, inserted] = chosen.emplace(g.id, selection.grasps.size());
      if (inserted) {
        SelectedGrasp sg;
        sg.grasp_id = g.id;
        sg.pool_index = cand.pool_index;
        selection.grasps.push_back(sg);
      }
      selection.grasps[it->second].votes.push_back(cand.vote);
    }
    selection.poses.push_back(std::move(ps));
  }
  selection.n_a_before_cap = selection.grasps.size();
  if (params.max_grasps > 0) capSelection(selection, params.max_grasps);
  return selection;
}

void capSelection(Selection& selection, int max_grasps) {
  if (max_grasps < 1) {
    throw Error("selection cap: max_grasps is " + std::to_string(max_grasps) +
                "; it must be a positive number of grasps");
  }
  selection.n_a_before_cap = selection.grasps.size();
  if (selection.grasps.size() <= static_cast<std::size_t>(max_grasps)) return;
  struct Key {
    std::size_t order;  // position in the set
    std::size_t votes;
    double phi, distance;
    int id;
  };
  std::vector<Key> keys;
  keys.reserve(selection.grasps.size());
  for (std::size_t i = 0; i < selection.grasps.size(); ++i) {
    const SelectedGrasp& g = selection.grasps[i];
    Key k{i, g.votes.size(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(), g.grasp_id};
    for (const SelectionVote& v : g.votes) {
      k.phi = std::min(k.phi, v.phi);
      k.distance = std::min(k.distance, v.distance);
    }
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.votes != b.votes) return a.votes > b.votes;
    if (a.phi != b.phi) return a.phi < b.phi;
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.id < b.id;
  });
  keys.resize(static_cast<std::size_t>(max_grasps));
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.order < b.order; });
  std::vector<SelectedGrasp> kept;
  kept.reserve(keys.size());
  for (const Key& k : keys) kept.push_back(std::move(selection.grasps[k.order]));
  selection.grasps = std::move(kept);
}

}  // namespace palpate

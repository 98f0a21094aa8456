#pragma once

// Algorithm selection (paper III-C, docs/method.md "Selection"): for each tactile grasp pose, the pool
// grasps whose origin lies within the pose's match radius, ranked by the Euler distance phi (eq.
// 3); the first n are kept, and the algorithm set is the union without duplicates (n_a = its size).
// An optional cap (SelectionParams::max_grasps, off by default: the paper has none) then keeps at
// most that many of the set's grasps, by the rule of capSelection below.

#include <cstddef>
#include <vector>

#include "palpate/core/types.h"

namespace palpate {

// What the per-pose candidates are ranked by. The paper ranks by phi; the other two are offered
// because phi depends on the Euler convention (see rotation_metrics.h).
enum class OrientationRanking { kEulerPhi, kGeodesic, kJawSymmetric };
const char* toString(OrientationRanking ranking);
OrientationRanking orientationRankingFromString(const std::string& text);  // throws palpate::Error

struct SelectionParams {
  int per_pose = 3;  // n: grasps kept per tactile pose (paper: 3), >= 1
  // Match radius (m). 0 = each pose's own radius (its region or supervoxel size, as the paper);
  // > 0 overrides it for every pose.
  double radius_override = 0.0;
  bool reachable_only = true;  // skip pool grasps the arm cannot reach
  OrientationRanking ranking = OrientationRanking::kEulerPhi;
  // Cap on n_a: 0 = none (the paper's n_a); > 0 keeps at most this many grasps of the set
  // (capSelection's rule). A departure from the paper, for studies where a person must pick n_a.
  int max_grasps = 0;
};

// One tactile pose's vote for a grasp.
struct SelectionVote {
  int tactile_pose_id = -1;
  int rank = 0;                // 0-based rank among that pose's candidates
  double distance = 0.0;       // origin to origin (m)
  double phi = 0.0;            // eq. 3 (rad)
  double geodesic = 0.0;       // rad
  double jaw_symmetric = 0.0;  // rad
};

struct SelectedGrasp {
  int grasp_id = -1;
  std::size_t pool_index = 0;        // index into GraspPool::grasps
  std::vector<SelectionVote> votes;  // every tactile pose that chose it, in pose order
};

// What one tactile pose saw, for inspection and provenance.
struct PoseSelection {
  int tactile_pose_id = -1;
  double radius = 0.0;          // the radius used (m)
  std::size_t candidates = 0;   // pool grasps within the radius (after reachable_only)
  std::vector<int> chosen_ids;  // the first n by the ranking, best first
};

struct Selection {
  // The algorithm set, in the order first chosen (pose order, then rank): deterministic.
  std::vector<SelectedGrasp> grasps;
  std::vector<PoseSelection> poses;  // one per input tactile pose, same order
  std::size_t n_a_before_cap = 0;    // the union's size before max_grasps (= n_a() without a cap)
  std::size_t n_a() const { return grasps.size(); }
  bool capped() const { return n_a_before_cap > grasps.size(); }
  std::vector<int> graspIds() const;
};

// Throws palpate::Error for an empty pose list or pool, a non-finite or non-rotation pose or grasp
// frame, a non-positive or non-finite radius, duplicate grasp ids in the pool, or per_pose < 1.
// A pose with no grasp within its radius chooses nothing (reported with candidates = 0).
// With params.max_grasps > 0 the result is capped (capSelection).
Selection selectTactileGrasps(const std::vector<TactilePose>& poses, const GraspPool& pool,
                              const SelectionParams& params = {});

// Keeps at most max_grasps (> 0) of the selection's grasps: those chosen by more tactile poses
// first (more votes), then the smaller phi (eq. 3, the best of the grasp's votes), then the
// smaller distance to a choosing pose (the best of its votes), then the smaller grasp id. The kept
// grasps stay in the set's order (first chosen); poses' chosen_ids are left as they were chosen.
// Sets n_a_before_cap. Throws palpate::Error when max_grasps < 1.
void capSelection(Selection& selection, int max_grasps);

}  // namespace palpate

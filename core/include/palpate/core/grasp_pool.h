#pragma once

#include <cstdint>
#include <functional>
#include <optional>

#include <Eigen/Core>

#include "palpate/core/hand_geometry.h"
#include "palpate/core/types.h"

namespace palpate {

// What the arm's kinematics says about one grasp pose (filled by the hardware layer's Gen3 IK).
struct Reachability {
  bool reachable = true;
  std::optional<double> config_distance;  // joint-space distance from the reference config (rad)
};
// Called once per candidate that survives duplicate removal, from PoolParams::threads threads at
// once: it must be thread-safe (Gen3 IK is). The pool is the same for any thread count.
using ReachabilityFn = std::function<Reachability(const Pose& base_from_grasp)>;
// Wraps a plain predicate (no configuration distance).
ReachabilityFn reachabilityFromPredicate(std::function<bool(const Pose&)> predicate);

// Most OpenMP threads a pool may ask for. More threads than the machine's hardware threads only
// oversubscribe its cores (OpenMP runtimes crash at some tens of thousands); 1024 is above the
// hardware threads of any dual-socket server of today (2 x 192 cores x 2 = 768).
constexpr int kMaxPoolThreads = 1024;

// Parameters of the grasp pool (docs/method.md "Grasp pool"; GPD [10] defaults where GPD has one).
struct PoolParams {
  // Sampling.
  std::size_t samples = 500;       // surface samples per batch, > 0 (GPD num_samples)
  std::size_t min_grasps = 200;    // keep drawing batches until this many are kept, 0 = one batch
  std::size_t max_samples = 5000;  // cap on all batches together; 0 = every cloud point once
  std::uint64_t seed = 1;          // std::mt19937_64 seed; same seed -> same pool
  int threads = 0;  // OpenMP threads, [0, kMaxPoolThreads], 0 = OpenMP's default; result is the same

  // Cloud preparation.
  double voxel = 0.002;        // voxel grid leaf (m), 0 = off; each voxel keeps the bounding
                               // radius of its points, so collision stays exact (conservative)
  int normal_k = 20;           // neighbours for normals when the cloud has none, >= 3
  double frame_radius = 0.01;  // radius of the normals that make a local frame (m), > 0

  // Orientations: approach = -normal rotated about the hand axis (GPD: 8 angles, -90..67.5 deg).
  int orientations = 8;          // >= 1
  double angle_min = -M_PI / 2;  // rad
  double angle_step = M_PI / 8;  // rad (22.5 deg)

  // Finger placement and insertion.
  int finger_placements = 21;    // lateral offsets tried across the opening, >= 1
  double closing_bin = 0.0005;   // bin along the closing axis for the finger sweep (m), > 0;
                                 // binning only widens the fingers by up to one bin
  double clearance = 0.001;      // free space kept around the whole gripper (m), >= 0
  double min_insertion = 0.005;  // the pads must cover at least this depth past the sample (m)
  double approach_distance =
      0.05;                    // pre-grasp retreat along -approach that must clear the table (m)
  int min_closing_points = 3;  // points between the pads, >= 1
  // true: insert as deep as the collision checks allow (down to the palm face) and centre the
  // material between the jaws on the pads (docs/tactile_model.md "Grasp depth"); false: the
  // sample stays on the pad and no centring (the placement before pad centring).
  bool centre_on_pads = true;

  // Antipodal quality (GPD's friction-cone test): contact points within contact_distance of a
  // pad, their normal within friction_cone of the closing axis. Both pads must touch the object;
  // the quality is a score (GPD's candidate stage does not filter on it either) unless
  // min_antipodal_contacts > 0.
  double friction_cone = 20.0 * M_PI / 180.0;  // rad, (0, pi/2)
  double contact_distance = 0.003;             // m, > 0
  int min_antipodal_contacts = 0;              // in-cone contacts required on each pad, >= 0

  // Table plane a x + b y + c z + d = 0 in the cloud's frame, normal up (prepareScene's output).
  bool use_table = true;
  Eigen::Vector4d table_plane{0.0, 0.0, 1.0, 0.0};
  double table_clearance = 0.003;  // lowest gripper point above the table (m), >= 0
  double max_below_table = 0.01;   // points deeper below the table than this are a frame error (m)

  // Ranking cost = angle_weight * (approach angle to straight down) + config_weight * config
  // distance (both rad; GPD's cost terms as the paper describes them) + antipodal_weight *
  // (1 - antipodal quality). Lower is better.
  double angle_weight = 1.0;
  double config_weight = 1.0;
  double antipodal_weight = 0.5;

  // Duplicates: same position bin and orientation bin -> keep the lowest cost.
  double position_bin = 0.005;             // m, > 0
  double angle_bin = 10.0 * M_PI / 180.0;  // rad, > 0
  bool keep_unreachable = false;           // keep grasps the hook calls unreachable (flagged)

  // Diversity-preserving cut: farthest-point selection in pose space (position / 1 cm +
  // rotation angle / diversity_angle_scale), starting from the best grasp.
  std::size_t max_grasps = 500;         // 0 = no cut
  double diversity_angle_scale = 0.35;  // rad counted as 1 cm in the pose distance

  // Pad coverage (GraspScores::pad_coverage) on an oversampled cloud is measured on one point per
  // cube of this size (m, [0, 0.01]), by the saliency's rule (docs/method.md "Adaptive density":
  // only a cloud with at least 4 points per occupied cube on average is thinned), so its cost
  // stops growing with the sampling; any other cloud is measured at full density. The grasps do
  // not depend on it. 1.25 mm = SaliencyParams::thinning, under half a pad cell (about 3 mm).
  // 0 = every point.
  double coverage_thinning = 0.00125;

  void validate() const;  // throws palpate::Error naming the field
};

// Counts behind GraspPoolStats, for the command line and tests.
struct PoolDiagnostics {
  std::size_t batches = 0;
  std::size_t cloud_points = 0;   // finite input points
  std::size_t voxels = 0;         // points the generator worked on
  bool normals_computed = false;  // the input had no normals
  std::size_t no_placement = 0;   // no collision-free finger placement / insertion
  std::size_t empty_closing = 0;  // nothing between the pads
  std::size_t too_wide = 0;       // object wider than the stroke at that placement
  std::size_t collision = 0;      // palm, body or camera collides after centring
  std::size_t table = 0;          // below the table at the grasp or pre-grasp pose
  std::size_t no_contact = 0;     // a pad does not touch the object
  std::size_t not_antipodal = 0;  // too few contacts inside the friction cones
  std::size_t duplicates = 0;
  std::size_t unreachable = 0;
  std::size_t cut = 0;              // removed by the diversity cut
  std::size_t coverage_points = 0;  // points the pad coverage was measured on
  double prepare_ms = 0, candidates_ms = 0, ranking_ms = 0, coverage_ms = 0;
};

// Generates feasible parallel-jaw grasps on an object cloud in the base frame (Z up, table at the
// params' plane): seeded surface samples, a local frame from the normals within frame_radius,
// 8 rotations about the hand axis, finger placement along the closing axis with the deepest
// collision-free insertion in closed form, whole-gripper collision against the cloud (the approach
// sweep included) and the table, width within the stroke, antipodal contacts; then reachability,
// ranking, duplicate removal and the cut. Normals are computed (k neighbours, oriented away from
// the centroid) when any finite point lacks one; given normals are used as they are. Grasps are
// sorted by cost, ids 0..n-1.
// Throws palpate::Error for an empty / all-NaN cloud, bad params or hand, or a cloud that lies
// below the table plane (not in the base frame).
GraspPool generateGraspPool(const Cloud& object, const HandGeometry& hand = {},
                            const PoolParams& params = {}, const ReachabilityFn& reachable = {},
                            PoolDiagnostics* diagnostics = nullptr);

}  // namespace palpate

#pragma once

// A precomputed reachability (capability) map of the Gen3 with its tool, in front of exact IK
// (docs/method.md "Grasp pool"). Bins are TCP position x approach direction in the robot base
// frame; a bin is marked when a sampled joint configuration within the limits puts the TCP in it.
// J1 is continuous and turns the whole arm about the base z axis, so positions are binned by
// (distance from that axis, height) and approaches relative to the position's azimuth. The map
// only rejects: a grasp passes when a marked bin lies next to its grasp pose and to its pre-grasp
// pose, and a passing grasp is reachable only if exact IK (Gen3Kinematics::reach) says so.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palpate/core/types.h"
#include "palpate/hardware/kinematics.h"

namespace palpate::hw {

struct ReachabilityMapParams {
  double cell = 0.02;            // m, edge of the (radius, height) cells, in [0.005, 0.2]
  int direction_divisions = 16;  // approach bins per cube-face edge: 6 n^2 (1,536), [1, 32]
  // A query also counts the direction bins whose centres lie within this many bin widths of its
  // own bin's centre (the conservative dilation in direction), >= 0; 0 = its own bin only.
  double direction_neighbourhood = 1.0;  // the 4 bins sharing an edge with it
  std::size_t samples = 8000000;         // joint configurations sampled for the build, > 0
  std::uint64_t seed = 1;                // std::mt19937_64 seed of the samples
  int threads = 0;                       // OpenMP threads of the build, >= 0, 0 = OpenMP's default;
                                         // the map is the same for any count
  void validate() const;                 // throws palpate::Error naming the field
};

class ReachabilityMap {
 public:
  // Samples `params.samples` joint configurations uniformly within the limits (J1 at 0, the map's
  // symmetry; continuous joints over one turn) and marks the bins of their TCP poses; each
  // (cell, cube face of the approach) keeps the configuration nearest its centre as a warm start.
  // Throws palpate::Error when J1 has finite limits (the symmetry does not hold).
  static ReachabilityMap build(const Gen3Kinematics& kinematics,
                               const ReachabilityMapParams& params = {});

  // The cache key: a hash of the joint limits, the tool (flange_from_tcp), the map's parameters
  // (but threads) and the file format. world_from_base is not in it: the map is in the base frame.
  static std::uint64_t key(const Gen3Params& kinematics, const ReachabilityMapParams& params);

  // A binary file in the machine's byte order with a checksum. load returns std::nullopt and
  // the reason when the file is missing, truncated, corrupt or of another configuration.
  void save(const std::string& path) const;
  static std::optional<ReachabilityMap> load(const std::string& path, std::uint64_t expected_key,
                                             std::string* why = nullptr);

  // false only when no marked bin is within one cell and one direction bin of the pose (a
  // conservative dilation); poses within two cells of the base z axis always pass.
  bool mayReach(const Pose& base_from_tcp) const;
  // The stored configuration of the pose's cell and approach face (or a neighbouring cell's),
  // turned about J1 to the pose's azimuth; std::nullopt when none was sampled there.
  std::optional<JointVector> warmStart(const Pose& base_from_tcp) const;

  std::uint64_t key() const { return key_; }
  const ReachabilityMapParams& params() const { return params_; }
  std::size_t bins() const;
  std::size_t markedBins() const;

 private:
  ReachabilityMap() = default;
  int directions() const;
  bool inGrid(double r, double z) const;  // radius and height (m) within the cells
  void finishDirections();                // the neighbour lists

  std::uint64_t key_ = 0;
  ReachabilityMapParams params_;
  double z0_ = 0.0;  // m, height of the lowest cell's bottom
  int nr_ = 0, nz_ = 0;
  int j1_sign_ = 1;                  // q1 += j1_sign_ * d turns the TCP by +d about the base z axis
  std::vector<std::uint64_t> bits_;  // (cell * directions + direction) bit
  std::vector<float> seeds_;         // (cell * 6 + face) * 7 joints; NaN = none; q1 = J1 offset
  std::vector<std::vector<int>> direction_neighbours_;  // per direction bin, itself included
};

struct ReachabilityMapLoad {
  std::shared_ptr<const ReachabilityMap> map;
  std::string path;    // the cache file; empty without a cache folder
  bool built = false;  // false: read from the file
  double ms = 0.0;     // wall time to build or read (and write)
  std::string note;    // why a file there was not used or could not be written; empty otherwise
};

// Reads cache_dir/gen3_reach_<key>.bin, or builds the map and writes it there (through a
// temporary file renamed into place). A file that does not read back (truncated, bad checksum,
// another configuration's) is never trusted: the map is rebuilt and the file replaced, with a
// note. An empty cache_dir builds without a file.
ReachabilityMapLoad loadOrBuildReachabilityMap(const Gen3Kinematics& kinematics,
                                               const ReachabilityMapParams& params,
                                               const std::string& cache_dir);

// loadOrBuildReachabilityMap once per process and key: later calls return the same map. Notes
// go to stderr. std::nullptr when J1 has finite limits (no map; exact IK decides alone).
std::shared_ptr<const ReachabilityMap> sharedReachabilityMap(const Gen3Kinematics& kinematics,
                                                             const ReachabilityMapParams& params,
                                                             const std::string& cache_dir);

// $PALPATE_CACHE_DIR, else $XDG_CACHE_HOME/palpate, else $HOME/.cache/palpate, else "" (no file
// cache).
std::string defaultReachabilityCacheDir();

// Gen3Kinematics::reach behind the map: unreachable without IK when the map rules out the grasp
// pose or its pre-grasp pose; otherwise reach warm-started from the map's stored solutions, so
// a reachable verdict always carries exact IK solutions within the limits.
GraspReach reachWithMap(const Gen3Kinematics& kinematics, const ReachabilityMap& map,
                        const Grasp& grasp, const ReachParams& params = {});

// reachabilityPredicate with the map in front (map == nullptr: exact IK alone). Throws
// palpate::Error when the map was built for another configuration than `kinematics`.
std::function<bool(const Grasp&)> reachabilityPredicate(
    std::shared_ptr<const Gen3Kinematics> kinematics, std::shared_ptr<const ReachabilityMap> map,
    const ReachParams& params = {});

}  // namespace palpate::hw

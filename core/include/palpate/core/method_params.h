#pragma once

// The method's parameters and their one description (docs/architecture.md "The parameter
// description"). MethodParams holds what every stage of the pipeline takes; serialize() names each
// exposed field once, with its unit, range, paper reference, one-line help, its study-file key and
// its command-line flag. The default of a field is its member initializer in the stage's params
// struct (SaliencyParams, PoolParams, SelectionParams): changing a default is one line there.
// Validation, the study file's `method:` block, the JSON summaries and the CLI flags are all
// derived from serialize() by visiting it.

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "palpate/core/grasp_pool.h"
#include "palpate/core/saliency.h"
#include "palpate/core/selection.h"
#include "palpate/core/tactile_poses.h"

namespace palpate {

// How the robot probes each executed grasp (docs/method.md "Gripper force"): the squeeze after
// contact is force-limited, as the Hand-E does it.
struct ProbingParams {
  // N, the grip force of the squeeze: the Hand-E closes on after contact until the object
  // resists with this force or the fingers reach their travel limit. [20, 130] N: the Hand-E's
  // force register spans about 20 N (register 0) to 130 N (register 255), docs/method.md.
  double squeeze_force = 20.0;
};

struct MethodParams {
  SaliencyParams saliency;
  TactilePoseParams poses;
  PoolParams pool;
  bool reachability = true;  // filter the pool by the arm's IK (sim / real backends)
  SelectionParams selection;
  ProbingParams probe;
};

// One field of the description. Ranges are inclusive, in the field's unit; an integer field
// takes whole numbers only; a bool or enum field has no range.
struct ParamSpec {
  // "saliency" | "poses" | "pool" | "selection" | "probe": the study file's section
  const char* section;
  const char* key;      // key in the study file's method.<section> block and in JSON
  const char* unit;     // "m", "rad", "m^2", "" (count, ratio or flag)
  double lo, hi;        // allowed range
  const char* paper;    // where the paper (or docs/) defines it
  const char* help;     // one line, for --help
  const char* flag = nullptr;         // command-line flag, nullptr = none
  const char* summary_key = nullptr;  // key in the saliency summary when it differs from `key`
  bool in_study = true;               // accepted in a study file (false: per run, e.g. threads)
  bool in_summary = true;  // written in the saliency summary's "params" (saliency section only)
  // `lo` (0) means "none" (no cap): the CLI takes it, a study file leaves the key out instead and
  // may not write it, so that every value written in a study file is a real setting.
  bool lo_means_none = false;
  const char* summaryKey() const { return summary_key ? summary_key : key; }
};

// The description: calls archive(spec, field) for each exposed field, in a fixed order. Field types
// are int, double, bool, std::size_t (std::uint64_t is the same type here) and
// OrientationRanking. A visitor reading values assigns them; one writing them only reads.
template <typename Archive>
void serialize(MethodParams& p, Archive& a) {
  static_assert(std::is_same_v<std::uint64_t, std::size_t>, "seed and counts share one type");
  SaliencyParams& s = p.saliency;
  // clang-format off
  a(ParamSpec{"saliency", "normal_k", "", 3, 200, "III-B normals",
              "Neighbours for normals", "--normal-k"}, s.normals.k);
  a(ParamSpec{"saliency", "normal_radius_m", "m", 0, 0.1, "III-B normals",
              "Normal scale (m); > 0 uses all neighbours within it instead of k",
              "--normal-radius"}, s.normals.radius);
  a(ParamSpec{"saliency", "smoothness_angle_rad", "rad", 1e-6, M_PI / 2, "III-B smooth regions",
              "Max angle between neighbouring normals in a region"}, s.regions.smoothness_angle);
  a(ParamSpec{"saliency", "curvature_threshold", "", 0, 1, "III-B smooth regions",
              "Surface variation that stops growth (1 = off)"}, s.regions.curvature_threshold);
  a(ParamSpec{"saliency", "region_k", "", 3, 200, "III-B smooth regions",
              "Neighbours a region grows through"}, s.regions.k);
  a(ParamSpec{"saliency", "min_region_points", "", 1, 1000000, "III-B smooth regions",
              "Smaller fragments are edge points"}, s.regions.min_points);
  a(ParamSpec{"saliency", "patch_area_m2", "m^2", 1e-6, 1, "III-B theta_surf",
              "Tactile pad area: larger regions get supervoxels", nullptr, nullptr, false},
    s.regions.patch_area);
  a(ParamSpec{"saliency", "supervoxel_resolution_m", "m", 1e-4, 0.1, "III-B V_res",
              "Supervoxel voxel resolution", nullptr, "voxel_resolution_m"},
    s.supervoxels.voxel_resolution);
  a(ParamSpec{"saliency", "seed_resolution_m", "m", 1e-4, 0.5, "III-B S_dist",
              "Supervoxel seed spacing (>= the voxel resolution)"}, s.supervoxels.seed_resolution);
  a(ParamSpec{"saliency", "color_weight", "", 0, 100, "III-B eq. 2 lambda",
              "Colour weight of the supervoxel distance", nullptr, nullptr, true, false},
    s.supervoxels.color_weight);
  a(ParamSpec{"saliency", "spatial_weight", "", 0, 100, "III-B eq. 2 mu",
              "Spatial weight of the supervoxel distance", nullptr, nullptr, true, false},
    s.supervoxels.spatial_weight);
  a(ParamSpec{"saliency", "fpfh_weight", "", 0, 100, "III-B eq. 2 epsilon",
              "FPFH weight of the supervoxel distance", nullptr, nullptr, true, false},
    s.supervoxels.fpfh_weight);
  a(ParamSpec{"saliency", "interconnection_radius_m", "m", 1e-4, 0.05, "III-B interconnections",
              "Distance (m) within which another label makes a point salient",
              "--interconnection-radius"}, s.interconnection_radius);
  a(ParamSpec{"saliency", "interconnection_k", "", 0, 200, "III-B interconnections",
              "Nearest points checked for another label (0 = all within the radius)",
              "--interconnection-k", nullptr, false}, s.interconnection_k);
  a(ParamSpec{"saliency", "supervoxel_interconnections", "", 0, 1, "III-B interconnections",
              "Also count boundaries between supervoxels of one region as interconnections "
              "(the paper's literal reading; marks most of a large region salient)",
              "--supervoxel-boundaries", nullptr, false}, s.supervoxel_interconnections);
  a(ParamSpec{"saliency", "sigma_m", "m", 1e-6, 1, "III-B saliency value",
              "Width of the saliency value around salient points", nullptr, nullptr, false},
    s.sigma);
  a(ParamSpec{"saliency", "thinning_m", "m", 0, 0.01, "adaptive density (V_res / 4)",
              "The stages run on one point per cube of this size; every point takes its "
              "cube's results (0 = every point)", "--thinning"}, s.thinning);

  TactilePoseParams& t = p.poses;  // `up` is the base frame's Z, not a setting
  a(ParamSpec{"poses", "min_radius_m", "m", 1e-4, 1, "III-C selection (match radius)",
              "Smallest match radius of a tactile pose"}, t.min_radius);
  a(ParamSpec{"poses", "max_radius_m", "m", 1e-4, 1, "III-C selection (match radius)",
              "Largest match radius of a tactile pose (>= min_radius_m)"}, t.max_radius);
  a(ParamSpec{"poses", "from_small_regions", "", 0, 1, "III-C (Fig. 3 green)",
              "One tactile pose per small smooth region"}, t.from_small_regions);
  a(ParamSpec{"poses", "from_supervoxels", "", 0, 1, "III-C (Fig. 3 blue)",
              "One tactile pose per supervoxel of the large regions"}, t.from_supervoxels);

  PoolParams& g = p.pool;
  a(ParamSpec{"pool", "samples", "", 1, 1000000, "III-C pool (GPD num_samples)",
              "Surface samples per batch", "--samples"}, g.samples);
  a(ParamSpec{"pool", "min_grasps", "", 0, 100000, "III-C pool",
              "Keep sampling batches until this many grasps are kept", "--min"}, g.min_grasps);
  a(ParamSpec{"pool", "max_grasps", "", 0, 100000, "III-C pool",
              "Diversity-preserving cut to this many grasps (0 = none)", "--max"}, g.max_grasps);
  a(ParamSpec{"pool", "max_samples", "", 0, 10000000, "III-C pool",
              "Cap on all batches' samples together (0 = every point once)"}, g.max_samples);
  a(ParamSpec{"pool", "orientations", "", 1, 64, "III-C pool (GPD)",
              "Rotations about the hand axis per sample"}, g.orientations);
  a(ParamSpec{"pool", "centre_on_pads", "", 0, 1, "docs/tactile_model.md \"Grasp depth\"",
              "Place each grasp as deep as the geometry allows and centre the material between "
              "the jaws on the pads (--centre-on-pads=false: the sample on the pad, no centring)",
              "--centre-on-pads"}, g.centre_on_pads);
  a(ParamSpec{"pool", "reachability", "", 0, 1, "III-C pool",
              "Filter the pool by the arm's inverse kinematics (sim / real backends)"},
    p.reachability);
  a(ParamSpec{"pool", "seed", "", 0, 18446744073709551615.0, "III-C pool",
              "Random seed (same seed, same pool)", "--seed", nullptr, false}, g.seed);
  a(ParamSpec{"pool", "threads", "", 0, kMaxPoolThreads, "docs/architecture.md",
              "OpenMP threads (0 = default; results do not change)", "--threads", nullptr, false},
    g.threads);

  SelectionParams& l = p.selection;
  a(ParamSpec{"selection", "n_per_pose", "", 1, 100, "III-C selection n",
              "n: grasps kept per tactile pose", "--per-pose"}, l.per_pose);
  a(ParamSpec{"selection", "radius_m", "m", 0, 1, "III-C selection",
              "Match radius for every pose (m); 0 = each pose's own radius", "--radius"},
    l.radius_override);
  a(ParamSpec{"selection", "ranking", "", 0, 0, "III-C eq. 3",
              "phi (paper), geodesic or jaw_symmetric", "--ranking"}, l.ranking);
  a(ParamSpec{"selection", "max_grasps", "", 0, 100000, "docs/method.md \"Selection\" (cap)",
              "Keep at most this many grasps: more votes first, then smaller phi, distance, id "
              "(no cap, the paper's n_a: --max-grasps 0, or no key in a study file)",
              "--max-grasps", nullptr, true, true,
              true}, l.max_grasps);

  ProbingParams& r = p.probe;
  a(ParamSpec{"probe", "squeeze_force_n", "N", 20, 130, "docs/method.md \"Gripper force\"",
              "Grip force of the squeeze after contact (the Hand-E's force setting)"},
    r.squeeze_force);
  // clang-format on
}

// Every described field within its range, and the cross-field rules (seed_resolution_m >=
// supervoxel_resolution_m, max_radius_m >= min_radius_m, at least one tactile-pose source); throws
// palpate::Error naming method.<section>.<key>, the value and the range.
void validateMethodParams(const MethodParams& params);

// The study file's `method:` block (stored as JSON): sections saliency, poses, pool, selection and
// probe, each a mapping of the keys above; every key optional (the defaults). An unknown section
// or key, a value of the wrong type or out of range throws palpate::Error naming
// method.<section>.<key>.
MethodParams methodParamsFromJson(const nlohmann::json& method);

// The saliency section as the saliency summary writes it ({summary key: value}).
nlohmann::json saliencySummaryJson(const SaliencyParams& params);

// The spec of a described field by its CLI flag or section + key; nullptr when none.
const ParamSpec* findParamByFlag(const std::string& flag);
const ParamSpec* findParam(const std::string& section, const std::string& key);

// Parses a command-line value for `spec`: an integer field takes only whole numbers (no sign
// for counts and seeds, no wrap), every number must lie in the range. Returns "" when `text` is
// valid, else the reason (for CLI11's ->check).
std::string checkParamText(const ParamSpec& spec, const std::string& text, bool integral);

}  // namespace palpate

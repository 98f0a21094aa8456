#include "palpate/study/method_steps.h"

#include <algorithm>
#include <limits>
#include <memory>

#include "palpate/core/error.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/trial_metrics.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/reachability_map.h"

namespace palpate::study {

namespace {
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

hw::ReachParams methodReachParams(double pre_grasp_distance) {
  hw::ReachParams rp;
  rp.pre_grasp_distance = pre_grasp_distance;
  // Two random restarts after the caller's seed and home, 50 Levenberg-Marquardt iterations
  // each: an unreachable pose costs every restart, a reachable one converges in far fewer.
  // Measured on the mug (tests/bench/bench_trial): 305 reachable with 50 or 100 iterations;
  // 12 restarts find 302 where 2 find 297 of 573 candidates, at 3.5x the time. Solutions are
  // still checked by FK against the tolerances, so nothing unreachable is accepted. 2026-12-20,
  // today's capture: 306 of 550 candidates reachable; the reachability map sends 386 to IK and
  // its warm start finds 1 more (BM_PoolReachability).
  rp.ik.random_seeds = 2;
  rp.ik.max_iterations = 50;
  return rp;
}

GraspPool methodPool(const CaptureResult& capture, const MethodParams& method_params,
                     const HandGeometry& hand, double pre_grasp_distance, std::uint64_t seed) {
  ReachabilityFn reach;
  if (method_params.reachability) {
    hw::Gen3Params kin;  // the base frame is the world frame of the simulator
    auto kinematics = std::make_shared<const hw::Gen3Kinematics>(kin);
    const hw::ReachParams rp = methodReachParams(pre_grasp_distance);
    // The reachability map rejects what the arm cannot reach without IK and warm-starts the rest
    // (docs/method.md "Grasp pool"); built once per process, read from the cache folder after the
    // first process.
    auto map = hw::sharedReachabilityMap(*kinematics, hw::ReachabilityMapParams{},
                                         hw::defaultReachabilityCacheDir());
    auto predicate = hw::reachabilityPredicate(kinematics, map, rp);
    reach = reachabilityFromPredicate([predicate](const Pose& base_from_grasp) {
      Grasp g;
      g.frame = base_from_grasp;
      return predicate(g);
    });
  }
  return methodPoolWith(capture, method_params, hand, seed, reach);
}

GraspPool methodPoolWith(const CaptureResult& capture, const MethodParams& method_params,
                         const HandGeometry& hand, std::uint64_t seed,
                         const ReachabilityFn& reachability) {
  if (!capture.cloud) throw InternalError("methodPool: a capture without a cloud");
  PipelineOptions run;
  run.saliency = false;
  run.selection = false;
  run.hand = hand;
  run.reachability = reachability;
  MethodParams method = method_params;
  method.pool.seed = seed;
  return *runTactilePipeline(capture.cloud, method, run).pool;
}

AlgorithmSelection methodSelection(const CaptureResult& capture, const GraspPool& pool,
                                   const MethodParams& method) {
  if (!capture.cloud) throw InternalError("methodSelection: a capture without a cloud");
  PipelineOptions run;
  run.given_pool = &pool;
  const PipelineResult result = runTactilePipeline(capture.cloud, method, run);
  const SaliencyMap& map = *result.saliency;
  const std::vector<TactilePose>& poses = result.tactile_poses;
  AlgorithmSelection out;
  json details = {{"points", map.points},
                  {"regions", map.regions.regions.size()},
                  {"supervoxels", map.supervoxels.supervoxels.size()},
                  {"salient_points", map.salient_points},
                  {"tactile_poses", poses.size()}};  // no timings: a redo must equal it
  if (!result.selection) {
    details["grasps"] = json::array();
    details["note"] = result.selection_note;
    out.details = details;
    return out;
  }
  const Selection& sel = *result.selection;
  json grasps = json::array();
  for (const auto& g : sel.grasps) {
    out.grasp_ids.push_back(g.grasp_id);
    json votes = json::array();
    for (const auto& v : g.votes) {
      votes.push_back({{"tactile_pose", v.tactile_pose_id},
                       {"rank", v.rank},
                       {"distance_m", v.distance},
                       {"phi_rad", v.phi}});
    }
    grasps.push_back({{"id", g.grasp_id}, {"votes", votes}});
  }
  std::size_t empty_poses = 0;
  for (const auto& p : sel.poses) empty_poses += p.candidates == 0;
  details["grasps"] = grasps;
  details["poses_without_candidates"] = empty_poses;
  // n_a before and after the study's cap (method.selection.max_grasps; 0 = none, the paper's).
  details["n_a_before_cap"] = sel.n_a_before_cap;
  details["max_grasps"] = method.selection.max_grasps;
  out.details = details;
  return out;
}

std::vector<MatchMetrics> methodCompare(const std::vector<Grasp>& reference,
                                        const std::vector<ProbeResult>& reference_probes,
                                        const std::vector<Grasp>& compared,
                                        const std::vector<ProbeResult>& compared_probes,
                                        const AnalysisSettings& analysis) {
  if (reference.empty()) throw Error("compare: the reference (human) set is empty");
  std::vector<MatchMetrics> out;
  if (compared.empty()) return out;
  const TrialMetrics tm = computeTrialMetrics(reference, compared);
  // Only probes that ran to the end are tactile data; a faulted one is missing.
  auto usable = [](const std::vector<Grasp>& set, const std::vector<ProbeResult>& probes) {
    std::vector<ProbeObservation> obs;
    for (const auto& p : probes) {
      const bool in_set =
          std::any_of(set.begin(), set.end(), [&](const Grasp& g) { return g.id == p.grasp_id; });
      const bool dup = std::any_of(obs.begin(), obs.end(), [&](const ProbeObservation& o) {
        return o.grasp_id == p.grasp_id;
      });
      if (p.ok && in_set && !dup) obs.push_back(p);
    }
    return obs;
  };
  // Table I needs only the poses; the tactile figures need probes on both sides. When every
  // probe of a set faulted, the tactile figures are missing (NaN, with the reason), not an error.
  const auto reference_obs = usable(reference, reference_probes);
  const auto compared_obs = usable(compared, compared_probes);
  TactileComparison tc;
  if (!reference_obs.empty() && !compared_obs.empty()) {
    TactileComparisonParams tp;  // the protocol names the condition and the participant
    tp.glcm = analysis.glcm;
    tp.descriptor = analysis.descriptor;
    tp.algorithm_label = "compared";
    tp.human_label = "reference";
    tc = compareTactile(tm, reference, compared, reference_obs, compared_obs, tp);
  } else {
    for (const GraspMatch& gm : tm.matches) {
      TactileMatch t;
      t.algorithm_id = gm.algorithm_id;
      t.human_id = gm.human_id;
      t.cosine = t.algorithm_entropy = t.human_entropy = kNaN;
      t.missing_reason = compared_obs.empty() ? "no probe of the compared set ran to the end"
                                              : "no probe of the reference set ran to the end";
      tc.matches.push_back(t);
    }
  }
  auto findProbe = [](const std::vector<ProbeResult>& all, int id) -> const ProbeResult* {
    for (const auto& p : all) {
      if (p.grasp_id == id) return &p;
    }
    return nullptr;
  };
  for (std::size_t i = 0; i < tm.matches.size(); ++i) {
    const GraspMatch& gm = tm.matches[i];
    const TactileMatch& t = tc.matches[i];
    MatchMetrics m;
    m.grasp_id = gm.algorithm_id;
    m.reference_grasp_id = gm.human_id;
    m.position_error_m = gm.position_error;
    m.orientation_error_phi = gm.phi;
    m.orientation_error_geodesic_rad = gm.geodesic;
    m.orientation_error_jaw_symmetric_rad = gm.jaw_symmetric;
    m.cosine_similarity = t.cosine;
    m.entropy_bits = t.algorithm_entropy;
    m.reference_entropy_bits = t.human_entropy;
    m.missing_reason = t.missing_reason;
    const ProbeResult* pc = findProbe(compared_probes, gm.algorithm_id);
    const ProbeResult* pr = findProbe(reference_probes, gm.human_id);
    if (pc && !pc->ok) {
      m.missing_reason = "compared probe faulted: " + pc->fault;
      m.cosine_similarity = m.entropy_bits = kNaN;
    } else if (pr && !pr->ok) {
      m.missing_reason = "reference probe faulted: " + pr->fault;
      m.cosine_similarity = m.reference_entropy_bits = kNaN;
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace palpate::study

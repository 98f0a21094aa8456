#include "palpate/core/grasp_pool.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <unordered_map>

#include <omp.h>

#include <exception>

#include "grasp_candidates.h"
#include "palpate/core/error.h"
#include "palpate/core/pad_footprint.h"
#include "parallel_failure.h"
#include "thinning.h"

namespace palpate {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void require(bool ok, const std::string& field, const std::string& range) {
  if (!ok) throw Error("grasp pool params: " + field + " must be " + range);
}

// Portable seeded permutation (Fisher-Yates on raw mt19937_64 output, so the order does not
// depend on the standard library's distributions).
std::vector<int> shuffledOrder(std::size_t n, std::uint64_t seed) {
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  return order;
}

struct Feasible {
  std::size_t candidate = 0;  // sample slot * orientations + orientation: the tie-breaker
  Grasp grasp;
};

double approachAngle(const Eigen::Vector3d& approach, const Eigen::Vector3d& up) {
  return std::acos(std::clamp(approach.dot(-up), -1.0, 1.0));
}

// Pose bin: position cell, approach direction cell on the sphere, roll cell about the approach.
std::array<std::int64_t, 6> poseBin(const Grasp& g, const PoolParams& p,
                                    const Eigen::Vector3d& up) {
  std::array<std::int64_t, 6> key{};
  const Eigen::Vector3d pos = g.position();
  for (int i = 0; i < 3; ++i)
    key[i] = static_cast<std::int64_t>(std::floor(pos[i] / p.position_bin));
  const Eigen::Vector3d a = g.approach();
  const double polar = std::acos(std::clamp(a.dot(up), -1.0, 1.0));
  const std::int64_t ip = static_cast<std::int64_t>(std::floor(polar / p.angle_bin));
  const double ring = (ip + 0.5) * p.angle_bin;
  const std::int64_t n_az = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(2 * M_PI * std::sin(ring) / p.angle_bin)));
  const Eigen::Vector3d ref_x = up.unitOrthogonal(), ref_y = up.cross(ref_x);
  double az = std::atan2(a.dot(ref_y), a.dot(ref_x));
  if (az < 0) az += 2 * M_PI;
  key[3] = ip;
  key[4] = std::min<std::int64_t>(n_az - 1, static_cast<std::int64_t>(az / (2 * M_PI) * n_az));
  Eigen::Vector3d ref = up.cross(a);
  if (ref.norm() < 1e-6) ref = ref_x.cross(a);
  ref.normalize();
  double roll = std::atan2(ref.cross(g.closing()).dot(a), ref.dot(g.closing()));
  if (roll < 0) roll += 2 * M_PI;
  key[5] = static_cast<std::int64_t>(std::floor(roll / p.angle_bin));
  return key;
}

}  // namespace

ReachabilityFn reachabilityFromPredicate(std::function<bool(const Pose&)> predicate) {
  return [predicate = std::move(predicate)](const Pose& pose) {
    Reachability r;
    r.reachable = predicate(pose);
    return r;
  };
}

void PoolParams::validate() const {
  require(samples > 0, "samples", "> 0");
  require(threads >= 0 && threads <= kMaxPoolThreads, "threads",
          "in [0, " + std::to_string(kMaxPoolThreads) + "] (0 = OpenMP's default)");
  require(voxel >= 0 && voxel <= 0.05, "voxel", "in [0, 0.05] m (0 = off)");
  require(normal_k >= 3, "normal_k", ">= 3");
  require(frame_radius > 0 && frame_radius <= 0.1, "frame_radius", "in (0, 0.1] m");
  require(orientations >= 1 && orientations <= 64, "orientations", "in [1, 64]");
  require(std::isfinite(angle_min) && std::isfinite(angle_step), "angle_min/angle_step",
          "finite (rad)");
  require(finger_placements >= 1 && finger_placements <= 201, "finger_placements", "in [1, 201]");
  require(closing_bin > 0 && closing_bin <= 0.01, "closing_bin", "in (0, 0.01] m");
  require(clearance >= 0 && clearance <= 0.02, "clearance", "in [0, 0.02] m");
  require(min_insertion > 0 && min_insertion <= 0.1, "min_insertion", "in (0, 0.1] m");
  require(approach_distance >= 0 && approach_distance <= 0.5, "approach_distance", "in [0, 0.5] m");
  require(min_closing_points >= 1, "min_closing_points", ">= 1");
  require(friction_cone > 0 && friction_cone < M_PI / 2, "friction_cone", "in (0, pi/2) rad");
  require(contact_distance > 0 && contact_distance <= 0.02, "contact_distance", "in (0, 0.02] m");
  require(min_antipodal_contacts >= 0, "min_antipodal_contacts", ">= 0");
  require(table_clearance >= 0 && max_below_table >= 0, "table_clearance/max_below_table",
          ">= 0 m");
  require(std::isfinite(angle_weight) && angle_weight >= 0 && std::isfinite(config_weight) &&
              config_weight >= 0 && std::isfinite(antipodal_weight) && antipodal_weight >= 0,
          "angle_weight/config_weight/antipodal_weight", ">= 0");
  require(position_bin > 0 && angle_bin > 0, "position_bin/angle_bin", "> 0");
  require(diversity_angle_scale > 0, "diversity_angle_scale", "> 0 rad");
  require(coverage_thinning >= 0 && coverage_thinning <= 0.01, "coverage_thinning",
          "in [0, 0.01] m (0 = every point)");
}

namespace {

// The sample, frame, place and collide stages (docs/method.md "Grasp pool") of one batch: the
// samples order[done, done + batch) x the orientations in parallel; each writes its own slot, so
// the result does not depend on the thread count or the schedule.
std::vector<detail::Candidate> evaluateBatch(const detail::PreparedCloud& cloud,
                                             const detail::PointGrid& grid,
                                             const detail::HandModel& model,
                                             const PoolParams& params,
                                             const std::vector<int>& order, std::size_t done,
                                             std::size_t batch, int threads) {
  const int n_orient = params.orientations;
  std::vector<detail::Candidate> results(batch * static_cast<std::size_t>(n_orient));
  detail::ParallelFailure failure;
#pragma omp parallel num_threads(threads)
  {
    detail::Workspace ws;
#pragma omp for schedule(dynamic, 4)
    for (long b = 0; b < static_cast<long>(batch); ++b) {
      failure.run([&] {
        const int sample = order[done + static_cast<std::size_t>(b)];
        const Eigen::Matrix3d frame = detail::localFrame(cloud, grid, sample, params, ws);
        detail::loadSampleFrame(cloud, sample, frame, model, params, ws);
        for (int o = 0; o < n_orient; ++o) {
          results[static_cast<std::size_t>(b) * n_orient + o] = detail::evaluateCandidate(
              cloud, sample, frame, params.angle_min + o * params.angle_step, model, params, ws);
        }
      });
    }
  }
  failure.rethrow();
  return results;
}

// The batch's feasible candidates appended to `feasible` (numbered from done * orientations);
// each rejected one counted under its reason.
void collectFeasible(const std::vector<detail::Candidate>& results, std::size_t first,
                     const Eigen::Vector3d& up, std::vector<Feasible>& feasible,
                     PoolDiagnostics& diag) {
  for (std::size_t i = 0; i < results.size(); ++i) {
    const detail::Candidate& c = results[i];
    switch (c.reject) {
      case detail::Reject::kNone: {
        Feasible f;
        f.candidate = first + i;
        f.grasp.frame = c.frame;
        f.grasp.width = c.width;
        f.grasp.scores.antipodal = c.antipodal;
        f.grasp.scores.approach_angle = approachAngle(c.frame.linear().col(0), up);
        feasible.push_back(std::move(f));
        break;
      }
      case detail::Reject::kNoPlacement:
        ++diag.no_placement;
        break;
      case detail::Reject::kEmptyClosing:
        ++diag.empty_closing;
        break;
      case detail::Reject::kWidth:
        ++diag.too_wide;
        break;
      case detail::Reject::kCollision:
        ++diag.collision;
        break;
      case detail::Reject::kTable:
        ++diag.table;
        break;
      case detail::Reject::kNoContact:
        ++diag.no_contact;
        break;
      case detail::Reject::kNotAntipodal:
        ++diag.not_antipodal;
        break;
    }
  }
}

// Duplicates: one grasp per pose bin, the lowest geometric cost (approach angle and antipodal
// terms; ties: the first candidate). The winners' indices into `feasible`, ascending.
std::vector<std::size_t> onePerPoseBin(const std::vector<Feasible>& feasible,
                                       const PoolParams& params, const Eigen::Vector3d& up) {
  auto geometricCost = [&params](const Grasp& g) {
    return params.angle_weight * g.scores.approach_angle +
           params.antipodal_weight * (1.0 - g.scores.antipodal);
  };
  std::map<std::array<std::int64_t, 6>, std::size_t> bins;
  for (std::size_t i = 0; i < feasible.size(); ++i) {
    const auto key = poseBin(feasible[i].grasp, params, up);
    auto [it, inserted] = bins.emplace(key, i);
    if (!inserted && geometricCost(feasible[i].grasp) < geometricCost(feasible[it->second].grasp)) {
      it->second = i;
    }
  }
  std::vector<std::size_t> winners;
  for (const auto& kv : bins) winners.push_back(kv.second);
  std::sort(winners.begin(), winners.end());
  return winners;
}

using ReachCache = std::unordered_map<std::size_t, Reachability>;

// Reachability of the winners not yet in the cache (keyed by candidate), in parallel: IK
// dominates the pool's cost when a hook is given.
void checkReachability(const std::vector<std::size_t>& winners,
                       const std::vector<Feasible>& feasible, const ReachabilityFn& reachable,
                       int threads, ReachCache& reach_cache) {
  std::vector<std::size_t> todo;
  std::unordered_map<std::size_t, bool> queued;
  for (std::size_t w : winners) {
    const std::size_t c = feasible[w].candidate;
    if (!reach_cache.count(c) && queued.emplace(c, true).second) todo.push_back(w);
  }
  std::vector<Reachability> results(todo.size());
  detail::ParallelFailure failure;
#pragma omp parallel for schedule(dynamic, 2) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(todo.size()); ++i) {
    failure.run([&] { results[i] = reachable(feasible[todo[i]].grasp.frame); });
  }
  failure.rethrow();
  for (std::size_t i = 0; i < todo.size(); ++i) {
    reach_cache.emplace(feasible[todo[i]].candidate, results[i]);
  }
}

// The rank stage: each winner with its reachability and ranking cost (unreachable ones counted,
// and dropped unless keep_unreachable), in the winners' order.
std::vector<Grasp> rankWinners(const std::vector<std::size_t>& winners,
                               const std::vector<Feasible>& feasible, const PoolParams& params,
                               const ReachabilityFn& reachable, ReachCache& reach_cache,
                               PoolDiagnostics& diag) {
  std::vector<Grasp> kept;
  diag.unreachable = 0;
  for (std::size_t w : winners) {
    Grasp g = feasible[w].grasp;
    if (reachable) {
      auto it = reach_cache.find(feasible[w].candidate);
      if (it == reach_cache.end()) {
        it = reach_cache.emplace(feasible[w].candidate, reachable(g.frame)).first;
      }
      g.reachable = it->second.reachable;
      g.scores.config_distance = it->second.config_distance.value_or(0.0);
      if (!g.reachable) {
        ++diag.unreachable;
        if (!params.keep_unreachable) continue;
      }
    }
    g.scores.score = params.angle_weight * g.scores.approach_angle +
                     params.config_weight * g.scores.config_distance +
                     params.antipodal_weight * (1.0 - g.scores.antipodal);
    kept.push_back(g);
  }
  return kept;
}

// Farthest-point selection of max_grasps from the best grasp: each next pick is the grasp
// farthest (in position + rotation) from those already picked; ties go to the better-ranked one.
// `kept` is ranked; the picks keep their order.
std::vector<Grasp> diverseCut(const std::vector<Grasp>& kept, const PoolParams& params) {
  std::vector<Eigen::Quaterniond> quats;
  for (const Grasp& g : kept) quats.push_back(g.quaternion());
  auto distance = [&](std::size_t a, std::size_t b) {
    const double dq = std::abs(quats[a].dot(quats[b]));
    const double angle = 2.0 * std::acos(std::min(1.0, dq));
    return (kept[a].position() - kept[b].position()).norm() / 0.01 +
           angle / params.diversity_angle_scale;
  };
  std::vector<double> dist(kept.size(), std::numeric_limits<double>::infinity());
  std::vector<char> picked(kept.size(), 0);
  std::vector<std::size_t> chosen;
  std::size_t next = 0;
  while (chosen.size() < params.max_grasps) {
    picked[next] = 1;
    chosen.push_back(next);
    std::size_t far = 0;
    double far_d = -1;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      if (picked[i]) continue;
      dist[i] = std::min(dist[i], distance(i, next));
      if (dist[i] > far_d) {
        far_d = dist[i];
        far = i;
      }
    }
    next = far;
  }
  std::sort(chosen.begin(), chosen.end());
  std::vector<Grasp> cut;
  for (std::size_t i : chosen) cut.push_back(kept[i]);
  return cut;
}

// Expected pad coverage of each grasp on the input cloud, thinned first when it is oversampled
// (docs/method.md "Adaptive density"); each grasp writes its own slot. Returns the number of
// points measured on: the thinned cloud's, or `unthinned` (the input's finite points).
std::size_t measureCoverage(const Cloud& object, const HandGeometry& hand, const PoolParams& params,
                            int threads, std::size_t unthinned, std::vector<Grasp>& grasps) {
  const detail::Thinning thin = params.coverage_thinning > 0 && !grasps.empty()
                                    ? detail::thinToCubes(object, params.coverage_thinning)
                                    : detail::Thinning{};
  const Cloud& measured = thin.reduced ? thin.cloud : object;
  const std::vector<PadFootprint> pads = padFootprints(measured, grasps, hand, threads);
  for (std::size_t i = 0; i < grasps.size(); ++i) grasps[i].scores.pad_coverage = pads[i].coverage;
  return thin.reduced ? thin.cloud.size() : unthinned;
}

}  // namespace

GraspPool generateGraspPool(const Cloud& object, const HandGeometry& hand, const PoolParams& params,
                            const ReachabilityFn& reachable, PoolDiagnostics* diagnostics) {
  const auto t0 = Clock::now();
  params.validate();
  hand.validate();
  PoolDiagnostics diag;
  const detail::PreparedCloud cloud = detail::prepareCloud(object, params);
  const detail::PointGrid grid(cloud, params.frame_radius);
  const detail::HandModel model(hand);
  diag.cloud_points = cloud.finite_input;
  diag.voxels = cloud.size();
  diag.normals_computed = cloud.normals_computed;
  diag.prepare_ms = msSince(t0);
  const Eigen::Vector3d up = params.table_plane.head<3>().normalized();

  const std::vector<int> order = shuffledOrder(cloud.size(), params.seed);
  const std::size_t max_samples =
      params.max_samples == 0 ? cloud.size() : std::min(params.max_samples, cloud.size());
  const int n_orient = params.orientations;
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();

  // Batches of samples until min_grasps survive the duplicates and reachability (or the samples
  // run out).
  std::vector<Feasible> feasible;
  ReachCache reach_cache;
  std::vector<Grasp> kept;
  std::size_t done = 0;
  double cand_ms = 0, rank_ms = 0;
  while (done < max_samples) {
    const auto tc = Clock::now();
    const std::size_t batch = std::min(params.samples, max_samples - done);
    collectFeasible(evaluateBatch(cloud, grid, model, params, order, done, batch, threads),
                    done * n_orient, up, feasible, diag);
    done += batch;
    ++diag.batches;
    cand_ms += msSince(tc);

    // Reachability comes after the duplicates, on the survivors only.
    const auto tr = Clock::now();
    const std::vector<std::size_t> winners = onePerPoseBin(feasible, params, up);
    diag.duplicates = feasible.size() - winners.size();
    if (reachable) checkReachability(winners, feasible, reachable, threads, reach_cache);
    kept = rankWinners(winners, feasible, params, reachable, reach_cache, diag);
    rank_ms += msSince(tr);
    if (kept.size() >= params.min_grasps) break;
  }

  const auto tcut = Clock::now();
  std::stable_sort(kept.begin(), kept.end(), [](const Grasp& a, const Grasp& b) {
    if (a.reachable != b.reachable) return a.reachable;
    return a.scores.score < b.scores.score;
  });
  if (params.max_grasps > 0 && kept.size() > params.max_grasps) {
    std::vector<Grasp> cut = diverseCut(kept, params);
    diag.cut = kept.size() - cut.size();
    kept = std::move(cut);
  }
  rank_ms += msSince(tcut);

  GraspPool pool;
  pool.grasps = std::move(kept);
  for (std::size_t i = 0; i < pool.grasps.size(); ++i) {
    pool.grasps[i].id = static_cast<int>(i);
    pool.grasps[i].source = GraspSource::kPool;
  }
  const auto tcov = Clock::now();
  diag.coverage_points =
      measureCoverage(object, hand, params, threads, cloud.finite_input, pool.grasps);
  diag.coverage_ms = msSince(tcov);
  pool.stats.sampled = done * static_cast<std::size_t>(n_orient);
  pool.stats.feasible = feasible.size();  // collision, width, table and antipodal checks passed
  pool.stats.kept = pool.grasps.size();
  pool.stats.time_ms = msSince(t0);
  diag.candidates_ms = cand_ms;
  diag.ranking_ms = rank_ms;
  if (diagnostics) *diagnostics = diag;
  return pool;
}

}  // namespace palpate

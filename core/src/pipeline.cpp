#include "palpate/core/pipeline.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "palpate/core/error.h"
#include "palpate/core/tactile_poses.h"

namespace palpate {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The cloud moved along z so that its lowest finite point is on z = 0.
CloudPtr restOnTable(const Cloud& cloud) {
  float zmin = std::numeric_limits<float>::infinity();
  for (const PointT& p : cloud)
    if (std::isfinite(p.z)) zmin = std::min(zmin, p.z);
  auto shifted = std::make_shared<Cloud>(cloud);
  for (PointT& p : *shifted) p.z -= zmin;
  return shifted;
}

}  // namespace

PipelineResult runTactilePipeline(const CloudPtr& cloud, const MethodParams& params,
                                  const PipelineOptions& options) {
  if (!cloud) throw InternalError("runTactilePipeline: no cloud");
  validateMethodParams(params);
  const auto start = Clock::now();
  const auto stage = [&options](const char* name) {
    if (options.progress) options.progress(name);
  };
  PipelineResult r;
  r.object = cloud;
  PoolParams pool_params = params.pool;

  if (options.scene) {
    stage("scene");
    const auto t0 = Clock::now();
    r.scene = prepareScene(*cloud, *options.scene);
    r.timings.scene = msSince(t0);
    if (r.scene->objects.empty() || r.scene->object_of_interest < 0) {
      throw Error("no object found above the table in " + options.input_name +
                  "; check the capture, or run `palpate segment` to see the scene");
    }
    r.object = r.scene->objects[r.scene->object_of_interest].cloud;
    pool_params.table_plane = r.scene->table_plane;
  } else if (options.rest_on_table) {
    r.object = restOnTable(*cloud);
  }
  const Cloud& object = *r.object;

  if (options.tactile_poses) {
    r.tactile_poses = *options.tactile_poses;
  } else if (options.saliency) {
    stage("saliency");
    auto t0 = Clock::now();
    r.saliency = std::make_shared<const SaliencyMap>(computeSaliency(object, params.saliency));
    r.timings.saliency = msSince(t0);
    stage("tactile poses");
    t0 = Clock::now();
    r.tactile_poses = tactilePoses(object, *r.saliency, params.poses);
    r.timings.poses = msSince(t0);
  }

  if (options.given_pool) {
    r.pool = *options.given_pool;
  } else if (options.pool) {
    stage("pool");
    const auto t0 = Clock::now();
    r.pool = generateGraspPool(object, options.hand, pool_params, options.reachability,
                               &r.pool_diagnostics);
    r.timings.pool = msSince(t0);
  }

  if (options.selection) {
    if (!r.pool) throw InternalError("runTactilePipeline: selection without a pool");
    if (r.tactile_poses.empty()) {
      r.selection_note = "no tactile pose on this cloud";
    } else if (r.pool->grasps.empty()) {
      r.selection_note = "the pool is empty";
    } else {
      stage("selection");
      const auto t0 = Clock::now();
      r.selection = selectTactileGrasps(r.tactile_poses, *r.pool, params.selection);
      r.timings.selection = msSince(t0);
    }
  }
  r.timings.total = msSince(start);
  return r;
}

}  // namespace palpate

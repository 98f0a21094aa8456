#pragma once

// The method as one function (docs/architecture.md "The pipeline"): scene -> saliency map ->
// tactile poses -> grasp pool -> selection, each stage optional, with per-stage timings. Every
// client (the CLI commands, the study's backends, the GUI) runs the method through it; the stage
// functions (prepareScene, computeSaliency, tactilePoses, generateGraspPool,
// selectTactileGrasps) stay public for tests and tools that need one stage.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palpate/core/grasp_pool.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/method_params.h"
#include "palpate/core/saliency.h"
#include "palpate/core/scene.h"
#include "palpate/core/selection.h"
#include "palpate/core/types.h"

namespace palpate {

struct PipelineOptions {
  // The input is a capture: segment it (prepareScene) and run the method on its object of
  // interest; the pool's table plane is then the scene's. Throws palpate::Error naming
  // `input_name` when the scene has no object.
  std::optional<ScenePrep> scene;
  // Object clouds not in a base frame: shift the cloud so that its lowest point is on z = 0.
  bool rest_on_table = false;

  bool saliency = true;   // saliency map and tactile poses (unless `tactile_poses` is given)
  bool pool = true;       // generate the pool (unless `given_pool` is set)
  bool selection = true;  // the algorithm's selection; needs tactile poses and a pool

  // Inputs computed elsewhere (files, a store): used instead of running the stage.
  const std::vector<TactilePose>* tactile_poses = nullptr;
  const GraspPool* given_pool = nullptr;

  HandGeometry hand;            // the gripper the pool is planned for (Robotiq Hand-E by default)
  ReachabilityFn reachability;  // the arm's IK filter for the pool; empty = everything reachable
  // Called before each stage that runs, with its name ("scene", "saliency", "tactile poses",
  // "pool", "selection"): a progress sink, and where a failure happened when a stage throws.
  std::function<void(const char* stage)> progress;
  std::string input_name = "the input";  // for messages
};

struct PipelineTimings {  // wall time per stage (ms); 0 for a stage that did not run
  double scene = 0, saliency = 0, poses = 0, pool = 0, selection = 0, total = 0;
};

struct PipelineResult {
  std::optional<Scene> scene;  // with PipelineOptions::scene
  CloudPtr object;             // the cloud the stages ran on (the scene's object, or the input)
  std::shared_ptr<const SaliencyMap> saliency;  // with PipelineOptions::saliency
  std::vector<TactilePose> tactile_poses;       // computed or given
  std::optional<GraspPool> pool;                // generated or given
  PoolDiagnostics pool_diagnostics;             // when generated
  // The algorithm's set. Empty (with `selection_note` saying why) when there is no tactile pose
  // or the pool is empty: that is an outcome, not an error.
  std::optional<Selection> selection;
  std::string selection_note;
  PipelineTimings timings;
};

// The selection's input checks (selection.cpp), for a caller that got no selection and must fail
// as selectTactileGrasps would: throws palpate::Error for no tactile pose, an empty pool,
// per_pose < 1 or a bad radius, saying what to compute first.
void checkSelectionInputs(const std::vector<TactilePose>& poses, const GraspPool& pool,
                          const SelectionParams& params);

// Runs the asked stages on `cloud` with `params` (validated first: palpate::Error names
// method.<section>.<key>). Deterministic for given inputs; throws what the stages throw.
PipelineResult runTactilePipeline(const CloudPtr& cloud, const MethodParams& params,
                                  const PipelineOptions& options = {});

}  // namespace palpate

#pragma once

// The paper's method on a captured object (docs/architecture.md "Data flow of one trial"), the
// same for every backend that runs it on a cloud of its own (the simulated robot's camera, the
// Kinova wrist camera): the grasp pool with Gen3 reachability, the algorithm's selection, and the
// comparison of two probed grasp sets. Devices are not involved: these are core's pipeline and
// metrics with the study's parameters.

#include <cstdint>
#include <vector>

#include "palpate/core/hand_geometry.h"
#include "palpate/core/method_params.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/study/analysis_settings.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

// The IK parameters of the pool's reachability: the pre-grasp `pre_grasp_distance` m back, two
// random restarts, 50 iterations each (the measurements are in method_steps.cpp).
hw::ReachParams methodReachParams(double pre_grasp_distance);

// The grasp pool on capture.cloud (base frame) with `seed`; with method.reachability, only grasps
// the Gen3 reaches (and its pre-grasp, `pre_grasp_distance` m back along the approach).
GraspPool methodPool(const CaptureResult& capture, const MethodParams& method,
                     const HandGeometry& hand, double pre_grasp_distance, std::uint64_t seed);
// The same pool with a reachability hook of the caller's (empty = everything reachable), e.g. to
// compare the map against exact IK alone on the same candidates (tests, benchmarks).
GraspPool methodPoolWith(const CaptureResult& capture, const MethodParams& method,
                         const HandGeometry& hand, std::uint64_t seed,
                         const ReachabilityFn& reachability);

// Saliency -> tactile poses -> selection on `pool`; the details are deterministic (no timings).
AlgorithmSelection methodSelection(const CaptureResult& capture, const GraspPool& pool,
                                   const MethodParams& method);

// TrialBackend::compare with core's computeTrialMetrics and compareTactile, measured with the
// study's analysis settings (GLCM, descriptor): a faulted probe's tactile figures are missing
// (NaN) with the reason.
std::vector<MatchMetrics> methodCompare(const std::vector<Grasp>& reference,
                                        const std::vector<ProbeResult>& reference_probes,
                                        const std::vector<Grasp>& compared,
                                        const std::vector<ProbeResult>& compared_probes,
                                        const AnalysisSettings& analysis = {});

}  // namespace palpate::study

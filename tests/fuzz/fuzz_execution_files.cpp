// Fuzz target: the external runner's files (core file_formats.h readProbeFile /
// readExecutionPlan), the files a lab's own program writes and Palpate imports.
//
// Input: byte 0 chooses a probe file (even) or plan.json (odd); the rest is the file's content. A
// palpate::Error is a correct answer. What is accepted must be what the format promises (10 x 18
// finite frames with timestamps that do not decrease, a known outcome, finite poses, nothing
// nested deeper than kJsonMaxDepth) and must survive a write -> read round trip unchanged. The
// seeds include depth bombs and keys given twice (tests/fuzz/make_corpus.py).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"

namespace {

// Nesting depth of a parsed value (bounded by the reader, so the recursion is too).
int depthOf(const nlohmann::json& j) {
  int d = 0;
  if (j.is_structured()) {
    for (const auto& v : j) d = std::max(d, depthOf(v));
    ++d;
  }
  return d;
}

void checkProbe(const std::string& path) {
  palpate::ProbeFile p;
  try {
    p = palpate::readProbeFile(path, std::nullopt);
  } catch (const palpate::Error&) {
    return;
  }
  const palpate::ProbeObservation& o = p.observation;
  // The device field sits one level below the file's top object.
  if (depthOf(p.device) >= palpate::kJsonMaxDepth) __builtin_trap();
  if (!std::isfinite(o.width_m) || o.width_m < 0 || o.width_m > 1) __builtin_trap();
  if (!o.ok && (o.fault.empty() || o.fault_step.empty())) __builtin_trap();
  for (const auto& frames : p.frames) {
    double last = -INFINITY;
    for (const palpate::PadFrame& f : frames) {
      if (f.pressure_kpa.rows() != 10 || f.pressure_kpa.cols() != 18) __builtin_trap();
      if (!f.pressure_kpa.allFinite() || !std::isfinite(f.t_s) || f.t_s < last) __builtin_trap();
      last = f.t_s;
    }
    if (o.ok && frames.empty()) __builtin_trap();
  }
  const std::string again = (palpate::fuzz::scratchDir() / "again_probe.json").string();
  palpate::writeProbeFile(again, p);
  const palpate::ProbeFile back = palpate::readProbeFile(again, p.trial_id);
  if (back.observation.grasp_id != o.grasp_id || back.observation.ok != o.ok ||
      back.frames[0].size() != p.frames[0].size() || back.frames[1].size() != p.frames[1].size() ||
      back.device != p.device) {
    __builtin_trap();
  }
}

void checkPlan(const std::string& path) {
  palpate::ExecutionPlan plan;
  try {
    plan = palpate::readExecutionPlan(path);
  } catch (const palpate::Error&) {
    return;
  }
  for (const palpate::PlannedGrasp& g : plan.grasps) {
    if (!g.base_from_grasp.matrix().allFinite() || !g.base_from_pre_grasp.matrix().allFinite() ||
        !g.base_from_retreat.matrix().allFinite() || !std::isfinite(g.width_m)) {
      __builtin_trap();
    }
  }
  const std::string again = (palpate::fuzz::scratchDir() / "again_plan.json").string();
  palpate::writeExecutionPlan(again, plan);
  const palpate::ExecutionPlan back = palpate::readExecutionPlan(again);
  if (back.grasps.size() != plan.grasps.size() || back.trial_key != plan.trial_key) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool plan = data[0] & 1;
  const std::string path =
      palpate::fuzz::writeScratch(plan ? "plan.json" : "probe_1.json", data + 1, size - 1);
  if (plan) {
    checkPlan(path);
  } else {
    checkProbe(path);
  }
  return 0;
}

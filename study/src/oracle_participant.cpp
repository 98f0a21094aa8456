#include "palpate/study/oracle_participant.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <tuple>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/glcm.h"
#include "palpate/core/tactile_data.h"
#include "palpate/study/analysis_settings.h"

namespace palpate::study {

OracleProbe oracleFigures(const ProbeResult& probe, double taxel_area_m2, const GlcmParams& glcm) {
  PALPATE_CHECK(taxel_area_m2 > 0, "oracle figures: the taxel area must be > 0");
  OracleProbe o;
  o.grasp_id = probe.grasp_id;
  o.ok = probe.ok;
  o.fault = probe.fault;
  int touched = 0;
  for (int k = 0; k < 2; ++k) {
    o.contact_taxels[k] = static_cast<int>(probe.pads[k].contact_points.size());
    touched += o.contact_taxels[k];
  }
  o.contact_area_m2 = touched * taxel_area_m2;
  if (!probe.ok) return o;
  double sum = 0;
  int finite = 0;
  for (int k = 0; k < 2; ++k) {
    o.pad_entropy_bits[k] = tactileImageEntropy(probe.pads[k].pressure_kpa, glcm);
    if (std::isfinite(o.pad_entropy_bits[k])) {
      sum += o.pad_entropy_bits[k];
      ++finite;
    }
  }
  if (finite > 0) o.entropy_bits = sum / finite;
  return o;
}

std::vector<int> rankByInformativeness(const std::vector<OracleProbe>& probes) {
  std::vector<const OracleProbe*> usable;
  for (const auto& p : probes) {
    if (p.ok && std::isfinite(p.entropy_bits)) usable.push_back(&p);
  }
  std::sort(usable.begin(), usable.end(), [](const OracleProbe* a, const OracleProbe* b) {
    return std::make_tuple(-a->entropy_bits, -a->contact_area_m2, a->grasp_id) <
           std::make_tuple(-b->entropy_bits, -b->contact_area_m2, b->grasp_id);
  });
  std::vector<int> ids;
  for (const OracleProbe* p : usable) ids.push_back(p->grasp_id);
  return ids;
}

std::vector<int> oraclePicks(const std::vector<OracleProbe>& probes, const GraspPool& pool,
                             int n_a) {
  std::set<int> reachable;
  for (const Grasp& g : pool.grasps) {
    if (g.reachable) reachable.insert(g.id);
  }
  std::vector<int> picks;
  for (int id : rankByInformativeness(probes)) {
    if (static_cast<int>(picks.size()) >= n_a) break;
    if (reachable.count(id)) picks.push_back(id);
  }
  return picks;
}

OracleParticipant::OracleParticipant(SessionStore& store, TrialBackend& backend)
    : store_(store),
      backend_(backend),
      glcm_(analysisSettingsFromJson(store.definition().analysis).glcm) {
  if (backend_.name() != "sim") {
    throw Error(
        "participant 'scripted:oracle' probes the whole pool and needs the simulated "
        "robot, not the '" +
        backend_.name() + "' backend; run with --backend sim");
  }
}

std::vector<OracleProbe> OracleParticipant::probePool(const TrialRow& t, const GraspPool& pool) {
  std::vector<OracleProbe> stored = store_.oracleProbes(t.id);
  if (!stored.empty()) return stored;
  const auto cap = store_.currentCapture(t.id);
  PALPATE_CHECK(cap.has_value(), "oracle: trial " << t.id << " has no capture");
  CaptureResult capture;
  capture.cloud = loadCloud(cap->file).cloud;
  capture.base_from_camera = cap->base_from_camera;
  capture.source = cap->source;
  // The taxel area of the pads the study's probes record (10 x 18 over 55 x 30 mm).
  const PadGeometry pad;
  const double area = pad.pitchX() * pad.pitchY();
  std::vector<OracleProbe> out;
  std::vector<ProbeResult> observations;  // kept with the figures: a sweep re-measures them
  for (const Grasp& g : pool.grasps) {
    // The execution step's seed for this grasp: the oracle's probe equals the executed one.
    ProbeResult r =
        backend_.probe(capture, g, deriveSeed(t.seed, {40, static_cast<std::uint64_t>(g.id)}));
    r.grasp_id = g.id;
    out.push_back(oracleFigures(r, area, glcm_));
    observations.push_back(std::move(r));
  }
  store_.commitOracleProbes(t.id, out, observations);
  return out;
}

SubjectAction OracleParticipant::next(const SubjectView& view) {
  PALPATE_CHECK(view.trial && view.pool, "oracle participant without a trial view");
  auto it = picks_.find(view.trial->id);
  if (it == picks_.end()) {
    const std::vector<OracleProbe> probes = probePool(*view.trial, *view.pool);
    it = picks_.emplace(view.trial->id, oraclePicks(probes, *view.pool, view.n_a)).first;
  }
  // Replayed from the number of actions already committed (after a crash too). Fewer usable
  // grasps than n_a: the confirmation fails with the engine's own clear error.
  SubjectAction a;
  if (view.actions < it->second.size()) {
    a.kind = SubjectAction::Kind::kSelect;
    a.grasp_id = it->second[view.actions];
  } else {
    a.kind = SubjectAction::Kind::kConfirm;
  }
  return a;
}

}  // namespace palpate::study

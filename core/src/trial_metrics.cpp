#include "palpate/core/trial_metrics.h"

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "palpate/core/error.h"
#include "palpate/core/rotation_metrics.h"

namespace palpate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void checkSet(const std::vector<Grasp>& grasps, const char* name) {
  if (grasps.empty()) {
    throw Error(std::string("trial metrics: the ") + name +
                " grasp set is empty; both sets need at least one grasp");
  }
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    checkPose(grasps[i].frame, std::string("trial metrics: ") + name + " grasp " +
                                   std::to_string(grasps[i].id) + " (index " + std::to_string(i) +
                                   ")");
  }
}

}  // namespace

TrialMetrics computeTrialMetrics(const std::vector<Grasp>& human,
                                 const std::vector<Grasp>& algorithm,
                                 const TrialMetricsParams& params) {
  if (!(params.tie_tolerance >= 0.0 && std::isfinite(params.tie_tolerance))) {
    throw Error("trial metrics: tie_tolerance must be a finite number of metres >= 0");
  }
  checkSet(human, "human");
  checkSet(algorithm, "algorithm");
  TrialMetrics m;
  m.matches.reserve(algorithm.size());
  // Sets hold a few dozen grasps at most: an exhaustive nearest-neighbour search is exact and
  // makes the tie rule explicit.
  for (std::size_t a = 0; a < algorithm.size(); ++a) {
    const Grasp& g = algorithm[a];
    double best = std::numeric_limits<double>::infinity();
    for (const Grasp& h : human) best = std::min(best, (h.position() - g.position()).norm());
    GraspMatch match;
    double best_phi = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < human.size(); ++k) {
      const double dist = (human[k].position() - g.position()).norm();
      if (dist > best + params.tie_tolerance) continue;
      const OrientationDistance od = orientationDistance(g.frame, human[k].frame);
      if (od.phi < best_phi) {  // strict: the first in order wins an exact tie
        best_phi = od.phi;
        match.algorithm_id = g.id;
        match.human_id = human[k].id;
        match.algorithm_index = a;
        match.human_index = k;
        match.position_error = dist;
        match.phi = od.phi;
        match.geodesic = od.geodesic;
        match.jaw_symmetric = od.jaw_symmetric;
      }
    }
    PALPATE_CHECK(std::isfinite(best_phi), "trial metrics: no nearest human grasp found");
    m.matches.push_back(match);
  }
  for (const GraspMatch& x : m.matches) {
    m.position_error_m += x.position_error;
    m.orientation_error_phi += x.phi;
    m.orientation_error_geodesic += x.geodesic;
    m.orientation_error_jaw_symmetric += x.jaw_symmetric;
  }
  const double n = static_cast<double>(m.matches.size());
  m.position_error_m /= n;
  m.orientation_error_phi /= n;
  m.orientation_error_geodesic /= n;
  m.orientation_error_jaw_symmetric /= n;
  return m;
}

namespace {

// Index of each grasp's probe (or -1), checking ids.
std::vector<long> probeIndex(const std::vector<Grasp>& grasps,
                             const std::vector<ProbeObservation>& probes, const char* name) {
  std::map<int, std::size_t> by_id;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!by_id.emplace(probes[i].grasp_id, i).second) {
      throw Error(std::string("tactile comparison: two ") + name + " probes for grasp " +
                  std::to_string(probes[i].grasp_id) + "; pass one probe per grasp");
    }
  }
  std::set<int> ids;
  for (const Grasp& g : grasps) ids.insert(g.id);
  for (const auto& [id, i] : by_id) {
    if (!ids.count(id)) {
      throw Error(std::string("tactile comparison: a ") + name + " probe is for grasp " +
                  std::to_string(id) + ", which is not in the " + name + " set");
    }
  }
  std::vector<long> index(grasps.size(), -1);
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    auto it = by_id.find(grasps[k].id);
    if (it != by_id.end()) index[k] = static_cast<long>(it->second);
  }
  return index;
}

std::string faultReason(const ProbeObservation& probe) {
  return "probe faulted" + (probe.fault_step.empty() ? "" : " at " + probe.fault_step) +
         (probe.fault.empty() ? "" : ": " + probe.fault);
}

std::vector<ProbeFigures> figures(const std::vector<Grasp>& grasps,
                                  const std::vector<ProbeObservation>& probes,
                                  const std::vector<long>& index,
                                  const std::vector<TactileDescriptor>& descriptors,
                                  const TactileComparisonParams& params) {
  std::vector<ProbeFigures> out(grasps.size());
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    ProbeFigures& f = out[k];
    f.grasp_id = grasps[k].id;
    if (index[k] < 0) {
      f.missing_reason = "not probed";
      f.entropy.pads = {kNaN, kNaN};
      f.entropy.probe = kNaN;
      continue;
    }
    f.probed = true;
    const ProbeObservation& probe = probes[static_cast<std::size_t>(index[k])];
    if (!probe.ok) {  // a faulted probe's pads are no tactile data
      f.missing_reason = faultReason(probe);
      f.entropy.pads = {kNaN, kNaN};
      f.entropy.probe = kNaN;
      continue;
    }
    const TactileDescriptor& d = descriptors[static_cast<std::size_t>(index[k])];
    f.descriptor = d.valid();
    f.missing_reason = d.missing_reason;
    f.entropy = probeEntropy(probes[static_cast<std::size_t>(index[k])], params.glcm,
                             params.descriptor.fit.pad);
  }
  return out;
}

}  // namespace

TactileComparison compareTactile(const TrialMetrics& metrics, const std::vector<Grasp>& human,
                                 const std::vector<Grasp>& algorithm,
                                 const std::vector<ProbeObservation>& human_probes,
                                 const std::vector<ProbeObservation>& algorithm_probes,
                                 const TactileComparisonParams& params) {
  if (human_probes.empty() && algorithm_probes.empty()) {
    throw Error("tactile comparison: no probes given; execute the grasps and record them first");
  }
  const std::vector<long> hi = probeIndex(human, human_probes, "human");
  const std::vector<long> ai = probeIndex(algorithm, algorithm_probes, "algorithm");
  const auto hd = computeTactileDescriptors(human_probes, params.descriptor);
  const auto ad = computeTactileDescriptors(algorithm_probes, params.descriptor);

  TactileComparison c;
  c.human_probes = figures(human, human_probes, hi, hd, params);
  c.algorithm_probes = figures(algorithm, algorithm_probes, ai, ad, params);

  std::vector<double> cosines, paired_a, paired_h;
  for (const GraspMatch& m : metrics.matches) {
    if (m.algorithm_index >= algorithm.size() || m.human_index >= human.size() ||
        algorithm[m.algorithm_index].id != m.algorithm_id ||
        human[m.human_index].id != m.human_id) {
      throw Error(
          "tactile comparison: the trial metrics were computed on other grasp sets; "
          "pass the same human and algorithm sets");
    }
    TactileMatch t;
    t.algorithm_id = m.algorithm_id;
    t.human_id = m.human_id;
    t.algorithm_entropy = c.algorithm_probes[m.algorithm_index].entropy.probe;
    t.human_entropy = c.human_probes[m.human_index].entropy.probe;
    const long a = ai[m.algorithm_index], h = hi[m.human_index];
    if (a < 0 || h < 0) {
      t.cosine = kNaN;
      t.missing_reason =
          (a < 0 ? params.algorithm_label : params.human_label) + " grasp not probed";
    } else if (!algorithm_probes[a].ok || !human_probes[h].ok) {
      t.cosine = kNaN;
      t.missing_reason = !algorithm_probes[a].ok
                             ? params.algorithm_label + " " + faultReason(algorithm_probes[a])
                             : params.human_label + " " + faultReason(human_probes[h]);
    } else if (!ad[a].valid() || !hd[h].valid()) {
      t.cosine = kNaN;
      t.missing_reason = !ad[a].valid() ? params.algorithm_label + " probe: " + ad[a].missing_reason
                                        : params.human_label + " probe: " + hd[h].missing_reason;
    } else {
      t.cosine = cosineSimilarity(ad[a].values, hd[h].values);
    }
    cosines.push_back(t.cosine);
    paired_a.push_back(t.algorithm_entropy);
    paired_h.push_back(t.human_entropy);
    c.matches.push_back(t);
  }
  c.cosine = summarize(cosines);
  std::vector<double> ea, eh;
  for (const auto& f : c.algorithm_probes) ea.push_back(f.entropy.probe);
  for (const auto& f : c.human_probes) eh.push_back(f.entropy.probe);
  c.algorithm_entropy = summarize(ea);
  c.human_entropy = summarize(eh);
  c.entropy_test = wilcoxonSignedRank(paired_a, paired_h, params.wilcoxon);
  return c;
}

}  // namespace palpate

// palpate compare --human H.json --algorithm A.json [--probes DIR]: the paper's comparison of the
// algorithm's grasps with the human's (IV): the Table I row and, with probes, Fig. 7's figures.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/error.h"
#include "palpate/core/statistics.h"
#include "palpate/core/tactile_data.h"
#include "palpate/core/trial_metrics.h"
#include "palpate/core/version.h"
#include "palpate/hardware/probe.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kRadToDeg = 57.29577951308232;

// Probes: DIR/human/*.json and DIR/algorithm/*.json, one probe file per probe (file_formats.h, as
// `palpate probe` or a lab's runner writes them), read in file-name order; each pad's observation
// is derived from its frames with the default tactile model (hw::observationOf).
std::vector<ProbeObservation> loadProbes(const fs::path& dir) {
  std::vector<ProbeObservation> probes;
  if (!fs::is_directory(dir)) return probes;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    // summary.json is the run's index that `palpate probe` writes beside its probe files.
    if (e.is_regular_file() && e.path().extension() == ".json" &&
        e.path().filename() != "summary.json") {
      files.push_back(e.path());
    }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    probes.push_back(hw::observationOf(readProbeFile(f.string(), std::nullopt), hw::ProbeParams{}));
  }
  return probes;
}

// --- Output --------------------------------------------------------------------------------------

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json summaryJson(const Summary& s, const Interval* ci) {
  json j = {{"mean", number(s.mean)},
            {"standard_error", number(s.standard_error)},
            {"n", s.n},
            {"missing", s.missing}};
  if (ci) j["bootstrap_95"] = {number(ci->lower), number(ci->upper)};
  return j;
}

std::string meanSe(const Summary& s, int precision) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision);
  if (s.n == 0) return "n/a";
  os << s.mean;
  if (std::isfinite(s.standard_error)) os << " +- " << s.standard_error;
  os << " (n = " << s.n;
  if (s.missing) os << ", " << s.missing << " missing";
  os << ")";
  return os.str();
}

struct CompareOptions {
  std::string human;
  std::string algorithm;
  std::string pool;
  std::string probes;
  std::string out;
  std::uint64_t seed = 1;
};

void runCompare(const CompareOptions& o) {
  const std::vector<Grasp> human = loadGraspSet(o.human, o.pool, "human grasp");
  const std::vector<Grasp> algorithm = loadGraspSet(o.algorithm, o.pool, "algorithm grasp");
  if (human.size() != algorithm.size()) {
    throw Error("the human file '" + o.human + "' holds " + std::to_string(human.size()) +
                " grasps and the algorithm's '" + o.algorithm +
                "' n_a = " + std::to_string(algorithm.size()) +
                "; the subject picks exactly n_a grasps (paper IV): compare sets of one size");
  }
  const TrialMetrics m = computeTrialMetrics(human, algorithm);

  std::cout << std::fixed << "compare: " << algorithm.size() << " algorithm vs " << human.size()
            << " human grasps: position error " << std::setprecision(4) << m.position_error_m
            << " m, orientation error phi " << std::setprecision(3) << m.orientation_error_phi
            << " rad (" << std::setprecision(1) << m.orientation_error_phi * kRadToDeg
            << " deg), geodesic " << std::setprecision(3) << m.orientation_error_geodesic
            << " rad (" << std::setprecision(1) << m.orientation_error_geodesic * kRadToDeg
            << " deg)\n";
  std::cout << "table1: n_a=" << algorithm.size() << std::setprecision(6)
            << " position_error_m=" << m.position_error_m
            << " orientation_error_phi=" << m.orientation_error_phi
            << " orientation_error_geodesic_rad=" << m.orientation_error_geodesic
            << " orientation_error_jaw_symmetric_rad=" << m.orientation_error_jaw_symmetric << "\n";

  json matches = json::array();
  for (const GraspMatch& x : m.matches) {
    matches.push_back({{"algorithm_id", x.algorithm_id},
                       {"human_id", x.human_id},
                       {"position_error_m", x.position_error},
                       {"orientation_error_phi_rad", x.phi},
                       {"orientation_error_geodesic_rad", x.geodesic},
                       {"orientation_error_jaw_symmetric_rad", x.jaw_symmetric}});
  }
  json result = {{"software_version", kVersion},
                 {"human_file", o.human},
                 {"algorithm_file", o.algorithm},
                 {"n_a", algorithm.size()},
                 {"n_human", human.size()},
                 {"position_error_m", m.position_error_m},
                 {"orientation_error_phi_rad", m.orientation_error_phi},
                 {"orientation_error_geodesic_rad", m.orientation_error_geodesic},
                 {"orientation_error_jaw_symmetric_rad", m.orientation_error_jaw_symmetric},
                 {"matches", matches}};

  if (!o.probes.empty()) {
    const fs::path dir(o.probes);
    if (!fs::is_directory(dir / "human") && !fs::is_directory(dir / "algorithm")) {
      throw Error("--probes '" + o.probes +
                  "' has neither a 'human' nor an 'algorithm' folder "
                  "of probe files (<grasp>.json)");
    }
    const TactileComparison c = compareTactile(m, human, algorithm, loadProbes(dir / "human"),
                                               loadProbes(dir / "algorithm"));
    std::vector<double> cos, ea, eh;
    for (const auto& t : c.matches) cos.push_back(t.cosine);
    for (const auto& f : c.algorithm_probes) ea.push_back(f.entropy.probe);
    for (const auto& f : c.human_probes) eh.push_back(f.entropy.probe);
    std::mt19937_64 rng(o.seed);
    const Interval ci_cos = bootstrapMeanInterval(cos, rng);
    const Interval ci_ea = bootstrapMeanInterval(ea, rng);
    const Interval ci_eh = bootstrapMeanInterval(eh, rng);
    std::cout << "cosine (eq. 4, VFH 616): " << meanSe(c.cosine, 3) << "\n";
    std::cout << "entropy (bits, GLCM d=1 theta=0 L=8): algorithm "
              << meanSe(c.algorithm_entropy, 3) << ", human " << meanSe(c.human_entropy, 3);
    const WilcoxonResult& w = c.entropy_test;
    if (w.n > 0) {
      std::cout << "; Wilcoxon signed-rank (matched pairs) V = " << std::setprecision(1) << w.v_plus
                << ", n = " << w.n << ", p = " << std::setprecision(4) << w.p_value
                << (w.exact ? " (exact)" : " (normal approx.)");
    }
    std::cout << "\n";
    for (const auto& t : c.matches) {
      if (!t.missing_reason.empty()) {
        std::cout << "  missing cosine for algorithm grasp " << t.algorithm_id << ": "
                  << t.missing_reason << "\n";
      }
    }
    json per_match = json::array();
    for (const auto& t : c.matches) {
      per_match.push_back({{"algorithm_id", t.algorithm_id},
                           {"human_id", t.human_id},
                           {"cosine", number(t.cosine)},
                           {"missing_reason", t.missing_reason},
                           {"algorithm_entropy_bits", number(t.algorithm_entropy)},
                           {"human_entropy_bits", number(t.human_entropy)}});
    }
    auto probesJson = [](const std::vector<ProbeFigures>& figures) {
      json a = json::array();
      for (const auto& f : figures) {
        a.push_back({{"grasp_id", f.grasp_id},
                     {"probed", f.probed},
                     {"descriptor", f.descriptor},
                     {"missing_reason", f.missing_reason},
                     {"entropy_bits", number(f.entropy.probe)},
                     {"pad_entropy_bits", {number(f.entropy.pads[0]), number(f.entropy.pads[1])}}});
      }
      return a;
    };
    result["tactile"] = {{"probes_dir", o.probes},
                         {"bootstrap_seed", o.seed},
                         {"cosine", summaryJson(c.cosine, &ci_cos)},
                         {"algorithm_entropy_bits", summaryJson(c.algorithm_entropy, &ci_ea)},
                         {"human_entropy_bits", summaryJson(c.human_entropy, &ci_eh)},
                         {"entropy_wilcoxon",
                          {{"pairs", w.pairs},
                           {"n", w.n},
                           {"zeros", w.zeros},
                           {"v_plus", w.v_plus},
                           {"exact", w.exact},
                           {"z", number(w.z)},
                           {"p_value", number(w.p_value)}}},
                         {"matches", per_match},
                         {"algorithm_probes", probesJson(c.algorithm_probes)},
                         {"human_probes", probesJson(c.human_probes)}};
  }
  if (!o.out.empty()) {
    ensureDirectory(o.out);
    writeJsonFile((fs::path(o.out) / "compare.json").string(), result);
  }
}

const RegisterCommand kRegister("compare", [](CLI::App& parent) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "compare",
      "Compare the algorithm's grasps with the human's: Table I errors and, with "
      "probes, the cosine similarity and entropy of their tactile data (paper IV)");
  cmd->add_option("--human", o->human, "Human grasps (pool-style JSON or selection.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--algorithm", o->algorithm,
                  "Algorithm grasps (selection.json from 'palpate select', or pool-style JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--pool", o->pool, "pool.json to look up files that list only 'grasp_ids'")
      ->check(CLI::ExistingFile);
  cmd->add_option("--probes", o->probes,
                  "Folder with human/ and algorithm/ probe files (<name>.json, one per probe)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "Folder for compare.json");
  cmd->add_option("--seed", o->seed, "Seed of the bootstrap intervals")
      ->check(seedNumber("the seed of the bootstrap intervals"))
      ->capture_default_str();
  cmd->callback([o] { runCompare(*o); });
});

}  // namespace
}  // namespace palpate::app

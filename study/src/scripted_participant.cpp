#include "palpate/study/scripted_participant.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/oracle_participant.h"
#include "study_util.h"

namespace palpate::study {

namespace {

double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// A camera 0.5 m from the pool's centre at `azimuth` (rad), 30 degrees above the table,
// looking at the centre (x = view direction, z = up-ish).
Pose orbitCamera(const Eigen::Vector3d& centre, double azimuth) {
  const double elevation = M_PI / 6.0;
  const Eigen::Vector3d eye =
      centre + 0.5 * Eigen::Vector3d(std::cos(azimuth) * std::cos(elevation),
                                     std::sin(azimuth) * std::cos(elevation), std::sin(elevation));
  const Eigen::Vector3d forward = (centre - eye).normalized();
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(forward).normalized();
  Pose p = Pose::Identity();
  p.linear().col(0) = forward;
  p.linear().col(1) = left;
  p.linear().col(2) = forward.cross(left);
  p.translation() = eye;
  return p;
}

}  // namespace

std::vector<SubjectAction> PolicyParticipant::plan(const SubjectView& view) {
  PALPATE_CHECK(view.trial && view.pool, "policy participant without a trial view");
  const auto& grasps = view.pool->grasps;
  std::mt19937_64 rng(deriveSeed(view.trial->seed, {50}));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& g : grasps) {
    lo = lo.cwiseMin(g.position());
    hi = hi.cwiseMax(g.position());
  }
  const Eigen::Vector3d centre =
      grasps.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.5 * (lo + hi));
  const double extent = grasps.empty() ? 1.0 : std::max((hi - lo).norm(), 1e-3);

  std::vector<SubjectAction> actions;
  SubjectAction look;
  look.kind = SubjectAction::Kind::kViewChange;
  look.camera = orbitCamera(centre, 2.0 * M_PI * unit(rng));
  actions.push_back(look);

  std::vector<int> picked;
  auto rank = [&](std::vector<int>* order) {
    std::vector<std::pair<double, int>> scored;
    for (const auto& g : grasps) {
      if (!g.reachable || std::find(picked.begin(), picked.end(), g.id) != picked.end()) continue;
      double d_min = extent;
      for (int id : picked) {
        for (const auto& h : grasps) {
          if (h.id == id) d_min = std::min(d_min, (h.position() - g.position()).norm());
        }
      }
      const double score =
          g.scores.antipodal + 0.5 * std::min(1.0, d_min / extent) + 0.2 * unit(rng);
      scored.emplace_back(-score, g.id);
    }
    std::stable_sort(scored.begin(), scored.end());
    for (const auto& s : scored) order->push_back(s.second);
  };
  const bool change_mind = unit(rng) < 0.3;
  for (int k = 0; k < view.n_a; ++k) {
    std::vector<int> order;
    rank(&order);
    if (order.empty()) break;  // fewer reachable grasps than n_a: confirm fails, clearly
    SubjectAction sel;
    sel.kind = SubjectAction::Kind::kSelect;
    if (k == 1 && change_mind && order.size() > 1) {
      sel.grasp_id = order[1];
      actions.push_back(sel);
      SubjectAction undo;
      undo.kind = SubjectAction::Kind::kUndo;
      actions.push_back(undo);
    }
    sel.grasp_id = order[0];
    actions.push_back(sel);
    picked.push_back(order[0]);
    if (k == view.n_a / 2 && view.n_a > 1) {
      look.camera = orbitCamera(centre, 2.0 * M_PI * unit(rng));
      actions.push_back(look);
    }
  }
  SubjectAction confirm;
  confirm.kind = SubjectAction::Kind::kConfirm;
  actions.push_back(confirm);
  return actions;
}

SubjectAction PolicyParticipant::next(const SubjectView& view) {
  auto& p = plans_[view.trial->id];
  if (p.empty()) p = plan(view);
  // The plan is replayed from the number of actions already committed (after a crash too).
  if (view.actions < p.size()) return p[view.actions];
  SubjectAction confirm;
  confirm.kind = SubjectAction::Kind::kConfirm;
  return confirm;
}

PickFileParticipant::PickFileParticipant(const std::string& path, std::string participant)
    : path_(path), participant_(std::move(participant)) {
  std::ifstream in(path);
  if (!in) throw Error("pick file '" + path + "' cannot be read");
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    std::string who, object;
    if (first.back() == ':') {
      who = first.substr(0, first.size() - 1);
      if (!(ls >> object)) {
        throw Error(path + ":" + std::to_string(number) + ": expected OBJECT after '" + first +
                    "'");
      }
    } else {
      object = first;
    }
    int trial = 0;
    if (!(ls >> trial) || trial < 1) {
      throw Error(path + ":" + std::to_string(number) +
                  ": expected a trial number (1-based) after the object name");
    }
    std::vector<int> ids;
    std::string tok;
    while (ls >> tok) ids.push_back(parseGraspId(tok, path + ":" + std::to_string(number)));
    picks_[{who, object, trial}] = ids;
  }
}

SubjectAction PickFileParticipant::next(const SubjectView& view) {
  const TrialRow& t = *view.trial;
  auto it = picks_.find({participant_, t.object, t.trial_index + 1});
  if (it == picks_.end()) it = picks_.find({"", t.object, t.trial_index + 1});
  if (it == picks_.end()) {
    throw Error("pick file '" + path_ + "' has no line for participant " + participant_ +
                ", object '" + t.object + "', trial " + std::to_string(t.trial_index + 1) +
                " (n_a = " + std::to_string(t.n_a) + ")");
  }
  const auto& ids = it->second;
  SubjectAction a;
  if (view.actions < ids.size()) {
    a.kind = SubjectAction::Kind::kSelect;
    a.grasp_id = ids[view.actions];
  } else {
    a.kind = SubjectAction::Kind::kConfirm;
  }
  return a;
}

void checkScriptedSpec(const std::string& spec) {
  const std::string prefix = "scripted:";
  const std::string what = spec.rfind(prefix, 0) == 0 ? spec.substr(prefix.size()) : "";
  if (what.empty()) {
    throw Error("participant '" + spec +
                "': use scripted:policy, scripted:oracle or scripted:PICK_FILE; nothing was run");
  }
  if (what == "policy" || what == "oracle") return;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(what, ec)) {
    const std::string nearest = detail::nearestName(what, {"policy", "oracle"});
    const std::string near = nearest.empty() ? "" : " (did you mean scripted:" + nearest + "?)";
    throw Error("participant '" + spec + "': '" + what +
                "' is neither policy nor oracle, and no pick file of that name exists" + near +
                "; use scripted:policy, scripted:oracle or scripted:PICK_FILE; nothing was run");
  }
  PickFileParticipant parse(what, "");  // throws for a file it cannot read
}

std::unique_ptr<Subject> makeScriptedSubject(const std::string& spec,
                                             const std::string& participant,
                                             const ScriptedContext& context) {
  const std::string prefix = "scripted:";
  if (spec.rfind(prefix, 0) != 0 || spec.size() == prefix.size()) {
    throw Error("participant '" + spec +
                "': use scripted:policy, scripted:oracle or scripted:PICK_FILE");
  }
  const std::string what = spec.substr(prefix.size());
  if (what.rfind("annotate:", 0) == 0) {
    throw Error("participant '" + spec +
                "' paints annotation trials; grasp trials take scripted:policy, scripted:oracle "
                "or scripted:PICK_FILE");
  }
  if (what == "policy") return std::make_unique<PolicyParticipant>();
  if (what == "oracle") {
    if (!context.store || !context.backend) {
      throw Error(
          "participant 'scripted:oracle' needs the study's store and the simulated "
          "robot; run it with 'palpate study run --backend sim'");
    }
    return std::make_unique<OracleParticipant>(*context.store, *context.backend);
  }
  return std::make_unique<PickFileParticipant>(what, participant);
}

}  // namespace palpate::study

#include <filesystem>
#include <map>
#include <set>

#include "palpate/study/analysis.h"

namespace palpate::study {

namespace {

// A scripted participant's source as labels name it: the policy's or oracle's name, a pick
// file's file name.
std::string scriptedSource(const std::string& source) {
  return source == "policy" || source == "oracle"
             ? source
             : std::filesystem::path(source).filename().string();
}

}  // namespace

std::string participantLabel(const TrialRow& trial) {
  if (trial.subject_kind == "human") return "Human";
  if (trial.subject_kind.empty()) return "Participant";
  return "Participant (scripted: " + scriptedSource(trial.subject_source) + ")";
}

std::string conditionLabel(const std::string& c) {
  if (c == "algorithm") return "Ours";
  if (c == "random") return "Random from pool";
  if (c == "top_ranked") return "Top-ranked from pool";
  return c;
}

std::string participantLabel(const SessionStore& store, const AnalysisOptions& options) {
  std::map<std::int64_t, bool> pilot;
  for (const auto& p : store.participants()) pilot[p.id] = p.pilot;
  bool human = false;
  std::set<std::string> scripted;
  for (const TrialRow& t : store.trials()) {
    if (t.status != TrialStatus::kDone) continue;
    if (pilot[t.participant_id] && !options.include_pilot) continue;
    if (t.subject_kind == "human") {
      human = true;
    } else if (options.include_scripted) {
      scripted.insert(scriptedSource(t.subject_source));
    }
  }
  if (scripted.empty()) return "Human";
  std::string list;
  for (const auto& s : scripted) list += (list.empty() ? "" : ", ") + s;
  return human ? "Participant (human and scripted: " + list + ")"
               : "Participant (scripted: " + list + ")";
}

}  // namespace palpate::study

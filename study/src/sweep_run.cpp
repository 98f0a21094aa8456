// Running a shard of a sweep (sweep.h): its stores through the protocol engine as `study run`
// does, then each finished store's combinations recomputed and written.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sweep.h"
#include "study_util.h"

namespace palpate::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::unique_ptr<TrialBackend> backendFor(const SweepRunOptions& o, const StudyDefinition& def) {
  const std::string name = o.backend.empty() ? std::string(toString(def.backend)) : o.backend;
  return o.make_backend ? o.make_backend(name, def) : makeTrialBackend(name, def);
}

// The subject of each participant, as `study run` chooses it.
std::function<std::unique_ptr<Subject>(const ParticipantRow&)> subjects(const SweepRunOptions& o,
                                                                        SessionStore& store,
                                                                        TrialBackend& backend) {
  return [&o, &store, &backend](const ParticipantRow& p) -> std::unique_ptr<Subject> {
    const ScriptedContext context{&store, &backend};
    if (!o.participant.empty()) return makeScriptedSubject(o.participant, p.code, context);
    if (p.kind == "scripted") return makeScriptedSubject("scripted:" + p.script, p.code, context);
    throw Error("participant " + p.code + " is human; pass --participant scripted:...");
  };
}

// Runs (or resumes) one store to its end; true when every trial is done or skipped.
bool runStore(const StudyDefinition& store_def, const std::string& store_dir,
              const std::string& name, const SweepRunOptions& o, bool& stopped) {
  auto backend = backendFor(o, store_def);
  if (!SessionStore::exists(store_dir)) SessionStore::create(store_dir, store_def);
  SessionStore store(store_dir);
  if (store.definitionHash() != definitionHash(store_def.source_text)) {
    throw Error("the study store '" + store_dir +
                "' was created from another definition than "
                "this sweep's combination " +
                name +
                " (the study file changed since the sweep "
                "began?); restore the study file, or start the sweep in another --out folder");
  }
  ProtocolEngine engine(store, *backend, {o.command + " [store " + name + "]"});
  RunOptions ro;
  ro.stop = o.stop;
  ro.unattended_attempts = o.unattended;
  ro.progress = [&](std::size_t done, std::size_t total, const TrialRow&) {
    if (o.progress) o.progress(name, done, total);
  };
  const RunSummary s = runStudy(engine, subjects(o, store, *backend), ro);
  stopped = s.stopped;
  return !s.stopped && s.trials_remaining == 0;
}

void writeResults(const StudyDefinition& def, const SweepPlan& plan, const std::string& dir,
                  const std::string& store_name, const SweepRunOptions& o, std::size_t& written) {
  StoreOptions so;
  so.read_only = true;
  const SessionStore store(sweepStoreDir(dir, store_name), so);
  AnalysisOptions ao;
  ao.include_scripted = true;  // a sweep runs headless: its participants are scripted
  ao.include_pilot = true;
  for (const SweepCombination& c : plan.combinations) {
    // A finished store does not change, so neither do its results: written once.
    if (c.store != store_name || fs::exists(sweepResultsPath(dir, c.name))) continue;
    const StudyDefinition cdef = combinationDefinition(def, c, false);
    auto backend = backendFor(o, cdef);  // its compare() measures with the combination's analysis
    json r = combinationResults(store, *backend, analysisSettingsFromJson(cdef.analysis), ao);
    json settings = json::object();
    for (const auto& [k, v] : c.settings) settings[k] = v;
    r["combination"] = {
        {"name", c.name}, {"store", c.store}, {"default", c.is_default}, {"settings", settings}};
    detail::writeFileDurably(sweepResultsPath(dir, c.name), r.dump(2) + "\n");
    ++written;
  }
}

}  // namespace

void prepareSweepFolder(const std::string& dir, const SweepPlan& plan) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "stores", ec);
  fs::create_directories(fs::path(dir) / "results", ec);
  if (ec) throw Error("cannot create the sweep folder '" + dir + "': " + ec.message());
  const std::string path = (fs::path(dir) / "sweep.json").string();
  const std::string text = sweepPlanJson(plan).dump(2) + "\n";
  if (fs::exists(path)) {
    if (detail::readFile(path) == text) return;
    throw Error("'" + dir +
                "' holds another sweep (its sweep.json differs: other keys, values, "
                "design or study file); give this sweep another --out folder");
  }
  detail::writeFileDurably(path, text);
  if (detail::readFile(path) != text) {
    throw Error("'" + dir +
                "': another sweep was started in this folder at the same time; give "
                "each sweep its own --out folder");
  }
}

SweepRunSummary runSweepShard(const StudyDefinition& def, const SweepPlan& plan,
                              const std::string& dir, const SweepShard& shard,
                              const SweepRunOptions& o) {
  SweepRunSummary summary;
  if (o.participant.empty()) {  // checked before any store is created
    for (const auto& p : def.participants) {
      if (p.kind == "human") {
        throw Error("participant " + p.id +
                    " is human: humans pick in the GUI. A sweep runs "
                    "headless: pass --participant scripted:policy, scripted:oracle (simulator) "
                    "or scripted:PICK_FILE");
      }
    }
  }
  for (const std::string& name : shardStores(plan, shard)) {
    ++summary.stores;
    const auto it = std::find_if(plan.combinations.begin(), plan.combinations.end(),
                                 [&](const SweepCombination& c) { return c.store == name; });
    const StudyDefinition store_def = combinationDefinition(def, *it, true);
    bool stopped = false;
    if (!runStore(store_def, sweepStoreDir(dir, name), name, o, stopped)) {
      summary.stopped = summary.stopped || stopped;
      if (stopped) break;
      continue;
    }
    ++summary.stores_finished;
    writeResults(def, plan, dir, name, o, summary.results_written);
  }
  return summary;
}

}  // namespace palpate::study

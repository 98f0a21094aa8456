#pragma once

// Parameter sweeps of a study (docs/architecture.md "Sweeps", docs/analysis.md "Sweeps"): one
// study, some keys of its `method` and `analysis` sections each given several values, run as one
// study store per combination of the method keys, every combination's results recomputed from
// that store's probes with its analysis keys (which change how the probes are measured, never
// what is probed). The stores are ordinary study stores (crash-safe, resumable); a shard i/n
// takes every n-th store, so independent processes (GNU parallel, a Slurm array) share only the
// output folder:
//
//   DIR/sweep.json                 the plan: study, its hash, keys, values, defaults, combinations
//   DIR/stores/<method name>/      the study store of one method combination (SessionStore)
//   DIR/results/<name>.json        one combination's results, written once its store is finished

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "palpate/study/analysis.h"
#include "palpate/study/analysis_settings.h"
#include "palpate/study/informativeness.h"
#include "palpate/study/session_store.h"
#include "palpate/study/study_definition.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

// One varied key: `method.<section>.<key>` or `analysis.<section>.<key>`, with its values in the
// order given (numbers, true/false or words, as a study file would hold them).
struct SweepKey {
  std::string key;
  std::vector<nlohmann::json> values;
  std::vector<std::string> texts;  // the values as written (combination names use them)
  bool analysis = false;           // an analysis key: recomputed, never probed
};

// "KEY=V1,V2,...". Throws palpate::Error naming the text and the remedy for a missing '=', an
// empty value, a key outside method/analysis, a repeated value, or a value with characters a
// folder name cannot hold (letters, digits, '.', '-', '_' only).
SweepKey parseSweepKey(const std::string& text);

struct SweepSpec {
  std::vector<SweepKey> keys;
  // false: every combination of the values (factorial); true: one key at a time, the others at
  // the study's value (the study's own combination once, named "default").
  bool one_at_a_time = false;
};

struct SweepCombination {
  std::string name;  // "probe.squeeze_force_n=40__glcm.levels=16"; "default" for none
  std::vector<std::pair<std::string, nlohmann::json>> settings;  // key -> value, spec order
  std::string store;        // the method part's name: its store is DIR/stores/<store>
  bool is_default = false;  // every varied key at the study's own value
};

struct SweepPlan {
  std::string study_path;  // absolute
  std::string study_hash;  // definitionHash of the study file
  SweepSpec spec;
  std::vector<std::pair<std::string, nlohmann::json>> defaults;  // key -> the study's value
  std::vector<SweepCombination> combinations;
  std::vector<std::string> stores;  // distinct method parts, in order of first use
};

// Every combination, each one's definition built and validated (a value out of range is refused
// naming the key, before anything is written). Throws palpate::Error.
SweepPlan planSweep(const StudyDefinition& def, const SweepSpec& spec);

// The study with a combination's keys set (all of them, or only its method keys: the definition
// its store is created from). Paths still resolve beside the original file.
StudyDefinition combinationDefinition(const StudyDefinition& def, const SweepCombination& c,
                                      bool method_keys_only);

// DIR/sweep.json's content, and the plan read back (for sweep-report). Throws palpate::Error for
// a file that is not a sweep plan.
nlohmann::json sweepPlanJson(const SweepPlan& plan);
SweepPlan sweepPlanFromJson(const nlohmann::json& j);

// "i/n" with 1 <= i <= n; the stores of a shard are those with index % n == i - 1.
struct SweepShard {
  int index = 1;
  int count = 1;
};
SweepShard parseSweepShard(const std::string& text);  // throws palpate::Error
std::vector<std::string> shardStores(const SweepPlan& plan, const SweepShard& shard);

// Paths inside a sweep folder.
std::string sweepStoreDir(const std::string& dir, const std::string& store);
std::string sweepResultsPath(const std::string& dir, const std::string& combination);

// What a combination's store gives under its analysis settings, recomputed from the stored
// probes (never probing): per condition the normalized informativeness with its interval, the
// mean probe entropy, the cosine and Table I's errors; progress of the store. `backend` supplies
// compare() built from the combination's definition; on oracle trials the oracle's picks are
// re-ranked with the combination's GLCM from its recorded pool probes.
nlohmann::json combinationResults(const SessionStore& store, TrialBackend& backend,
                                  const AnalysisSettings& settings,
                                  const AnalysisOptions& options = {});

// Creates DIR and writes DIR/sweep.json (atomically), or checks that the one there is this plan:
// shards started at once write the same bytes; a folder of another sweep is refused.
void prepareSweepFolder(const std::string& dir, const SweepPlan& plan);

using BackendFactory =
    std::function<std::unique_ptr<TrialBackend>(const std::string& name, const StudyDefinition&)>;

// `study run`'s options, for every store of a shard.
struct SweepRunOptions {
  std::string backend;      // "" = the study file's
  std::string participant;  // "" = as the study file says; else e.g. scripted:oracle for all
  int unattended = 0;       // RunOptions::unattended_attempts
  const std::atomic<bool>* stop = nullptr;
  std::string command;  // stored with each store's session
  // (store name, trials done, total) after each finished trial.
  std::function<void(const std::string&, std::size_t, std::size_t)> progress;
  BackendFactory make_backend;  // empty = makeTrialBackend (tests wrap it to count probes)
};

struct SweepRunSummary {
  std::size_t stores = 0;           // in this shard
  std::size_t stores_finished = 0;  // every trial done or skipped
  std::size_t results_written = 0;  // combinations' results (re)computed
  bool stopped = false;             // paused by `stop`: rerun the shard to continue
};

// Runs the stores of one shard in plan order (each created from its method combination's
// definition if new, resumed otherwise, as `study run` does), and for each finished store writes
// the results of every combination it serves (combinationResults with the scripted and pilot
// data included, written atomically). Throws palpate::Error as `study run` does.
SweepRunSummary runSweepShard(const StudyDefinition& def, const SweepPlan& plan,
                              const std::string& dir, const SweepShard& shard,
                              const SweepRunOptions& options);

}  // namespace palpate::study

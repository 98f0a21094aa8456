// palpate study sweep STUDY.yaml --vary KEY=V1,V2 ... --out DIR [--shard I/N] and
// palpate study sweep-report DIR --out R: parameter sweeps of a study (palpate/study/sweep.h,
// docs/analysis.md "Sweeps"). Added to the `study` command, which is registered before it.

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "command_registry.h"
#ifdef PALPATE_WITH_GUI
#include "gui_commands.h"
#include "launch_gui.h"
#endif
#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"
#include "palpate/study/sweep.h"
#include "palpate/study/sweep_report.h"
#ifdef PALPATE_WITH_GUI
#endif

namespace palpate::app {
namespace {

using namespace palpate::study;

std::atomic<bool> g_sweep_stop{false};
extern "C" void onSweepSignal(int) { g_sweep_stop.store(true); }

struct SweepOptions {
  std::string study;
  std::vector<std::string> vary;
  std::string out;
  std::string shard = "1/1";
  bool one_at_a_time = false;
  std::string backend, participant;
  int unattended = 0;
  std::string dir;  // sweep-report: the sweep folder
};

std::string commandLine(const SweepOptions& o) {
  std::string c = "palpate study sweep " + o.study;
  for (const auto& v : o.vary) c += " --vary " + v;
  c += " --out " + o.out + " --shard " + o.shard;
  if (o.one_at_a_time) c += " --one-at-a-time";
  if (!o.backend.empty()) c += " --backend " + o.backend;
  if (!o.participant.empty()) c += " --participant " + o.participant;
  return c;
}

void runSweep(const SweepOptions& o) {
  std::signal(SIGINT, onSweepSignal);
  std::signal(SIGTERM, onSweepSignal);
  const StudyDefinition def = loadStudyDefinition(o.study);
  SweepSpec spec;
  spec.one_at_a_time = o.one_at_a_time;
  for (const auto& v : o.vary) spec.keys.push_back(parseSweepKey(v));
  const SweepShard shard = parseSweepShard(o.shard);
  const SweepPlan plan = planSweep(def, spec);
  prepareSweepFolder(o.out, plan);
  SweepRunOptions ro;
  ro.backend = o.backend;
  ro.participant = o.participant;
  ro.unattended = o.unattended;
  ro.stop = &g_sweep_stop;
  ro.command = commandLine(o);
  ro.progress = [](const std::string& store, std::size_t done, std::size_t total) {
    std::cerr << "\r[" << store << "] " << done << "/" << total << " trial(s)   " << std::flush;
  };
  const SweepRunSummary s = runSweepShard(def, plan, o.out, shard, ro);
  std::cerr << "\n";
  std::cout << "shard " << o.shard << ": " << s.stores_finished << " of " << s.stores
            << " store(s) finished, " << s.results_written << " combination result(s) written ("
            << plan.combinations.size() << " combination(s), " << plan.stores.size()
            << " store(s) in the sweep) -> " << o.out
            << (s.stopped ? " (paused: run the same command again to continue)" : "") << "\n";
}

void runSweepReport(const SweepOptions& o) {
  const SweepReport r = writeSweepReport(o.dir, o.out);
  std::size_t plots = 0;
#ifdef PALPATE_WITH_GUI
  // Drawn by palpate-gui (Qt), which the headless palpate does not load (docs/architecture.md
  // "The two executables").
  if (!r.plots.empty()) {
    std::string printed;
    const int code = runGuiPart({kSweepPlotsCommand, "--dir", o.dir, "--out", o.out}, printed);
    if (code != 0) throw CLI::RuntimeError(code);  // palpate-gui said why on stderr
    plots = std::stoul(printed);
  }
#endif
  std::cout << "sweep report: " << r.finished << " of " << r.combinations
            << " combination(s) finished, " << r.missing.size() << " missing or unfinished, "
            << r.files.size() << " table file(s), " << plots << " plot file(s) -> " << o.out
            << "/sweep_report.md\n";
  for (const auto& m : r.missing) std::cout << "  missing: " << m << "\n";
}

void addSweepCommands(CLI::App& parent) {
  CLI::App* study = parent.get_subcommand("study");
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sweep = study->add_subcommand(
      "sweep",
      "Run a study once per combination of the varied keys (one store per method "
      "combination; analysis keys recomputed from its probes); --shard splits it");
  sweep->add_option("study", o->study, "Study definition (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  sweep
      ->add_option("--vary", o->vary,
                   "KEY=V1,V2,...: a key of the study file's method or analysis section and its "
                   "values (repeat for more keys), e.g. method.probe.squeeze_force_n=20,40 or "
                   "analysis.glcm.levels=8,16")
      ->required();
  sweep->add_option("--out", o->out, "Sweep folder (shared by all shards)")->required();
  sweep->add_option("--shard", o->shard,
                    "I/N: run every N-th store starting with the I-th (1-based), e.g. "
                    "$SLURM_ARRAY_TASK_ID/8; default 1/1 = all");
  sweep->add_flag("--one-at-a-time", o->one_at_a_time,
                  "Vary one key at a time, the others at the study's value (default: every "
                  "combination)");
  sweep->add_option("--backend", o->backend,
                    "Trial backend: default the study file's; fake = synthetic data for dry runs");
  sweep->add_option("--participant", o->participant,
                    "Play every participant headless: scripted:policy, scripted:oracle or "
                    "scripted:PICK_FILE");
  sweep
      ->add_option("--unattended", o->unattended,
                   "Redo a failing trial's capture up to N times, then skip it (recorded)")
      ->check(CLI::Range(0, 10));
  sweep->callback([o] { runSweep(*o); });

  CLI::App* rep = study->add_subcommand(
      "sweep-report", "Tables, plots and conclusions of a sweep folder (missing ones listed)");
  rep->add_option("dir", o->dir, "Sweep folder (--out of 'palpate study sweep')")
      ->required()
      ->check(CLI::ExistingDirectory);
  rep->add_option("--out", o->out, "Report folder")->required();
  rep->callback([o] { runSweepReport(*o); });
}

// Sorted after "study" (the registry runs in name order), so the study command exists here.
const RegisterCommand kRegister("study~sweep", [](CLI::App& parent) { addSweepCommands(parent); });

}  // namespace
}  // namespace palpate::app

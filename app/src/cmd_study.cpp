// palpate study new|run|resume|status|export|report|skip|redo-capture|import-probes STUDY.yaml:
// the paper's protocol (IV) over a crash-safe session store (palpate_study).

#include <unistd.h>

#include <array>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/export.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/session_store.h"
#include "palpate/study/study_definition.h"
#include "study_annotation.h"
#ifdef PALPATE_WITH_GUI
#include "gui_commands.h"
#include "launch_gui.h"
#endif

namespace palpate::app {
namespace {

namespace fs = std::filesystem;
using namespace palpate::study;

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

struct StudyOptions {
  std::string study;        // STUDY.yaml
  std::string store;        // store folder; default STUDY.study beside the file
  std::string backend;      // run/resume: "" = the study file's backend (sim), external or fake
  int unattended = 0;       // run/resume: recaptures before a failing trial is skipped
  std::string participant;  // scripted:policy | scripted:FILE
  std::string only;         // one participant code
  std::string out;          // export / report folder
  bool include_scripted = false;
  bool include_pilot = false;
  bool json = false;
  bool print = false;  // report: also print report.md
  std::string object;  // skip / redo-capture
  int trial = 0;
  std::string reason;
  std::string command_line;
  std::string trial_ref;        // import-probes: the trial id ("5" or "T5", as plan.json says)
  std::string probes_dir;       // import-probes: the runner's folder of probe files
  OperationSettings operation;  // run/resume: --wait-s, --poll-s (not the study's identity)
};

std::string storeDir(const StudyOptions& o) {
  if (!o.store.empty()) return o.store;
  const fs::path p(o.study);
  return (p.parent_path() / (p.stem().string() + ".study")).string();
}

std::string commandLine(const std::string& sub, const StudyOptions& o) {
  std::string c = "palpate study " + sub + " " + o.study;
  if (!o.store.empty()) c += " --store " + o.store;
  if (!o.backend.empty()) c += " --backend " + o.backend;
  if (!o.participant.empty()) c += " --participant " + o.participant;
  if (!o.only.empty()) c += " --only " + o.only;
  return c;
}

// The study file must still be the one the store was created from: the store is the truth, and
// a changed file would silently describe a different study.
void checkSameDefinition(const SessionStore& store, const StudyDefinition& def) {
  if (store.definitionHash() != definitionHash(def.source_text)) {
    throw Error("'" + def.source_path + "' has changed since the study store '" + store.dir() +
                "' was created from it; restore the original file (a copy is in the store, see "
                "'palpate study export'), or create a new study with another --store");
  }
}

// The study file's operational settings with the command line's over them (study_definition.h
// OperationSettings: they change how a run waits, not the study).
StudyDefinition withOperationFlags(const StudyOptions& o, StudyDefinition def) {
  if (o.operation.wait_s) def.operation.wait_s = o.operation.wait_s;
  if (o.operation.poll_s) def.operation.poll_s = o.operation.poll_s;
  return def;
}

std::unique_ptr<TrialBackend> makeBackend(const StudyOptions& o, const StudyDefinition& def) {
  if (o.backend.empty() && def.backend == Backend::kReal) {
    throw Error("'" + def.source_path +
                "' says 'backend: real', and no backend of that name moves an arm in-process: a "
                "real arm is moved by a runner the lab writes, with '--backend external' on every "
                "run and resume (docs/external_runner.md)");
  }
  return makeTrialBackend(o.backend.empty() ? std::string(toString(def.backend)) : o.backend,
                          withOperationFlags(o, def));
}

// "[3/24] P01 mug trial 1: done": on a terminal one line rewritten in place (\r), in a file or a
// pipe one line each.
bool g_progress_line_open = false;  // a \r progress line on the terminal, not ended yet
void printProgress(std::size_t done, std::size_t total, const TrialRow& t) {
  static const bool terminal = isatty(STDERR_FILENO) == 1;
  g_progress_line_open = terminal;
  std::cerr << (terminal ? "\r" : "") << "[" << done << "/" << total << "] " << t.participant << " "
            << t.object << " trial " << t.trial_index + 1 << ": " << toString(t.status)
            << (t.n_a ? " (n_a = " + std::to_string(t.n_a) + ")" : std::string())
            << (terminal ? "   " : "\n") << std::flush;
}

// Everything a run is given, checked before the first write to a store (a refused run leaves no
// store and no session behind): backend_params, the participant spec and the --only participant.
void checkRunInputs(const StudyOptions& o, const StudyDefinition& def) {
  checkBackendParams(def);
  if (!o.participant.empty()) checkScriptedSpec(o.participant);
  if (o.only.empty()) return;
  std::string ids;
  for (const auto& p : def.participants) {
    if (p.id == o.only) return;
    ids += (ids.empty() ? "" : ", ") + p.id;
  }
  throw Error("--only " + o.only + ": no such participant in '" + o.study +
              "' (participants: " + ids + "); nothing was run");
}

void runOrResume(const StudyOptions& o, bool resume) {
  // Ctrl-C / SIGTERM: pause at the next safe point (between steps and subject actions).
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const StudyDefinition def = loadStudyDefinition(o.study);
  const std::string dir = storeDir(o);
  // Checked before anything is created: a human cannot be run from the command line.
  if (o.participant.empty()) {
    for (const auto& p : def.participants) {
      if (p.kind == "human" && (o.only.empty() || o.only == p.id)) {
        throw Error("participant " + p.id +
                    " is human: humans pick in the GUI. For a headless run pass --participant "
                    "scripted:policy, scripted:oracle (simulator) or scripted:PICK_FILE "
                    "(recorded as scripted)");
      }
    }
  }
  checkRunInputs(o, def);
  auto backend = makeBackend(o, def);
  if (!SessionStore::exists(dir)) {
    if (resume) {
      throw Error("no study store in '" + dir + "' to resume; start it with 'palpate study run'");
    }
    SessionStore::create(dir, def);
  }
  SessionStore store(dir);
  checkSameDefinition(store, def);
  ProtocolEngine engine(store, *backend, {commandLine(resume ? "resume" : "run", o)});

  auto subjectFor = [&](const ParticipantRow& p) -> std::unique_ptr<Subject> {
    const ScriptedContext context{&store, backend.get()};
    if (!o.participant.empty()) return makeScriptedSubject(o.participant, p.code, context);
    if (p.kind == "scripted") {
      return makeScriptedSubject("scripted:" + p.script, p.code, context);
    }
    throw Error("participant " + p.code +
                " is human: humans pick in the GUI. For a headless "
                "run pass --participant scripted:policy or scripted:PICK_FILE (recorded as "
                "scripted)");
  };
  RunOptions ro;
  ro.participant = o.only;
  ro.stop = &g_stop;
  ro.unattended_attempts = o.unattended;
  ro.progress = printProgress;
  struct EndProgressLine {  // also when the run stops with a message (a wait, an error)
    ~EndProgressLine() {
      if (g_progress_line_open) std::cerr << "\n";
      g_progress_line_open = false;
    }
  };
  // The tasks in the study's order (study_definition.h `tasks`), each for every participant.
  const bool annotation_first = def.tasks.front() == Task::kAnnotation;
  if (annotation_first && !runAnnotationTrials(store, *backend, o.participant, o.only, &g_stop)) {
    return;
  }
  if (!def.hasTask(Task::kGrasps)) return;
  RunSummary s;
  {
    EndProgressLine end_line;
    s = runStudy(engine, subjectFor, ro);
  }
  std::cout << (s.stopped ? "paused" : "ran") << " " << s.trials_done << " trial(s); "
            << s.trials_total - s.trials_remaining << " of " << s.trials_total << " finished, "
            << s.trials_remaining << " remaining -> " << dir
            << (s.stopped ? " (resume with 'palpate study resume')" : "") << "\n";
  if (s.recaptures || s.trials_skipped) {
    std::cout << "unattended: " << s.recaptures << " capture(s) redone, " << s.trials_skipped
              << " trial(s) skipped (reasons in 'palpate study status' and the export)\n";
  }
  if (!annotation_first && def.hasTask(Task::kAnnotation) && !s.stopped) {
    runAnnotationTrials(store, *backend, o.participant, o.only, &g_stop);
  }
}

void runNew(const StudyOptions& o) {
  const StudyDefinition def = loadStudyDefinition(o.study);
  checkBackendParams(def);
  const std::string dir = storeDir(o);
  SessionStore::create(dir, def);
  const std::size_t n = def.objects.size() * def.trials_per_object * def.participants.size();
  // Each task has its own trials (docs/method.md "Annotation"): one per object, trial and
  // participant.
  std::string per_task;
  if (def.hasTask(Task::kGrasps) && def.hasTask(Task::kAnnotation)) {
    per_task = " x 2 tasks = " + std::to_string(2 * n) + " trials (" + std::to_string(n) +
               " grasp, " + std::to_string(n) + " annotation)";
  } else {
    per_task = " = " + std::to_string(n) +
               (def.hasTask(Task::kAnnotation) ? " annotation trials" : " trials");
  }
  std::cout << "created study '" << def.title << "': " << def.objects.size() << " object(s) x "
            << def.trials_per_object << " trial(s) x " << def.participants.size()
            << " participant(s)" << per_task << " -> " << dir << "\n";
}

// A trial at its execution step whose plan.json is in the store waits for the external runner
// (docs/external_runner.md): the plan's path, or "" for any other trial.
std::string waitingPlan(const SessionStore& store, const TrialRow& t) {
  if (t.step != TrialStep::kExecute) return "";
  const fs::path plan =
      fs::path(store.dir()) / "execution" / ("trial_" + std::to_string(t.id)) / "plan.json";
  std::error_code ec;
  return fs::is_regular_file(plan, ec) ? fs::absolute(plan).lexically_normal().string() : "";
}

// The annotation task's trials (study/annotation_task.h): counted per participant into
// `participants` (an "annotation" object beside the grasp trials' counts) and in all; the one
// being painted named in `current` when no grasp trial is in progress.
struct AnnotationCounts {
  std::size_t total = 0, done = 0;
};
AnnotationCounts countAnnotationTrials(const SessionStore& store, nlohmann::json& participants,
                                       std::string& current) {
  AnnotationCounts all;
  std::map<std::string, std::array<int, 3>> per;  // per participant: by AnnotationStatus
  for (const AnnotationTrialRow& t : annotationTrials(store)) {
    ++all.total;
    all.done += t.status == AnnotationStatus::kDone;
    ++per[t.participant][static_cast<int>(t.status)];
    if (t.status == AnnotationStatus::kActive && current.empty()) {
      current = t.participant + " " + t.object + " annotation " +
                std::to_string(t.trial_index + 1) + " (being painted)";
    }
  }
  for (nlohmann::json& p : participants) {
    const auto it = per.find(p["id"].get<std::string>());
    if (it == per.end()) continue;
    const std::array<int, 3>& n = it->second;
    p["annotation"] = {{"done", n[static_cast<int>(AnnotationStatus::kDone)]},
                       {"pending", n[static_cast<int>(AnnotationStatus::kPending)]},
                       {"in_progress", n[static_cast<int>(AnnotationStatus::kActive)]}};
  }
  return all;
}

void runStatus(const StudyOptions& o) {
  const std::string dir = storeDir(o);
  StoreOptions so;
  so.read_only = true;
  SessionStore store(dir, so);
  nlohmann::json participants = nlohmann::json::array();
  std::size_t total = 0, finished = 0;
  std::string current;
  for (const auto& p : store.participants()) {
    nlohmann::json pj = {{"id", p.code}, {"kind", p.kind}, {"pilot", p.pilot}};
    int done = 0, skipped = 0, pending = 0, active = 0;
    for (const auto& t : store.trials()) {
      if (t.participant_id != p.id) continue;
      ++total;
      switch (t.status) {
        case TrialStatus::kDone:
          ++done;
          break;
        case TrialStatus::kSkipped:
          ++skipped;
          break;
        case TrialStatus::kPending:
          ++pending;
          break;
        default: {
          ++active;
          nlohmann::json cur = {{"object", t.object},
                                {"trial", t.trial_index + 1},
                                {"status", toString(t.status)},
                                {"step", toString(t.step)},
                                {"n_a", t.n_a}};
          if (t.step == TrialStep::kSubject) {
            cur["picks"] = replayPicks(store.subjectEvents(t.id));
          }
          current = p.code + " " + t.object + " trial " + std::to_string(t.trial_index + 1) +
                    " at step " + toString(t.step) + " (" + toString(t.status) + ")";
          if (const std::string plan = waitingPlan(store, t); !plan.empty()) {
            cur["trial_id"] = t.id;
            cur["waits_for_runner"] = {{"plan", plan},
                                       {"probes_stored", store.probes(t.id).size()}};
            current += "; trial " + std::to_string(t.id) +
                       " waits for the external runner, plan '" + plan +
                       "' (import: 'palpate study import-probes " + o.study + " --trial " +
                       std::to_string(t.id) + " DIR', or resume with --wait-s)";
          }
          pj["current"] = cur;
        }
      }
    }
    finished += done + skipped;
    pj["done"] = done;
    pj["skipped"] = skipped;
    pj["pending"] = pending;
    pj["in_progress"] = active;
    participants.push_back(pj);
  }
  const AnnotationCounts annotation = countAnnotationTrials(store, participants, current);
  nlohmann::json j = {{"store", dir},
                      {"schema_version", store.schemaVersion()},
                      {"trials", total},
                      {"finished", finished},
                      {"annotation_trials", annotation.total},
                      {"annotation_finished", annotation.done},
                      {"sessions", store.sessionCount()},
                      {"participants", participants},
                      {"integrity", store.integrityCheck()}};
  // Checksums of the clouds and probes: a damaged record is reported, not read silently.
  const std::vector<std::string> damaged = store.verifyRecords();
  j["damaged_records"] = damaged;
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << finished << " of " << total << (annotation.total ? " grasp" : "")
              << " trials finished"
              << (annotation.total ? ", " + std::to_string(annotation.done) + " of " +
                                         std::to_string(annotation.total) + " annotation trials"
                                   : "")
              << (current.empty() ? "" : "; in progress: " + current) << " (" << dir << ")\n";
  }
  if (!damaged.empty()) {
    for (const auto& d : damaged) std::cerr << "palpate: " << d << "\n";
    throw Error(std::to_string(damaged.size()) + " damaged record(s) in the study store '" + dir +
                "' (listed above)");
  }
}

void runExport(const StudyOptions& o) {
  StoreOptions so;
  so.read_only = true;
  SessionStore store(storeDir(o), so);
  const ExportSummary s = exportStudy(store, o.out);
  std::cout << "exported " << s.trials << " trials, " << s.grasps << " grasp rows, " << s.probes
            << " probes, " << s.metrics << " metric rows, " << s.events << " events -> " << o.out
            << "\n";
}

// Fig. 7 as PNG, PDF and SVG, rendered offscreen (no display needed) by palpate-gui, which
// draws with Qt; returns the number of files written (0 in a build without the GUI part).
std::size_t writePlots(const StudyOptions& o) {
#ifdef PALPATE_WITH_GUI
  std::vector<std::string> args{kStudyPlotsCommand, "--store", storeDir(o), "--out", o.out};
  if (o.include_scripted) args.push_back("--include-scripted");
  if (o.include_pilot) args.push_back("--include-pilot");
  std::string printed;
  const int code = runGuiPart(args, printed);
  if (code != 0) throw CLI::RuntimeError(code);  // palpate-gui said why on stderr
  return std::stoul(printed);
#else
  (void)o;
  return 0;
#endif
}

void runReport(const StudyOptions& o) {
  ReportSummary s;
  {
    StoreOptions so;
    so.read_only = true;
    SessionStore store(storeDir(o), so);
    AnalysisOptions ao;
    ao.include_scripted = o.include_scripted;
    ao.include_pilot = o.include_pilot;
    s = writeReport(store, o.out, ao);
  }
  const std::size_t plots = writePlots(o);
  std::cout << "report: Table I with " << s.table.cells.size() << " cell(s) from " << s.records
            << " metric row(s), " << s.excluded << " left out (scripted/pilot), " << plots
            << " plot file(s) -> " << o.out << "/report.md\n";
  if (s.records == 0 && s.excluded > 0) {
    std::cout << "note: the filters left every metric row out: scripted participants and pilot "
                 "data are included only with --include-scripted and --include-pilot ("
              << (o.include_scripted ? "scripted included" : "scripted excluded") << ", "
              << (o.include_pilot ? "pilot included" : "pilot excluded") << ")\n";
  }
  if (o.print) {
    std::ifstream in(o.out + "/report.md");
    std::cout << "\n" << in.rdbuf();
  }
}

TrialRow findTrial(const SessionStore& store, const StudyOptions& o) {
  for (const auto& t : store.trials()) {
    if (t.participant == o.only && t.object == o.object && t.trial_index + 1 == o.trial) return t;
  }
  throw Error("no trial for participant '" + o.only + "', object '" + o.object + "', trial " +
              std::to_string(o.trial) + " in this study");
}

void runSkipOrRedo(const StudyOptions& o, bool skip) {
  const StudyDefinition def = loadStudyDefinition(o.study);
  SessionStore store(storeDir(o));
  checkSameDefinition(store, def);
  const TrialRow t = findTrial(store, o);
  if (skip) {
    store.skipTrial(t.id, o.reason);
  } else {
    store.redoCapture(t.id, o.reason);
  }
  std::cout << (skip ? "skipped " : "capture will be redone for ") << t.participant << " "
            << t.object << " trial " << o.trial << ": " << o.reason << "\n";
}

// The external runner's probe files of one trial (docs/external_runner.md): validated as a whole,
// stored, and the trial's metrics computed, as a resume would.
void runImportProbes(const StudyOptions& o) {
  const StudyDefinition def = loadStudyDefinition(o.study);
  SessionStore store(storeDir(o));
  checkSameDefinition(store, def);
  std::string ref = o.trial_ref;
  if (!ref.empty() && (ref[0] == 'T' || ref[0] == 't')) ref = ref.substr(1);
  std::int64_t id = 0;
  try {
    std::size_t used = 0;
    id = std::stoll(ref, &used);
    if (used != ref.size()) throw std::invalid_argument(ref);
  } catch (const std::exception&) {
    throw Error("--trial '" + o.trial_ref +
                "' is not a trial id; give the id plan.json names "
                "(\"trial\": 5 or \"trial_id\": \"T5\")");
  }
  const auto trials = store.trials();
  const auto it =
      std::find_if(trials.begin(), trials.end(), [&](const TrialRow& t) { return t.id == id; });
  if (it == trials.end()) throw Error("no trial " + o.trial_ref + " in '" + store.dir() + "'");
  if (it->step != TrialStep::kExecute ||
      (it->status != TrialStatus::kActive && it->status != TrialStatus::kPaused)) {
    throw Error("trial " + o.trial_ref + " (" + it->participant + ", " + it->object + ", trial " +
                std::to_string(it->trial_index + 1) + ") is " + toString(it->status) + " at step " +
                toString(it->step) +
                ", not waiting for its probes; run the study up to its execution step first");
  }
  auto backend = makeTrialBackend("external", def);
  auto* external = dynamic_cast<ExternalTrialBackend*>(backend.get());
  PALPATE_CHECK(external, "the 'external' backend is not the external backend");
  external->importFrom(o.probes_dir);
  ProtocolEngine engine(
      store, *backend,
      {"palpate study import-probes " + o.study + " --trial " + o.trial_ref + " " + o.probes_dir});
  const std::size_t before = store.probes(id).size();
  engine.begin(id, "", "");  // resumes a paused trial; an active one goes on
  const TrialStep step = engine.advance(id);
  const std::size_t after = store.probes(id).size();
  std::cout << "imported " << after - before << " new probe(s) (" << after
            << " stored in all) of trial " << id << " (" << it->participant << ", " << it->object
            << ", trial " << it->trial_index + 1 << "); the trial is at step " << toString(step)
            << "; continue with 'palpate study resume --backend external'\n";
}

const RegisterCommand kRegister("study", [](CLI::App& parent) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "study", "Run a human-baseline study (paper IV) over a crash-safe session store");
  cmd->require_subcommand(1);
  auto addStudy = [&](CLI::App* sub) {
    sub->add_option("study", o->study, "Study definition (YAML)")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("--store", o->store,
                    "Session store folder (default: STUDY.study beside the study file)");
  };
  CLI::App* create = cmd->add_subcommand("new", "Validate the study file and create its store");
  addStudy(create);
  create->callback([o] { runNew(*o); });

  for (const bool resume : {false, true}) {
    CLI::App* run = cmd->add_subcommand(
        resume ? "resume" : "run",
        resume ? "Continue an interrupted or paused study where it stopped"
               : "Run the study headless (creating its store if needed); Ctrl-C pauses");
    addStudy(run);
    run->add_option("--backend", o->backend,
                    "Trial backend: default the study file's (sim = the method on the simulated "
                    "robot); external = a lab's runner moves the arm (docs/external_runner.md); "
                    "fake = deterministic synthetic data for dry runs, not the method");
    run->add_option("--unattended", o->unattended,
                    "No operator: redo a failing trial's capture up to N times, then skip it "
                    "with the error as the reason (both recorded); 0 = stop at the error")
        ->check(CLI::Range(0, 10));
    run->add_option("--participant", o->participant,
                    "Play every participant headless: scripted:policy, scripted:oracle "
                    "(simulator: probes the whole pool, picks the most informative) or "
                    "scripted:PICK_FILE (recorded as scripted, left out of human analyses)");
    run->add_option("--only", o->only, "Run only this participant (pseudonymous id)");
    run->add_option("--wait-s", o->operation.wait_s,
                    "External backend: how long to wait for a trial's probe files (s, 0 = stop "
                    "at once); over the study file's operation.wait_s, not part of the study")
        ->check(CLI::Range(0.0, 86400.0));
    run->add_option("--poll-s", o->operation.poll_s,
                    "External backend: how often to look for probe files while waiting (s)")
        ->check(CLI::Range(0.001, 60.0));
    run->callback([o, resume] { runOrResume(*o, resume); });
  }

  CLI::App* status = cmd->add_subcommand("status", "Progress of each participant (read-only)");
  addStudy(status);
  status->add_flag("--json", o->json, "Print the status as JSON");
  status->callback([o] { runStatus(*o); });

  CLI::App* exp = cmd->add_subcommand("export", "Tidy CSV and JSON of everything recorded");
  addStudy(exp);
  exp->add_option("--out", o->out, "Output folder")->required();
  exp->callback([o] { runExport(*o); });

  CLI::App* rep = cmd->add_subcommand("report", "Table I, Fig. 7 data, agreement, report.md");
  addStudy(rep);
  rep->add_option("--out", o->out, "Output folder")->required();
  rep->add_flag("--include-scripted", o->include_scripted, "Include scripted participants");
  rep->add_flag("--include-pilot", o->include_pilot, "Include pilot (rehearsal) data");
  rep->add_flag("--print", o->print, "Also print the report (Table I, Fig. 7 data) to stdout");
  rep->callback([o] { runReport(*o); });

  for (const bool skip : {true, false}) {
    CLI::App* s = cmd->add_subcommand(
        skip ? "skip" : "redo-capture",
        skip ? "Skip a trial, with a reason" : "Discard a trial's capture (before execution)");
    addStudy(s);
    s->add_option("--participant", o->only, "Participant id")->required();
    s->add_option("--object", o->object, "Object name")->required();
    s->add_option("--trial", o->trial, "Trial number (1-based)")
        ->required()
        ->check(wholeNumberIn(1, 1000000, "a trial number, 1-based"));
    s->add_option("--reason", o->reason, "Why (recorded)")->required();
    s->callback([o, skip] { runSkipOrRedo(*o, skip); });
  }

  CLI::App* imp = cmd->add_subcommand(
      "import-probes", "Import an external runner's probe files for a trial waiting at execution");
  addStudy(imp);
  imp->add_option("--trial", o->trial_ref, "Trial id, as plan.json names it (5 or T5)")->required();
  imp->add_option("probes", o->probes_dir, "Folder of probe files (docs/external_runner.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  imp->callback([o] { runImportProbes(*o); });
});

}  // namespace
}  // namespace palpate::app

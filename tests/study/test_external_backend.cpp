// The external backend: the simulator acting as the external runner (reading plan.json, writing
// probe files) gives the store and the figures of the in-process sim backend; malformed probe
// files are refused with the file and the field named, and nothing is imported.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/export.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/sim_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

// Two objects x one trial, one participant; `external` is the backend_params.external block.
std::string studyYaml(const std::string& external = "") {
  return "palpate_study: 1\n"
         "title: External runner round trip\n"
         "seed: 23\n"
         "backend: sim\n"
         "trials_per_object: 1\n"
         "conditions: [algorithm, random, top_ranked]\n" +
         (external.empty() ? std::string() : "backend_params:\n  external:\n" + external) +
         "method:\n  selection: {n_per_pose: 3}\n"
         "objects:\n"
         "  - {name: mug, abbreviation: mug, mesh: " +
         testing::ycb("025_mug.ply") +
         "}\n"
         "  - {name: apple, abbreviation: ap, mesh: " +
         testing::ycb("013_apple.ply") +
         "}\n"
         "participants:\n  - id: P01\n";
}

// The simulator as a lab's runner would be: reads plan.json, "executes" every grasp on the
// simulated arm, writes one probe file per grasp in the documented format.
void runPlan(const std::string& plan_path, SimTrialBackend& sim) {
  const ExecutionPlan plan = readExecutionPlan(plan_path);
  CaptureResult capture;
  capture.source = plan.capture_source;
  capture.base_from_camera = plan.base_from_camera;
  for (const PlannedGrasp& g : plan.grasps) {
    Grasp grasp;
    grasp.id = g.grasp_id;
    grasp.frame = g.base_from_grasp;
    grasp.width = g.width_m;
    const ProbeResult r = sim.probe(capture, grasp, g.seed);
    ProbeFile f;
    f.study_id = plan.study_id;
    f.trial_id = plan.trial_key;
    f.observation = r;
    f.observation.grasp_id = g.grasp_id;
    for (int k = 0; k < 2; ++k) {
      PadFrame frame;
      frame.t_s = 0.01 * g.order;
      frame.pressure_kpa = r.pads[k].pressure_kpa;
      f.frames[k].push_back(frame);
    }
    fs::create_directories(plan.probes_dir);
    writeProbeFile((fs::path(plan.probes_dir) / probeFileName(g.grasp_id)).string(), f);
  }
}

// Runs every plan.json of a store that has no probe files yet, until `stop`.
void runnerLoop(const std::string& store_dir, SimTrialBackend& sim, std::atomic<bool>& stop,
                std::atomic<int>& plans) {
  std::set<std::string> done;
  while (!stop.load()) {
    std::error_code ec;
    const fs::path exec = fs::path(store_dir) / "execution";
    if (fs::is_directory(exec, ec)) {
      for (const auto& e : fs::directory_iterator(exec, ec)) {
        const fs::path plan = e.path() / "plan.json";
        if (!fs::exists(plan) || done.count(plan.string())) continue;
        runPlan(plan.string(), sim);
        done.insert(plan.string());
        ++plans;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The backends a program offers (app/src/main.cpp registers the same).
class ExternalBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    registerSimulationBackends();
    registerExternalBackend();
  }
};

RunSummary runWith(SessionStore& store, TrialBackend& backend) {
  ProtocolEngine engine(store, backend);
  return runStudy(engine,
                  [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); });
}

TEST_F(ExternalBackend, TheSimulatorAsRunnerGivesTheSimBackendsStoreAndFigures) {
  TempDir dir;
  const std::string yaml =
      testing::writeFile(dir / "study.yaml", studyYaml("    wait_s: 600\n    poll_s: 0.02\n"));
  const StudyDefinition def = loadStudyDefinition(yaml);

  SessionStore::create(dir / "sim", def);
  SessionStore sim_store(dir / "sim");
  auto sim = makeTrialBackend("sim", def);
  EXPECT_EQ(runWith(sim_store, *sim).trials_remaining, 0u);

  SessionStore::create(dir / "ext", def);
  SessionStore ext_store(dir / "ext");
  auto external = makeTrialBackend("external", def);
  EXPECT_EQ(external->name(), "external");
  SimTrialBackend runner_sim(def, simBackendParams(def));
  std::atomic<bool> stop{false};
  std::atomic<int> plans{0};
  std::thread runner([&] { runnerLoop(dir / "ext", runner_sim, stop, plans); });
  RunSummary s;
  try {
    s = runWith(ext_store, *external);
  } catch (...) {
    stop = true;
    runner.join();
    throw;
  }
  stop = true;
  runner.join();
  EXPECT_EQ(s.trials_remaining, 0u);
  EXPECT_EQ(plans.load(), 2);

  for (const auto& t : ext_store.trials()) {
    EXPECT_EQ(t.status, TrialStatus::kDone);
    EXPECT_FALSE(ext_store.probes(t.id).empty());
  }
  const std::string a = testing::comparableDump(sim_store);
  const std::string b = testing::comparableDump(ext_store);
  EXPECT_TRUE(a == b) << testing::firstDifference(a, b);

  AnalysisOptions ao;
  ao.include_scripted = true;
  ao.include_pilot = true;
  writeReport(sim_store, dir / "sim_report", ao);
  writeReport(ext_store, dir / "ext_report", ao);
  for (const char* file : {"table1.csv", "fig7.csv"}) {
    const std::string x = readText(dir / ("sim_report/" + std::string(file)));
    const std::string y = readText(dir / ("ext_report/" + std::string(file)));
    EXPECT_FALSE(x.empty()) << file;
    EXPECT_EQ(x, y) << file;
  }
}

// A trial waiting for its runner: the run stops at the execution step naming the plan; the probe
// files are imported later, and the study resumes to the end.
TEST_F(ExternalBackend, WaitsForTheRunnerThenImportsAndResumes) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", studyYaml());
  const StudyDefinition def = loadStudyDefinition(yaml);
  SessionStore::create(dir / "ext", def);
  SimTrialBackend runner_sim(def, simBackendParams(def));
  int rounds = 0;
  for (;; ++rounds) {
    ASSERT_LT(rounds, 5) << "the study did not finish";
    SessionStore store(dir / "ext");
    auto external = makeTrialBackend("external", def);
    std::string waiting;
    try {
      if (runWith(store, *external).trials_remaining == 0) break;
    } catch (const Error& e) {
      waiting = e.what();
    }
    ASSERT_THAT(waiting, HasSubstr("waits for the external runner")) << waiting;
    ASSERT_THAT(waiting, HasSubstr("plan.json"));
    // The runner works on its own folder; the files are given later (import-probes does this).
    std::int64_t trial = -1;
    for (const auto& t : store.trials()) {
      if (t.step == TrialStep::kExecute) trial = t.id;
    }
    ASSERT_GE(trial, 0);
    const std::string plan = dir / ("ext/execution/trial_" + std::to_string(trial) + "/plan.json");
    ASSERT_TRUE(fs::exists(plan));
    runPlan(plan, runner_sim);
  }
  SessionStore store(dir / "ext");
  for (const auto& t : store.trials()) EXPECT_EQ(t.status, TrialStatus::kDone);
  EXPECT_EQ(rounds, 2);
}

// The plan of the first trial of a fresh store, with the runner's files written to `probes`.
struct WaitingTrial {
  std::int64_t trial = -1;
  ExecutionPlan plan;
};
WaitingTrial firstWaitingTrial(const TempDir& dir, const StudyDefinition& def, SimTrialBackend& sim,
                               const std::string& probes) {
  SessionStore::create(dir / "ext", def);
  SessionStore store(dir / "ext");
  auto external = makeTrialBackend("external", def);
  EXPECT_THROW(runWith(store, *external), Error);
  WaitingTrial w;
  for (const auto& t : store.trials()) {
    if (t.step == TrialStep::kExecute) w.trial = t.id;
  }
  const std::string plan_path =
      dir / ("ext/execution/trial_" + std::to_string(w.trial) + "/plan.json");
  w.plan = readExecutionPlan(plan_path);
  // The runner writes where it is told, here a folder of its own.
  ExecutionPlan moved = w.plan;
  moved.probes_dir = probes;
  writeExecutionPlan(dir / "moved_plan.json", moved);
  runPlan(dir / "moved_plan.json", sim);
  return w;
}

// Imports `probes` into the waiting trial as `palpate study import-probes` does.
void importProbes(const TempDir& dir, const StudyDefinition& def, std::int64_t trial,
                  const std::string& probes) {
  SessionStore store(dir / "ext");
  auto backend = makeTrialBackend("external", def);
  dynamic_cast<ExternalTrialBackend&>(*backend).importFrom(probes);
  ProtocolEngine engine(store, *backend);
  engine.begin(trial, "", "");
  engine.advance(trial);
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}
void writeJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream(path) << j.dump(1);
}

TEST_F(ExternalBackend, MalformedProbeFilesAreRefusedNamingFileAndFieldAndNothingIsImported) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "study.yaml", studyYaml()));
  SimTrialBackend sim(def, simBackendParams(def));
  const std::string probes = dir / "probes";
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, probes);
  ASSERT_FALSE(w.plan.grasps.empty());
  const int first = w.plan.grasps.front().grasp_id;
  const std::string file = probes + "/" + probeFileName(first);
  const nlohmann::json good = readJson(file);

  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> spoil;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"wrong grasp id", [](nlohmann::json& j) { j["grasp_id"] = 987654; }, "'grasp_id'"},
      {"wrong taxel count",
       [](nlohmann::json& j) { j["pads"][1]["frames"][0]["pressure_kpa"][3].erase(0); },
       "'pads[1].frames[0].pressure_kpa[3]'"},
      {"non-finite pressure",
       [](nlohmann::json& j) { j["pads"][0]["frames"][0]["pressure_kpa"][2][5] = "nan"; },
       "'pads[0].frames[0].pressure_kpa[2][5]'"},
      {"missing pad", [](nlohmann::json& j) { j["pads"].erase(1); }, "'pads'"},
      {"wrong trial", [](nlohmann::json& j) { j["trial_id"] = "T999"; }, "'trial_id'"},
  };
  for (const auto& c : cases) {
    nlohmann::json bad = good;
    c.spoil(bad);
    writeJson(file, bad);
    try {
      importProbes(dir, def, w.trial, probes);
      ADD_FAILURE() << c.what << ": imported";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file)) << c.what;
      EXPECT_THAT(e.what(), HasSubstr(c.field)) << c.what << ": " << e.what();
    }
    SessionStore store(dir / "ext");
    EXPECT_TRUE(store.probes(w.trial).empty()) << c.what << ": something was imported";
    EXPECT_EQ(store.trial(w.trial).step, TrialStep::kExecute) << c.what;
  }
  // The real file imports, and the trial gets its metrics.
  writeJson(file, good);
  importProbes(dir, def, w.trial, probes);
  SessionStore store(dir / "ext");
  EXPECT_EQ(store.probes(w.trial).size(), w.plan.grasps.size());
  EXPECT_EQ(store.trial(w.trial).status, TrialStatus::kDone);
}

// A runner that stopped half-way: what it wrote is imported and kept, the trial waits for the
// rest; the full folder later (the imported files included) completes it.
TEST_F(ExternalBackend, APartialFolderIsImportedAndKeptAndTheRestFollows) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "study.yaml", studyYaml()));
  SimTrialBackend sim(def, simBackendParams(def));
  const std::string probes = dir / "probes";
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, probes);
  ASSERT_GE(w.plan.grasps.size(), 2u);
  const std::string last = probes + "/" + probeFileName(w.plan.grasps.back().grasp_id);
  const std::string aside = dir / "aside.json";
  fs::rename(last, aside);
  const std::string waiting = testing::errorOf([&] { importProbes(dir, def, w.trial, probes); });
  EXPECT_THAT(waiting, HasSubstr("waits for the external runner"));
  EXPECT_THAT(waiting, HasSubstr("grasps " + std::to_string(w.plan.grasps.back().grasp_id)));
  EXPECT_THAT(waiting, HasSubstr("already imported are kept"));
  {
    SessionStore store(dir / "ext");
    EXPECT_EQ(store.probes(w.trial).size(), w.plan.grasps.size() - 1);
    EXPECT_EQ(store.trial(w.trial).step, TrialStep::kExecute);
  }
  fs::rename(aside, last);
  importProbes(dir, def, w.trial, probes);
  SessionStore store(dir / "ext");
  EXPECT_EQ(store.probes(w.trial).size(), w.plan.grasps.size());
  EXPECT_EQ(store.trial(w.trial).status, TrialStatus::kDone);
}

// A file cut off mid-write is refused by an import (it does not wait), naming the file.
TEST_F(ExternalBackend, ATruncatedProbeFileIsRefusedAndNothingIsImported) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "study.yaml", studyYaml()));
  SimTrialBackend sim(def, simBackendParams(def));
  const std::string probes = dir / "probes";
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, probes);
  const std::string file = probes + "/" + probeFileName(w.plan.grasps.front().grasp_id);
  const std::string text = readText(file);
  std::ofstream(file, std::ios::trunc) << text.substr(0, text.size() / 2);
  const std::string e = testing::errorOf([&] { importProbes(dir, def, w.trial, probes); });
  EXPECT_THAT(e, HasSubstr(file));
  EXPECT_THAT(e, HasSubstr("cut off"));
  SessionStore store(dir / "ext");
  EXPECT_TRUE(store.probes(w.trial).empty());
}

// The backend is part of the store's identity: a study run with the external runner does not go
// on with the in-process simulator (their probes would mix in one report), and the reverse.
TEST_F(ExternalBackend, AStoreOfTheExternalBackendRefusesAnotherBackend) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "study.yaml", studyYaml()));
  SimTrialBackend sim(def, simBackendParams(def));
  firstWaitingTrial(dir, def, sim, dir / "probes");
  SessionStore store(dir / "ext");
  auto other = makeTrialBackend("sim", def);
  const std::string e = testing::errorOf([&] { ProtocolEngine engine(store, *other); });
  EXPECT_THAT(e, HasSubstr("was run with the 'external' backend"));

  SessionStore::create(dir / "sim", def);
  SessionStore sim_store(dir / "sim");
  { ProtocolEngine engine(sim_store, *other); }
  auto external = makeTrialBackend("external", def);
  EXPECT_THAT(testing::errorOf([&] { ProtocolEngine engine(sim_store, *external); }),
              HasSubstr("was run with the 'sim' backend"));
}

// A plan is never written with a non-finite pose, and one read back with it names the field.
TEST_F(ExternalBackend, ANonFinitePoseIsRefusedInPlans) {
  TempDir dir;
  ExecutionPlan plan;
  plan.trial_key = "T1";
  plan.trial = 1;
  PlannedGrasp g;
  g.grasp_id = 4;
  g.base_from_grasp.translation().x() = std::nan("");
  plan.grasps.push_back(g);
  const std::string path = dir / "plan.json";
  EXPECT_THAT(testing::errorOf([&] { writeExecutionPlan(path, plan); }),
              HasSubstr("grasp 4 has a non-finite pose"));
  EXPECT_FALSE(fs::exists(path));
  plan.grasps[0].base_from_grasp = Pose::Identity();
  writeExecutionPlan(path, plan);
  nlohmann::json j = readJson(path);
  j["grasps"][0]["base_from_grasp"][3] = "nan";
  writeJson(path, j);
  const std::string e = testing::errorOf([&] { readExecutionPlan(path); });
  EXPECT_THAT(e, HasSubstr(path));
  EXPECT_THAT(e, HasSubstr("'grasps[0].base_from_grasp[3]'"));
}

// palpate study import-probes: a trial id that is none, or a trial not waiting for its probes,
// is refused (exit 2) with the remedy.
TEST_F(ExternalBackend, ImportProbesRefusesATrialThatDoesNotWait) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", studyYaml());
  fs::create_directories(dir / "probes");
  const std::string store = dir / "store";
  const auto run = palpate::testing::runCli("study new " + yaml + " --store " + store);
  ASSERT_EQ(run.code, 0) << run.output;
  const auto bad_id = palpate::testing::runCli("study import-probes " + yaml + " --store " + store +
                                               " --trial seven " + (dir / "probes"));
  EXPECT_EQ(bad_id.code, 2);
  EXPECT_THAT(bad_id.output, HasSubstr("--trial 'seven' is not a trial id"));
  const auto pending = palpate::testing::runCli("study import-probes " + yaml + " --store " +
                                                store + " --trial T1 " + (dir / "probes"));
  EXPECT_EQ(pending.code, 2);
  EXPECT_THAT(pending.output, HasSubstr("not waiting for its probes"));
}

// Issue 24 U8: `import-probes` said "imported 15" when 10 were new (the count was the trial's).
TEST_F(ExternalBackend, ImportProbesCountsTheNewProbesOnly) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", studyYaml());
  const StudyDefinition def = loadStudyDefinition(yaml);
  SimTrialBackend sim(def, simBackendParams(def));
  const std::string probes = dir / "probes";
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, probes);
  const std::size_t n = w.plan.grasps.size();
  ASSERT_GE(n, 2u);
  const std::string last = probes + "/" + probeFileName(w.plan.grasps.back().grasp_id);
  fs::rename(last, dir / "aside.json");
  EXPECT_THROW(importProbes(dir, def, w.trial, probes), Error);  // n - 1 kept, one missing
  fs::rename(dir / "aside.json", last);
  const auto r =
      palpate::testing::runCli("study import-probes " + yaml + " --store " + (dir / "ext") +
                               " --trial " + std::to_string(w.trial) + " " + probes);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("imported 1 new probe(s) (" + std::to_string(n) + " stored in all)"));
}

// Issue 24 S7: a fault message holding U+0000 reached probes.csv as a raw NUL byte.
TEST_F(ExternalBackend, AControlCharacterInAFaultIsEscapedInTheExport) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", studyYaml());
  const StudyDefinition def = loadStudyDefinition(yaml);
  SimTrialBackend sim(def, simBackendParams(def));
  const std::string probes = dir / "probes";
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, probes);
  const std::string file = probes + "/" + probeFileName(w.plan.grasps.front().grasp_id);
  nlohmann::json j = readJson(file);
  j["outcome"] = "fault";
  j["fault"] = {{"step", "approach"}, {"message", std::string("arm\0stop\x1b[2J", 12)}};
  for (auto& pad : j["pads"]) pad["frames"] = nlohmann::json::array();
  writeJson(file, j);
  importProbes(dir, def, w.trial, probes);
  const auto r = palpate::testing::runCli("study export " + yaml + " --store " + (dir / "ext") +
                                          " --out " + (dir / "export"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string csv = readText(dir / "export/probes.csv");
  EXPECT_THAT(csv, HasSubstr("arm\\u0000stop\\u001b[2J"));
  EXPECT_EQ(csv.find('\0'), std::string::npos);
  EXPECT_EQ(csv.find('\x1b'), std::string::npos);
}

TEST_F(ExternalBackend, PlanHasPosesWidthsAndOrder) {
  TempDir dir;
  const StudyDefinition def =
      loadStudyDefinition(testing::writeFile(dir / "study.yaml", studyYaml()));
  SimTrialBackend sim(def, simBackendParams(def));
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, dir / "probes");
  const ExternalBackendParams p = externalBackendParams(def);
  std::set<std::string> conditions;
  for (std::size_t i = 0; i < w.plan.grasps.size(); ++i) {
    const PlannedGrasp& g = w.plan.grasps[i];
    EXPECT_EQ(g.order, static_cast<int>(i));
    const Eigen::Vector3d back =
        g.base_from_grasp.translation() - g.base_from_pre_grasp.translation();
    EXPECT_NEAR(back.norm(), p.probe.pre_grasp_distance, 1e-9);
    EXPECT_NEAR(back.normalized().dot(g.base_from_grasp.linear().col(0)), 1.0, 1e-9);
    EXPECT_GT(g.width_m, 0.0);
    EXPECT_GE(g.open_width_m, g.width_m);
    EXPECT_GT(g.force_n, 0.0);
    for (const auto& c : g.conditions) conditions.insert(c);
  }
  EXPECT_EQ(conditions, (std::set<std::string>{"human", "algorithm", "random", "top_ranked"}));
  EXPECT_EQ(w.plan.trial_key, "T" + std::to_string(w.trial));
}

// The runner is asked for the study's squeeze force (method.probe.squeeze_force_n), as the
// simulator uses it, not the probe's built-in 20 N.
TEST_F(ExternalBackend, ThePlansForceIsTheStudysSqueezeForce) {
  TempDir dir;
  std::string yaml = studyYaml();
  const std::string method = "method:\n  selection: {n_per_pose: 3}\n";
  ASSERT_NE(yaml.find(method), std::string::npos);
  yaml.replace(yaml.find(method), method.size(),
               "method:\n  selection: {n_per_pose: 3}\n  probe: {squeeze_force_n: 60}\n");
  const StudyDefinition def = loadStudyDefinition(testing::writeFile(dir / "study.yaml", yaml));
  EXPECT_DOUBLE_EQ(externalBackendParams(def).probe.squeeze_force, 60.0);
  SimTrialBackend sim(def, simBackendParams(def));
  const WaitingTrial w = firstWaitingTrial(dir, def, sim, dir / "probes");
  ASSERT_FALSE(w.plan.grasps.empty());
  for (const PlannedGrasp& g : w.plan.grasps) EXPECT_DOUBLE_EQ(g.force_n, 60.0);
}

// A run that stops to wait for its runner exits 75 (EX_TEMPFAIL), records no fault, and `study
// status` names the trial and its plan; the plan's probes_dir is absolute although palpate was
// started with relative paths, so a runner started in any folder writes where palpate looks.
TEST_F(ExternalBackend, AWaitingRunExitsSeventyFiveAndItsPlanWorksFromAnyFolder) {
  TempDir dir;
  testing::writeFile(dir / "study.yaml", studyYaml());
  const std::string in_dir = "cd " + dir.path() + " && ";
  const std::string args = " --store rel --backend external --participant scripted:policy";
  const auto run = palpate::testing::runCli("study run study.yaml" + args + " --wait-s 0", in_dir);
  ASSERT_EQ(run.code, kExitTryAgainLater) << run.output;
  EXPECT_THAT(run.output, HasSubstr("waits for the external runner (no error: exit code 75)"));
  const std::string plan_path = dir / "rel/execution/trial_1/plan.json";
  EXPECT_THAT(run.output, HasSubstr(plan_path));
  const ExecutionPlan plan = readExecutionPlan(plan_path);
  EXPECT_EQ(plan.probes_dir, dir / "rel/execution/trial_1/probes");
  {
    SessionStore store(dir / "rel");
    EXPECT_EQ(plan.study_id, store.studyId());
    EXPECT_TRUE(
        testing::sql(store, "SELECT id FROM events WHERE kind = 'device_fault'").rows.empty());
  }
  const auto status = palpate::testing::runCli("study status study.yaml --store rel", in_dir);
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_THAT(status.output,
              HasSubstr("trial 1 waits for the external runner, plan '" + plan_path + "'"));
  // The runner reads the plan in another folder and writes where it says; the resume goes on.
  const fs::path here = fs::current_path();
  fs::current_path("/");
  const StudyDefinition def = loadStudyDefinition(dir / "study.yaml");
  SimTrialBackend sim(def, simBackendParams(def));
  runPlan(plan_path, sim);
  fs::current_path(here);
  const auto resumed =
      palpate::testing::runCli("study resume study.yaml" + args + " --wait-s 0", in_dir);
  EXPECT_EQ(resumed.code, kExitTryAgainLater) << resumed.output;  // the second trial waits
  EXPECT_THAT(resumed.output, HasSubstr("[1/2] P01"));
  EXPECT_THAT(resumed.output, Not(HasSubstr("\r")));  // progress on a pipe: whole lines
  {
    SessionStore store(dir / "rel");
    EXPECT_EQ(store.trial(1).status, TrialStatus::kDone);
    EXPECT_EQ(store.trial(2).step, TrialStep::kExecute);
  }
  // The report's n_a table lists the finished trial only.
  const auto report = palpate::testing::runCli(
      "study report study.yaml --store rel --out rep --include-scripted --include-pilot", in_dir);
  ASSERT_EQ(report.code, 0) << report.output;
  const std::string md = readText(dir / "rep/report.md");
  const std::string table = md.substr(md.find("## n_a per trial"));
  EXPECT_THAT(table, HasSubstr("| P01 |"));
  EXPECT_EQ(table.find("| P01 |"), table.rfind("| P01 |")) << table;
}

// Operational settings are not the study's identity: the `operation:` section may be added or
// changed after the store exists (and --wait-s given), any other change is refused.
TEST_F(ExternalBackend, TheOperationSectionMayChangeWithoutInvalidatingTheStore) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", studyYaml());
  const std::string args =
      " --store " + (dir / "s") + " --backend external --participant scripted:policy --wait-s 0";
  ASSERT_EQ(palpate::testing::runCli("study run " + yaml + args).code, kExitTryAgainLater);
  std::ofstream(yaml, std::ios::app) << "operation:   # how a run waits\n  wait_s: 0.2\n"
                                        "  poll_s: 0.05\n";
  EXPECT_EQ(loadStudyDefinition(yaml).operation.wait_s, 0.2);
  EXPECT_EQ(externalBackendParams(loadStudyDefinition(yaml)).poll_s, 0.05);
  const auto resumed = palpate::testing::runCli("study resume " + yaml + args);
  EXPECT_EQ(resumed.code, kExitTryAgainLater) << resumed.output;
  EXPECT_THAT(resumed.output, Not(HasSubstr("has changed")));
  std::string text = readText(yaml);  // the study itself: refused
  text.replace(text.find("round trip"), 10, "round trips");
  std::ofstream(yaml, std::ios::trunc) << text;
  const auto changed = palpate::testing::runCli("study resume " + yaml + args);
  EXPECT_EQ(changed.code, 2);
  EXPECT_THAT(changed.output, HasSubstr("has changed since the study store"));
  // A bad operational value is refused with its line.
  std::ofstream(yaml, std::ios::trunc) << studyYaml() << "operation:\n  wait_s: -4\n";
  EXPECT_THAT(testing::errorOf([&] { loadStudyDefinition(yaml); }),
              HasSubstr("field 'operation.wait_s': must be a number of seconds in [0, 86400]"));
}

TEST_F(ExternalBackend, SettingsAreChecked) {
  TempDir dir;
  auto load = [&](const std::string& external) {
    return externalBackendParams(
        loadStudyDefinition(testing::writeFile(dir / "s.yaml", studyYaml(external))));
  };
  EXPECT_EQ(load("    wait_s: 5\n").wait_s, 5.0);
  EXPECT_THROW(load("    wait_s: -1\n"), Error);
  EXPECT_THROW(load("    perception: external\n"), Error);
  EXPECT_THROW(load("    color: red\n"), Error);
}

}  // namespace
}  // namespace palpate::study

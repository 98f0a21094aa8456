// The external runner's exchange, version 2 (docs/external_runner.md "Format versions"): the
// probe file says its pressure unit (kPa only; another unit is refused with its conversion), the
// plan and every probe carry the study's id (a probe of another study is refused naming both),
// pressures past the pad's full scale are refused naming the pad, row and column, the move to the
// pre-grasp is a fault step of its own, and the doc's examples have the writer's fields.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

ExecutionPlan onePlan(const std::string& probes_dir) {
  ExecutionPlan plan;
  plan.study_id = "S00000000000000aa";
  plan.trial_key = "T3";
  plan.trial = 3;
  plan.participant = "P01";
  plan.object = "mug";
  plan.capture_source = "sim";
  plan.probes_dir = probes_dir;
  PlannedGrasp g;
  g.grasp_id = 12;
  g.conditions = {"human", "algorithm"};
  g.width_m = 0.04;
  g.open_width_m = 0.05;
  g.force_n = 20;
  g.seed = 99;
  plan.grasps = {g};
  return plan;
}

ProbeFile okProbe(const ExecutionPlan& plan) {
  ProbeFile p;
  p.study_id = plan.study_id;
  p.trial_id = plan.trial_key;
  p.observation.grasp_id = plan.grasps[0].grasp_id;
  p.observation.width_m = 0.039;
  for (int k = 0; k < 2; ++k) {
    PadFrame f;
    f.pressure_kpa(4, 7) = 12.5;
    p.frames[k].push_back(f);
  }
  return p;
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// A probe file as written, changed by `spoil`, read as a probe of `plan`'s trial.
std::string readSpoiled(const palpate::testing::TempDir& dir, const ExecutionPlan& plan,
                        const std::function<void(json&)>& spoil) {
  const std::string path = dir / "probe_12.json";
  writeProbeFile(path, okProbe(plan));
  json j = readJson(path);
  spoil(j);
  std::ofstream(path) << j.dump();
  return errorOf([&] { readProbeFile(path, plan.trial_key, plan.study_id); });
}

TEST(ExchangeFiles, AProbeInPsiIsRefusedWithTheConversionNamed) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  const std::string e = readSpoiled(dir, plan, [](json& j) { j["pressure_unit"] = "psi"; });
  EXPECT_THAT(e, HasSubstr("field 'pressure_unit'"));
  EXPECT_THAT(e, HasSubstr("multiply every pressure by 6.89476"));
  EXPECT_THAT(e, HasSubstr("1 psi = 6.89476 kPa"));
  EXPECT_THAT(readSpoiled(dir, plan, [](json& j) { j["pressure_unit"] = "Pa"; }),
              HasSubstr("multiply every pressure by 0.001"));
  EXPECT_THAT(readSpoiled(dir, plan, [](json& j) { j["pressure_unit"] = "furlongs"; }),
              HasSubstr("the pressures must be in kPa"));
  EXPECT_EQ(readSpoiled(dir, plan, [](json&) {}), "");  // as written: accepted
}

TEST(ExchangeFiles, AProbeWithoutAUnitIsRefused) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  const std::string e = readSpoiled(dir, plan, [](json& j) { j.erase("pressure_unit"); });
  EXPECT_THAT(e, HasSubstr("field 'pressure_unit': missing"));
  EXPECT_THAT(e, HasSubstr("probe_12.json"));
}

TEST(ExchangeFiles, AVersionOneFileIsRefusedSayingWhatChanged) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  const std::string e = readSpoiled(dir, plan, [](json& j) { j["format"] = "palpate probe 1"; });
  EXPECT_THAT(e, HasSubstr("field 'format'"));
  EXPECT_THAT(e, HasSubstr("before study_id, pressure_unit"));
  EXPECT_THAT(e, HasSubstr("Format versions"));
}

// M1 of issue 24: every study's first trial is T1, so the trial id alone cannot tell two studies
// apart; the study id does, and the folder is refused with both named.
TEST(ExchangeFiles, AProbeFileOfAnotherStudyIsRefusedNamingBothIds) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  ProbeFile other = okProbe(plan);
  other.study_id = "S00000000000000bb";
  writeProbeFile(dir / "probe_12.json", other);
  const std::string e = errorOf([&] { readProbeFolder(dir.path(), plan, {}, false); });
  EXPECT_THAT(e, HasSubstr("field 'study_id'"));
  EXPECT_THAT(e, HasSubstr("S00000000000000bb"));
  EXPECT_THAT(e, HasSubstr("S00000000000000aa"));
  EXPECT_THAT(e, HasSubstr("nothing was imported"));
  // The plan's own study id is read.
  writeProbeFile(dir / "probe_12.json", okProbe(plan));
  EXPECT_EQ(readProbeFolder(dir.path(), plan, {}, false).files.size(), 1u);
}

// S3 of issue 24: 1e6 kPa is no reading of a 34.47 kPa pad.
TEST(ExchangeFiles, APressurePastFullScaleIsRefusedNamingFilePadRowAndColumn) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  for (const double v : {1e6, 1e308, 36.3}) {
    const std::string e = readSpoiled(
        dir, plan, [&](json& j) { j["pads"][1]["frames"][0]["pressure_kpa"][2][5] = v; });
    EXPECT_THAT(e, HasSubstr("probe_12.json"));
    EXPECT_THAT(e, HasSubstr("'pads[1].frames[0].pressure_kpa[2][5]'"));
    EXPECT_THAT(e, HasSubstr("finger 1's pad, row 2, column 5"));
    EXPECT_THAT(e, HasSubstr("full scale 34.4738 kPa (accepted up to 36.1975 kPa)"));
  }
  const double top = PadGeometry{}.max_pressure_kpa * kPressureOverrangeFactor;
  EXPECT_EQ(readSpoiled(dir, plan,
                        [&](json& j) { j["pads"][0]["frames"][0]["pressure_kpa"][0][0] = top; }),
            "");
}

TEST(ExchangeFiles, TheMoveToThePreGraspIsAFaultStepOfItsOwn) {
  palpate::testing::TempDir dir("exchange");
  const ExecutionPlan plan = onePlan(dir.path());
  ProbeFile p = okProbe(plan);
  p.observation.ok = false;
  p.observation.fault_step = "pre_grasp";
  p.observation.fault = "arm: ACTION_ABORT before the pre-grasp";
  p.frames = {};
  writeProbeFile(dir / "probe_12.json", p);
  EXPECT_EQ(
      readProbeFile(dir / "probe_12.json", plan.trial_key, plan.study_id).observation.fault_step,
      "pre_grasp");
  EXPECT_THAT(readSpoiled(dir, plan,
                          [](json& j) {
                            j["outcome"] = "fault";
                            j["fault"] = {{"step", "reach"}, {"message", "x"}};
                          }),
              HasSubstr("must be pre_grasp, approach, close, squeeze, release or retreat"));
}

// The ```json blocks of docs/external_runner.md, in order.
std::vector<json> docExamples() {
  std::ifstream in(fs::path(PALPATE_TEST_DATA) / "../../docs/external_runner.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::vector<json> out;
  const std::regex block("```json\n([\\s\\S]*?)```");
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator();
       ++it) {
    out.push_back(json::parse((*it)[1].str()));  // throws: every example must be JSON
  }
  return out;
}

// The same keys at every level (objects key by key; arrays by their first element).
void expectSameFields(const json& doc, const json& written, const std::string& where) {
  if (written.is_object()) {
    ASSERT_TRUE(doc.is_object()) << where;
    for (const auto& [k, v] : written.items()) {
      ASSERT_TRUE(doc.contains(k)) << where << "." << k << " is written but not in the doc";
      expectSameFields(doc.at(k), v, where + "." + k);
    }
    for (const auto& [k, v] : doc.items()) {
      EXPECT_TRUE(written.contains(k)) << where << "." << k << " is in the doc but not written";
    }
  } else if (written.is_array() && !written.empty() && !doc.empty()) {
    ASSERT_TRUE(doc.is_array()) << where;
    expectSameFields(doc.at(0), written.at(0), where + "[0]");
  } else {
    EXPECT_EQ(doc.type_name(), std::string(written.type_name())) << where;
  }
}

TEST(ExchangeFiles, TheDocsExamplesHaveTheWritersFields) {
  palpate::testing::TempDir dir("exchange");
  const std::vector<json> examples = docExamples();
  auto find = [&](const char* format, bool fault) {
    for (const auto& e : examples) {
      if (e.value("format", "") == format && e.contains("fault") == fault) return e;
    }
    ADD_FAILURE() << "no example of " << format << (fault ? " (fault)" : "") << " in the doc";
    return json();
  };
  const ExecutionPlan plan = onePlan(dir.path());
  writeExecutionPlan(dir / "plan.json", plan);
  expectSameFields(find(kPlanFormat, false), readJson(dir / "plan.json"), "plan");
  ProbeFile ok = okProbe(plan);
  ok.device = {{"note", "anything"}};
  writeProbeFile(dir / "ok.json", ok);
  json written = readJson(dir / "ok.json");
  json doc_ok = find(kProbeFormat, false);
  written.erase("device");  // free-form: the doc may show any
  doc_ok.erase("device");
  expectSameFields(doc_ok, written, "probe");
  ProbeFile fault = okProbe(plan);
  fault.observation.ok = false;
  fault.observation.fault_step = "approach";
  fault.observation.fault = "arm: ACTION_ABORT";
  fault.frames = {};
  writeProbeFile(dir / "fault.json", fault);
  json doc_fault = find(kProbeFormat, true);
  doc_fault.erase("device");
  expectSameFields(doc_fault, readJson(dir / "fault.json"), "fault probe");
  // The doc's examples are read by the readers as they are (the probes against the plan).
  std::ofstream(dir / "doc_plan.json") << find(kPlanFormat, false).dump();
  const ExecutionPlan doc_plan = readExecutionPlan(dir / "doc_plan.json");
  std::ofstream(dir / "doc_ok.json") << find(kProbeFormat, false).dump();
  EXPECT_NO_THROW(readProbeFile(dir / "doc_ok.json", doc_plan.trial_key, doc_plan.study_id));
}

}  // namespace
}  // namespace palpate

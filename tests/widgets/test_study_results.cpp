// The study's analysis in the comparison widgets' shape, and the report's plots rendered headless.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/study/export.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/widgets/study_results.h"
#include "study_test_util.h"

namespace palpate::widgets {
namespace {

namespace fs = std::filesystem;

TEST(StudyResults, TableOneCellsLandInTheirObjectColumnAndTrialRow) {
  study::TableOne t;
  t.objects = {{"mug", "mug"}, {"apple", "ap"}, {"box", "box"}};
  t.trials = 2;
  t.conditions = {"algorithm", "random"};
  study::TableOneCell c;
  c.condition = "algorithm";
  c.object = "apple";
  c.trial = 2;
  c.grasps = 3;
  c.position_error_m = 0.012;
  c.orientation_error_phi = 0.4;
  t.cells.push_back(c);
  c.condition = "random";  // another condition: not in the algorithm's table
  c.object = "mug";
  c.trial = 1;
  c.position_error_m = 9;
  t.cells.push_back(c);
  const Table1Data d = table1FromStudy(t, "algorithm");
  EXPECT_EQ(d.objects, (std::vector<std::string>{"mug", "ap", "box"}));
  ASSERT_EQ(d.position_error_m.size(), 2u);
  EXPECT_DOUBLE_EQ(d.position_error_m[1][1], 0.012);
  EXPECT_DOUBLE_EQ(d.orientation_error_phi[1][1], 0.4);
  EXPECT_TRUE(std::isnan(d.position_error_m[0][0]));
  EXPECT_TRUE(std::isnan(d.position_error_m[1][0]));
  EXPECT_NO_THROW(validateTable1(d));
}

TEST(StudyResults, Fig7RowsBecomeCosineBarsAndEntropyPairs) {
  const std::vector<study::ObjectColumn> objects = {{"mug", "mug"}, {"apple", "ap"}};
  std::vector<study::Fig7Row> rows;
  auto row = [&](std::string cond, std::string obj, int trial, std::string q, double mean,
                 double se, std::size_t n) {
    study::Fig7Row r;
    r.condition = cond;
    r.object = obj;
    r.trial = trial;
    r.quantity = q;
    r.mean = mean;
    r.standard_error = se;
    r.n = n;
    rows.push_back(r);
  };
  row("algorithm", "", 1, "cosine_similarity", 0.8, 0.05, 6);
  row("algorithm", "", 2, "cosine_similarity", 0.7, 0.04, 6);
  row("algorithm", "apple", 2, "entropy_bits", 2.5, 0.2, 3);
  row("algorithm", "apple", 2, "human_entropy_bits", 2.1, 0.3, 3);
  row("random", "", 1, "cosine_similarity", 0.1, 0.1, 6);   // other condition: ignored
  row("algorithm", "mug", 1, "entropy_bits", 1.0, 0.0, 0);  // n = 0: missing
  const Fig7Data d = fig7FromStudy(rows, objects, 2, "algorithm");
  ASSERT_EQ(d.cosine.size(), 2u);
  EXPECT_DOUBLE_EQ(d.cosine[0].mean, 0.8);
  EXPECT_DOUBLE_EQ(d.cosine[1].standard_error, 0.04);
  EXPECT_DOUBLE_EQ(d.algorithm_entropy[1][1].mean, 2.5);
  EXPECT_DOUBLE_EQ(d.human_entropy[1][1].mean, 2.1);
  EXPECT_TRUE(std::isnan(d.algorithm_entropy[0][0].mean));
  EXPECT_NO_THROW(validateFig7(d));
  EXPECT_THROW(fig7FromStudy(rows, objects, 0, "algorithm"), Error);
}

TEST(StudyResults, ReportPlotsAreWrittenHeadlessFromAFinishedStudy) {
  palpate::testing::TempDir dir;
  const std::string yaml = dir / "study.yaml";
  std::ofstream(yaml) << palpate::testing::guiStudyYaml(0.0, 2);
  const study::StudyDefinition def = study::loadStudyDefinition(yaml);
  const std::string store_dir = dir / "store";
  study::SessionStore::create(store_dir, def);
  {
    study::SessionStore store(store_dir);
    study::FakeTrialBackend backend(study::fakeBackendParams(def.backend_params));
    study::ProtocolEngine engine(store, backend);
    const study::RunSummary s = study::runStudy(engine, [](const study::ParticipantRow& p) {
      return study::makeScriptedSubject("scripted:policy", p.code);
    });
    ASSERT_EQ(s.trials_remaining, 0u);
  }
  study::StoreOptions ro;
  ro.read_only = true;
  study::SessionStore store(store_dir, ro);
  study::AnalysisOptions ao;
  ao.include_scripted = true;
  ao.include_pilot = true;
  const std::string out = dir / "report";
  study::writeReport(store, out, ao);
  const auto files = writeStudyPlots(store, out, ao);
  // fig7_cosine + one entropy plot per trial (1), each as png, pdf, svg.
  ASSERT_EQ(files.size(), 6u);
  for (const auto& f : files) {
    EXPECT_TRUE(fs::exists(f)) << f;
    EXPECT_GT(fs::file_size(f), 500u) << f;
  }
  std::ifstream md(out + "/report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("![fig7_cosine.png](fig7_cosine.png)"), std::string::npos);
  const StudyResults r = loadStudyResults(store, "algorithm", ao);
  EXPECT_GT(r.records, 0u);
  EXPECT_TRUE(std::isfinite(r.fig7.cosine.at(0).mean));
}

}  // namespace
}  // namespace palpate::widgets

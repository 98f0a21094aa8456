#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/study/analysis.h"
#include "palpate/study/export.h"
#include "palpate/study/session_store.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;

// Same value or both missing.
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

class ExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    yaml_ = testing::writeFile(*dir_ / "study.yaml", testing::smallStudyYaml(2));
    const auto r = palpate::testing::runCli("study run " + yaml_ +
                                            " --backend fake "
                                            "--participant scripted:policy");
    ASSERT_EQ(r.code, 0) << r.output;
    store_ = *dir_ / "study.study";
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
  static std::string yaml_, store_;
};
TempDir* ExportTest::dir_ = nullptr;
std::string ExportTest::yaml_, ExportTest::store_;

TEST_F(ExportTest, MetricsCsvReimportsToTheSameNumbersAndTheSameTableOne) {
  StoreOptions ro;
  ro.read_only = true;
  SessionStore store(store_, ro);
  const ExportSummary s = exportStudy(store, *dir_ / "export");
  EXPECT_EQ(s.trials, 12u);
  const auto original = loadMetricRecords(store);
  const auto imported = importMetricsCsv(*dir_ / "export/metrics.csv");
  ASSERT_EQ(imported.size(), original.size());
  ASSERT_GT(original.size(), 0u);
  std::size_t missing = 0;
  for (std::size_t i = 0; i < original.size(); ++i) {
    const auto &a = original[i], &b = imported[i];
    EXPECT_EQ(a.participant, b.participant);
    EXPECT_EQ(a.subject_kind, b.subject_kind);
    EXPECT_EQ(a.object, b.object);
    EXPECT_EQ(a.trial, b.trial);
    EXPECT_EQ(a.condition, b.condition);
    EXPECT_EQ(a.grasp_id, b.grasp_id);
    EXPECT_EQ(a.human_grasp_id, b.human_grasp_id);
    EXPECT_TRUE(same(a.position_error_m, b.position_error_m));
    EXPECT_TRUE(same(a.orientation_error_phi, b.orientation_error_phi));
    EXPECT_TRUE(same(a.orientation_error_geodesic_rad, b.orientation_error_geodesic_rad));
    EXPECT_TRUE(same(a.orientation_error_jaw_symmetric_rad, b.orientation_error_jaw_symmetric_rad));
    EXPECT_TRUE(same(a.cosine_similarity, b.cosine_similarity));
    EXPECT_TRUE(same(a.entropy_bits, b.entropy_bits));
    EXPECT_TRUE(same(a.human_entropy_bits, b.human_entropy_bits));
    EXPECT_EQ(a.missing_reason, b.missing_reason);
    missing += std::isnan(a.cosine_similarity);
  }
  EXPECT_GT(missing, 0u);  // faulted probes (10%) exercise the NA path
  AnalysisOptions o;
  o.include_scripted = true;
  const auto objects = loadObjectColumns(store);
  const TableOne t1 = computeTableOne(original, objects, 2, o);
  const TableOne t2 = computeTableOne(imported, objects, 2, o);
  ASSERT_EQ(t1.cells.size(), 18u);  // 3 conditions x 3 objects x 2 trials
  ASSERT_EQ(t2.cells.size(), t1.cells.size());
  for (std::size_t i = 0; i < t1.cells.size(); ++i) {
    EXPECT_EQ(t1.cells[i].position_error_m, t2.cells[i].position_error_m);
    EXPECT_EQ(t1.cells[i].orientation_error_phi, t2.cells[i].orientation_error_phi);
    EXPECT_EQ(t1.cells[i].participants, 2u);
  }
  const auto f1 = computeFig7(original, objects, 2, o), f2 = computeFig7(imported, objects, 2, o);
  ASSERT_EQ(f1.size(), f2.size());
  for (std::size_t i = 0; i < f1.size(); ++i) {
    EXPECT_TRUE(same(f1[i].mean, f2[i].mean));
    EXPECT_TRUE(same(f1[i].standard_error, f2[i].standard_error));
  }
}

TEST_F(ExportTest, TidyFilesHaveTheirDocumentedColumnsAndOneRowPerObservation) {
  StoreOptions ro;
  ro.read_only = true;
  SessionStore store(store_, ro);
  exportStudy(store, *dir_ / "export2");
  const CsvTable probes = readCsv(*dir_ / "export2/probes.csv");
  EXPECT_EQ(probes.rows.size(),
            static_cast<std::size_t>(std::get<std::int64_t>(
                testing::sql(store, "SELECT COUNT(*) FROM probes").rows[0][0])));
  probes.column("pad0_peak_kpa");
  const CsvTable taxels = readCsv(*dir_ / "export2/taxels.csv");
  std::size_t ok = 0;
  for (const auto& r : probes.rows) ok += r[probes.column("ok")] == "1";
  EXPECT_EQ(taxels.rows.size(), ok * 2 * 180);  // 2 pads x 10 x 18 taxels per good probe
  const CsvTable grasps = readCsv(*dir_ / "export2/grasps.csv");
  for (const char* c : {"set", "rank", "grasp_id", "x_m", "qw", "width_m", "reachable"}) {
    grasps.column(c);
  }
  const CsvTable events = readCsv(*dir_ / "export2/events.csv");
  EXPECT_GT(events.rows.size(), 12u * 10);
  const CsvTable trials = readCsv(*dir_ / "export2/trials.csv");
  ASSERT_EQ(trials.rows.size(), 12u);
  for (const auto& r : trials.rows) {
    EXPECT_EQ(r[trials.column("status")], "done");
    EXPECT_EQ(r[trials.column("subject_kind")], "scripted");
    EXPECT_EQ(r[trials.column("cloud_checksum_fnv1a64")].size(), 16u);
  }
  const auto json = palpate::testing::readJsonFile(*dir_ / "export2/study.json");
  EXPECT_EQ(json["trials"].size(), 12u);
  EXPECT_EQ(json["sessions"].size(), 1u);
  EXPECT_FALSE(json["sessions"][0]["git_revision"].get<std::string>().empty());
  EXPECT_EQ(json["study"][0]["seed"], 7);
  EXPECT_TRUE(fs::exists(*dir_ / "export2/README.md"));
}

TEST_F(ExportTest, ReportCommandWritesTableOneInThePapersLayout) {
  const auto r = palpate::testing::runCli("study report " + yaml_ + " --out " + (*dir_ / "report") +
                                          " --include-scripted");
  ASSERT_EQ(r.code, 0) << r.output;
  const CsvTable t1 = readCsv(*dir_ / "report/table1.csv");
  EXPECT_EQ(t1.rows.size(), 18u);
  for (const auto& row : t1.rows) {
    EXPECT_FALSE(row[t1.column("position_error_m")].empty());
    EXPECT_FALSE(row[t1.column("orientation_error_phi")].empty());
  }
  const CsvTable f7 = readCsv(*dir_ / "report/fig7.csv");
  EXPECT_GT(f7.rows.size(), 0u);
  const CsvTable ag = readCsv(*dir_ / "report/agreement.csv");
  EXPECT_EQ(ag.rows.size(), 6u);
  std::ifstream md(*dir_ / "report/report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  // Scripted participants are named as such, not as humans.
  EXPECT_THAT(text, HasSubstr("| | Participant (scripted: policy) vs. | mug | box | ap |"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("Human baseline")));
  EXPECT_THAT(text, HasSubstr("| Position error (m) | Ours (trial 1) |"));
  EXPECT_THAT(text, HasSubstr("Inter-participant agreement"));
  // Without --include-scripted the scripted rows are left out, and the report says so.
  const auto human =
      palpate::testing::runCli("study report " + yaml_ + " --out " + (*dir_ / "report_human"));
  ASSERT_EQ(human.code, 0) << human.output;
  EXPECT_THAT(human.output, HasSubstr("Table I with 0 cell(s)"));
}

TEST_F(ExportTest, StatusReportsProgressAsJson) {
  const auto r = palpate::testing::runCli("study status " + yaml_ + " --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["trials"], 12);
  EXPECT_EQ(j["finished"], 12);
  EXPECT_EQ(j["integrity"], "ok");
  EXPECT_EQ(j["participants"][1]["done"], 6);
}

}  // namespace
}  // namespace palpate::study

// Operational settings (the study file's `operation:` section) are not part of a study's
// identity, and a report whose filters leave every metric row out says so with the flags that
// include them (issue 27, points 6 and 7).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cli_runner.h"
#include "palpate/study/study_definition.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

TEST(OperationSettings, TheOperationBlockIsLeftOutOfTheIdentityAndNothingElse) {
  const std::string base = "palpate_study: 1\ntitle: T\nseed: 3\n";
  EXPECT_EQ(identityText(base), base);
  EXPECT_EQ(identityText(base + "operation:\n  wait_s: 5\n\n  # a note\n  poll_s: 1\n"), base);
  EXPECT_EQ(identityText("operation: {wait_s: 5}\n" + base), base);
  EXPECT_EQ(identityText(base + "operation:\n  wait_s: 5\nparticipants: []\n"),
            base + "participants: []\n");
  // Not the block: a key that only starts with the word, or an indented one.
  EXPECT_EQ(identityText(base + "operations: 1\n"), base + "operations: 1\n");
  EXPECT_EQ(identityText(base + "method:\n  operation: 1\n"), base + "method:\n  operation: 1\n");
  EXPECT_EQ(definitionHash(base), definitionHash(base + "operation:\n  wait_s: 5\n"));
  EXPECT_NE(definitionHash(base), definitionHash(base + "pilot: true\n"));
  // No trailing newline.
  EXPECT_EQ(identityText("title: T"), "title: T");
}

TEST(OperationSettings, UnknownOrOutOfRangeKeysAreRefusedWithTheirLine) {
  TempDir dir;
  const std::string yaml =
      testing::writeFile(dir / "s.yaml", testing::smallStudyYaml(1, "operation:\n  wait_for: 5\n"));
  EXPECT_THAT(testing::errorOf([&] { loadStudyDefinition(yaml); }),
              HasSubstr("field 'operation.wait_for': unknown key; the keys allowed here are: "
                        "wait_s, poll_s"));
  testing::writeFile(yaml, testing::smallStudyYaml(1, "operation:\n  poll_s: 0\n"));
  const std::string e = testing::errorOf([&] { loadStudyDefinition(yaml); });
  EXPECT_THAT(e, HasSubstr("field 'operation.poll_s': must be a number of seconds in (0, 60]"));
  EXPECT_THAT(e, HasSubstr("s.yaml:"));
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ReportFilters, AReportWhoseFiltersLeaveEveryRowOutSaysSoAndNamesTheFlags) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", testing::smallStudyYaml(1));
  const auto run = palpate::testing::runCli("study run " + yaml +
                                            " --backend fake --participant scripted:policy");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_THAT(run.output, Not(HasSubstr("\r")));  // not a terminal: one progress line each
  EXPECT_THAT(run.output, HasSubstr("[6/6] P01"));
  const auto empty = palpate::testing::runCli("study report " + yaml + " --out " + (dir / "r1"));
  ASSERT_EQ(empty.code, 0) << empty.output;
  EXPECT_THAT(empty.output, HasSubstr("note: the filters left every metric row out"));
  EXPECT_THAT(empty.output, HasSubstr("--include-scripted"));
  const std::string md = readText(dir / "r1/report.md");
  EXPECT_THAT(md, HasSubstr("Every metric row was left out by the report's filters"));
  EXPECT_THAT(md, HasSubstr("with --include-scripted to include them"));  // not pilot data
  const auto full = palpate::testing::runCli("study report " + yaml + " --out " + (dir / "r2") +
                                             " --include-scripted");
  ASSERT_EQ(full.code, 0) << full.output;
  EXPECT_THAT(full.output, Not(HasSubstr("note:")));
  EXPECT_THAT(readText(dir / "r2/report.md"), Not(HasSubstr("was left out")));
}

}  // namespace
}  // namespace palpate::study

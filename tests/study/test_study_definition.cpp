#include <filesystem>
#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// The message of the palpate::Error thrown by parsing `yaml`, or "" when it parses.
std::string parseError(const std::string& yaml, const std::string& path = "s.yaml") {
  try {
    parseStudyDefinition(yaml, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StudyDefinition, ParsesTheSmallStudyWithDefaults) {
  const StudyDefinition d = parseStudyDefinition(testing::smallStudyYaml(2), "s.yaml");
  EXPECT_EQ(d.title, "Test study");
  EXPECT_EQ(d.seed, 7u);
  EXPECT_EQ(d.trials_per_object, 2);
  ASSERT_EQ(d.objects.size(), 3u);
  EXPECT_EQ(d.objects[2].abbreviation, "ap");
  EXPECT_EQ(d.objects[0].capture, "sim");
  ASSERT_EQ(d.participants.size(), 2u);
  EXPECT_EQ(d.participants[1].id, "P02");
  EXPECT_EQ(d.conditions.size(), 3u);
  EXPECT_EQ(d.method["selection"]["n_per_pose"], 3);
  EXPECT_DOUBLE_EQ(d.backend_params["fake_fault_rate"].get<double>(), 0.1);
  EXPECT_EQ(d.counterbalance, Counterbalance::kBalancedLatinSquare);
}

TEST(StudyDefinition, TheBundledSampleStudyIsValid) {
  const std::string path = std::string(PALPATE_SAMPLES) + "/../studies/sample_study.yaml";
  const StudyDefinition d = loadStudyDefinition(path);
  EXPECT_EQ(d.objects.size(), 12u);
  EXPECT_EQ(d.trials_per_object, 2);
  for (const auto& o : d.objects) EXPECT_TRUE(std::filesystem::exists(o.mesh)) << o.mesh;
}

TEST(StudyDefinition, UnknownObjectInAnOrderNamesLineAndField) {
  const std::string yaml = testing::smallStudyYaml(0) +
                           "  - id: P01\n"
                           "    object_order: [mug, teapot, apple]\n";
  const std::string e = parseError(yaml);
  EXPECT_THAT(e, HasSubstr("s.yaml:20"));
  EXPECT_THAT(e, HasSubstr("participants[0].object_order"));
  EXPECT_THAT(e, HasSubstr("unknown object 'teapot'"));
}

TEST(StudyDefinition, NegativeTrialsAreRejectedWithTheLine) {
  std::string yaml = testing::smallStudyYaml(1);
  yaml.replace(yaml.find("trials_per_object: 2"), 20, "trials_per_object: -1");
  const std::string e = parseError(yaml);
  EXPECT_THAT(e, HasSubstr("s.yaml:5:"));
  EXPECT_THAT(e, HasSubstr("field 'trials_per_object'"));
  EXPECT_THAT(e, HasSubstr("-1"));
}

TEST(StudyDefinition, MissingMeshFileIsRejected) {
  std::string yaml = testing::smallStudyYaml(1);
  yaml.replace(yaml.find(testing::ycb("013_apple.ply")), testing::ycb("013_apple.ply").size(),
               "no/such/apple.ply");
  const std::string e = parseError(yaml);
  EXPECT_THAT(e, HasSubstr("objects[2].mesh"));
  EXPECT_THAT(e, HasSubstr("no/such/apple.ply"));
  EXPECT_THAT(e, HasSubstr("s.yaml:17:"));
}

TEST(StudyDefinition, SimulatedObjectWithoutMeshIsRejected) {
  std::string yaml = testing::smallStudyYaml(1);
  const std::string apple = ", mesh: " + testing::ycb("013_apple.ply");
  yaml.replace(yaml.find(apple), apple.size(), "");
  EXPECT_THAT(parseError(yaml), HasSubstr("objects[2].mesh': missing"));
}

TEST(StudyDefinition, DuplicateParticipantIsRejected) {
  const std::string yaml = testing::smallStudyYaml(1) + "  - id: P01\n";
  const std::string e = parseError(yaml);
  EXPECT_THAT(e, HasSubstr("participants[1].id"));
  EXPECT_THAT(e, HasSubstr("duplicate participant 'P01'"));
  EXPECT_THAT(e, HasSubstr("s.yaml:20:"));
}

TEST(StudyDefinition, OtherMistakesAreNamed) {
  EXPECT_THAT(parseError(testing::smallStudyYaml(1) + "trails_per_object: 3\n"),
              HasSubstr("field 'trails_per_object': unknown key"));
  EXPECT_THAT(parseError(testing::smallStudyYaml(0) + "  - id: jane.doe@example.com\n"),
              HasSubstr("not a pseudonymous code"));
  EXPECT_THAT(parseError(testing::smallStudyYaml(1) + "counterbalance: shuffled\n"),
              HasSubstr("field 'counterbalance'"));
  std::string dup_obj = testing::smallStudyYaml(1);
  dup_obj.replace(dup_obj.find("name: box"), 9, "name: mug");
  EXPECT_THAT(parseError(dup_obj), HasSubstr("duplicate object 'mug'"));
  EXPECT_THAT(parseError("title: [unclosed\n"), HasSubstr("YAML syntax error"));
  std::string bad_backend = testing::smallStudyYaml(1);
  bad_backend.replace(bad_backend.find("backend: sim"), 12, "backend: mujoco");
  EXPECT_THAT(parseError(bad_backend), HasSubstr("field 'backend'"));
  std::string bad_cond = testing::smallStudyYaml(1);
  bad_cond.replace(bad_cond.find("top_ranked]"), 11, "oracle]");
  EXPECT_THAT(parseError(bad_cond), HasSubstr("unknown condition 'oracle'"));
  EXPECT_THAT(parseError(testing::smallStudyYaml(0) + "  - {id: P01, kind: scripted}\n"),
              HasSubstr("a scripted participant needs"));
}

TEST(StudyDefinition, BadStudyFilesWriteNothing) {
  TempDir dir;
  std::string yaml = testing::smallStudyYaml(1) + "  - id: P01\n";
  const std::string path = testing::writeFile(dir / "dup.yaml", yaml);
  const auto r = palpate::testing::runCli("study new " + path + " --store " + (dir / "store"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("duplicate participant"));
  EXPECT_FALSE(std::filesystem::exists(dir / "store"));
  const auto run = palpate::testing::runCli("study run " + path +
                                            " --backend fake "
                                            "--participant scripted:policy --store " +
                                            (dir / "store"));
  EXPECT_EQ(run.code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "store"));
}

TEST(BalancedLatinSquare, EvenCountIsAWilliamsDesign) {
  const int n = 4;
  std::map<std::pair<int, int>, int> pairs;
  std::vector<std::vector<int>> positions(n, std::vector<int>(n, 0));
  for (int r = 0; r < n; ++r) {
    const auto row = balancedLatinSquareRow(n, r);
    ASSERT_EQ(std::set<int>(row.begin(), row.end()).size(), static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) ++positions[i][row[i]];
    for (int i = 0; i + 1 < n; ++i) ++pairs[{row[i], row[i + 1]}];
  }
  for (const auto& p : positions) {
    for (int c : p) EXPECT_EQ(c, 1);  // each object once in each position
  }
  EXPECT_EQ(pairs.size(), static_cast<std::size_t>(n * (n - 1)));  // each ordered pair once
  for (const auto& [pair, count] : pairs) EXPECT_EQ(count, 1);
  EXPECT_EQ(balancedLatinSquareRow(4, 0), (std::vector<int>{0, 1, 3, 2}));
}

TEST(BalancedLatinSquare, OddCountBalancesOverTwiceTheRows) {
  const int n = 3;
  std::map<std::pair<int, int>, int> pairs;
  for (int r = 0; r < 2 * n; ++r) {
    const auto row = balancedLatinSquareRow(n, r);
    for (int i = 0; i + 1 < n; ++i) ++pairs[{row[i], row[i + 1]}];
  }
  ASSERT_EQ(pairs.size(), 6u);
  for (const auto& [pair, count] : pairs) EXPECT_EQ(count, 2);
}

TEST(StudyDefinition, ObjectOrderFollowsCounterbalancingOrTheExplicitList) {
  StudyDefinition d = parseStudyDefinition(
      testing::smallStudyYaml(0) + "  - id: P01\n  - {id: P02, object_order: [apple, mug, box]}\n",
      "s.yaml");
  EXPECT_EQ(objectOrder(d, 0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(objectOrder(d, 1), (std::vector<int>{2, 0, 1}));
  d.counterbalance = Counterbalance::kNone;
  EXPECT_EQ(objectOrder(d, 0), (std::vector<int>{0, 1, 2}));
}

TEST(StudyDefinition, PosesAreSeededAndWithinRange) {
  const StudyDefinition d = parseStudyDefinition(testing::smallStudyYaml(1), "s.yaml");
  const Pose a = objectPose(d, 1, 0), b = objectPose(d, 1, 0), c = objectPose(d, 1, 1);
  EXPECT_TRUE(a.isApprox(b, 0.0));
  EXPECT_FALSE(a.isApprox(c, 1e-6));
  for (int o = 0; o < 3; ++o) {
    for (int t = 0; t < 2; ++t) {
      const Eigen::Vector3d off = objectPose(d, o, t).translation() - d.pose.table_centre_m;
      EXPECT_LE(std::abs(off.x()), d.pose.x_range_m);
      EXPECT_LE(std::abs(off.y()), d.pose.y_range_m);
      EXPECT_EQ(off.z(), 0.0);
    }
  }
}

}  // namespace
}  // namespace palpate::study

// Hostile study files (docs/robustness.md): YAML alias bombs, deep nesting, keys given twice,
// method parameters only a simulator run used to check, a mesh path to a system file.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

std::string parseError(const std::string& yaml, const std::string& path = "/tmp/s.yaml") {
  try {
    parseStudyDefinition(yaml, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The small study with `block` in place of its method section.
std::string withMethod(const std::string& block) {
  std::string y = testing::smallStudyYaml();
  const std::string old = "method:\n  selection: {n_per_pose: 3}\n";
  y.replace(y.find(old), old.size(), block);
  return y;
}

// Six levels of ten aliases of the level below: 10^6 leaves from a few hundred bytes.
std::string aliasBomb(const std::string& indent) {
  std::string y = indent + "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= 6; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    y += indent + "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) y += (k ? ", " : "") + prev;
    y += "]\n";
  }
  return y;
}

// The small study with `lines` added at the top of its backend_params (free-form mapping).
std::string withBackendParams(const std::string& lines) {
  std::string y = testing::smallStudyYaml();
  const std::string key = "backend_params:\n";
  y.insert(y.find(key) + key.size(), lines);
  return y;
}

TEST(StudyFileLimits, AnAliasBombIsRefusedWhereverItIs) {
  for (const std::string& yaml :
       {withMethod("method:\n" + aliasBomb("  ")), withBackendParams(aliasBomb("  "))}) {
    const std::string e = parseError(yaml);
    EXPECT_THAT(e, HasSubstr("YAML nodes (aliases"));
    EXPECT_THAT(e, HasSubstr("/tmp/s.yaml:"));
  }
  // Aliases as shorthands are fine.
  const std::string shared = withBackendParams("  shared_k: &k 40\n");
  EXPECT_EQ(
      parseError(shared.substr(0, shared.find("method:")) +
                 "method:\n  saliency: {normal_k: *k}\n" + shared.substr(shared.find("objects:"))),
      "");
}

TEST(StudyFileLimits, DeepNestingSaysSoInsteadOfBadFile) {
  const std::string deep = withMethod("method: {saliency: " + std::string(3000, '[') + "1" +
                                      std::string(3000, ']') + "}\n");
  const std::string e = parseError(deep);
  EXPECT_THAT(e, HasSubstr("nested more than"));
  EXPECT_THAT(e, Not(HasSubstr("bad file")));
  std::string nested = "method: {pool: ";
  for (int i = 0; i < 40; ++i) nested += "{k: ";
  nested += "1" + std::string(40, '}') + "}\n";
  EXPECT_THAT(parseError(withMethod(nested)), HasSubstr("nested more than 32 levels"));
}

TEST(StudyFileLimits, AKeyGivenTwiceIsRefused) {
  const std::string top = testing::smallStudyYaml() + "title: Another title\n";
  EXPECT_THAT(parseError(top), HasSubstr("field 'title': the key is given twice"));
  const std::string inner = withMethod("method:\n  pool: {samples: 300, samples: 800}\n");
  EXPECT_THAT(parseError(inner), HasSubstr("field 'method.pool.samples': the key is given twice"));
}

TEST(StudyFileLimits, MethodParametersAreCheckedWhenTheFileIsRead) {
  EXPECT_THAT(parseError(withMethod("method:\n  pool: {sampels: 300}\n")),
              HasSubstr("method.pool.sampels is not a parameter"));
  EXPECT_THAT(parseError(withMethod("method:\n  pool: {samples: -500}\n")),
              HasSubstr("method.pool.samples must be a number in [1, 1000000], got -500"));
  // `study new` refuses it too (before, only a sim run did), and creates no store.
  TempDir dir;
  const std::string yaml =
      testing::writeFile(dir / "s.yaml", withMethod("method:\n  pool: {samples: -500}\n"));
  const auto r = palpate::testing::runCli("study new " + yaml + " --store " + (dir / "store"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("method.pool.samples"));
  EXPECT_FALSE(SessionStore::exists(dir / "store"));
}

TEST(StudyFileLimits, AMeshPathToASystemFileIsRefusedWithoutShowingIt) {
  std::string yaml = testing::smallStudyYaml();
  const std::string mug = testing::ycb("025_mug.ply");
  yaml.replace(yaml.find(mug), mug.size(), "/etc/passwd");
  const std::string e = parseError(yaml);
  EXPECT_THAT(e, HasSubstr("objects[0].mesh"));
  EXPECT_THAT(e, HasSubstr("is not a mesh file: give a .ply or .obj"));
  EXPECT_THAT(e, Not(HasSubstr("root:")));
}

}  // namespace
}  // namespace palpate::study

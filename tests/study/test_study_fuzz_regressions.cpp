// Study files that crashed fuzz_study_definition (tests/fuzz) before their fix: each must give a
// palpate::Error naming the file and line, never an escaping yaml-cpp exception.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string parseError(const std::string& yaml, const std::string& path = "f.yaml") {
  try {
    parseStudyDefinition(yaml, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";  // parsed, or (before the fix) died of a YAML::TypedBadConversion
}

TEST(StudyFuzzRegressions, RecordedCrashInputsGiveAnError) {
  const fs::path dir = fs::path(PALPATE_TEST_DATA) / "fuzz" / "fuzz_study_definition";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << dir;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_THAT(parseError(text), HasSubstr("f.yaml")) << f;
  }
}

TEST(StudyFuzzRegressions, ComplexKeysAreNamedNotThrownAsYamlErrors) {
  // "? [a, b]\n: 1": a list as a mapping key; converting it to a key name threw
  // YAML::TypedBadConversion out of parseStudyDefinition.
  EXPECT_THAT(parseError("? [a, b]\n: 1\ntitle: t\n"),
              HasSubstr("f.yaml:1: field '(top level)': a key must be a plain name"));
  EXPECT_THAT(parseError("palpate_study: 1\ntitle: t\npose_randomization:\n  ? {x: 1}\n  : 2\n"),
              HasSubstr("f.yaml:4: field 'pose_randomization': a key must be a plain name"));
  // Inside the free-form method / backend_params mappings too, with the path to the key.
  const std::string head =
      "palpate_study: 1\ntitle: t\nobjects: [{name: a, capture: camera}]\nparticipants: [{id: "
      "P1}]\n";
  EXPECT_THAT(parseError(head + "method:\n  pool:\n    ? [1, 2]\n    : x\n"),
              HasSubstr("field 'method.pool': a key must be a plain name"));
  EXPECT_THAT(parseError(head + "backend_params: {? [k]: v}\n"),
              HasSubstr("field 'backend_params': a key must be a plain name"));
  // Plain keys still work there.
  EXPECT_EQ(parseError(head + "method: {pool: {samples: 10}}\n"), "");
}

TEST(StudyFuzzRegressions, TextThatIsNotUtf8IsRefusedWithItsPosition) {
  // A Latin-1 byte inside a method value reached nlohmann::json's dump() in an error message and
  // terminated the process (type_error 316); the definition is stored as JSON, so it must be UTF-8.
  const std::string head =
      "palpate_study: 1\ntitle: t\nobjects: [{name: a, capture: camera}]\nparticipants: [{id: "
      "P1}]\n";
  const std::string e = parseError(head + "method:\n  saliency:\n    normal_k: 5\xC4\xC4\n");
  EXPECT_THAT(e, HasSubstr("f.yaml:7: byte "));
  EXPECT_THAT(e, HasSubstr("(column 16) is not UTF-8"));
  EXPECT_THAT(e, HasSubstr("save it as UTF-8"));
  // Latin-1 in the title, a lone continuation byte, an overlong '/', a UTF-16 surrogate and a
  // truncated 3-byte sequence at the end are refused too; real UTF-8 (a title in Japanese, an
  // emoji) is not.
  for (const std::string bad : {"title: caf\xE9\n", "title: \x80\n", "title: \xC0\xAF\n",
                                "title: \xED\xA0\x80\n", "title: \xE2\x82"}) {
    EXPECT_THAT(parseError("palpate_study: 1\n" + bad), HasSubstr("is not UTF-8")) << bad;
  }
  // A NUL byte is UTF-8 text, but yaml-cpp decoded "\x05\x00_" in a key to the bytes 05 A0
  // (fuzz_study_definition, a camera section): the decoded key is refused, with its line.
  const std::string nul =
      parseError(head + std::string("camera:\n  color: {distortion: [0.1, x\x05\x00_y: ]}\n", 46));
  EXPECT_THAT(nul, HasSubstr("f.yaml:"));
  EXPECT_THAT(nul, HasSubstr("is not UTF-8 text once read"));
  EXPECT_EQ(parseError("palpate_study: 1\ntitle: \xE8\xA7\xA6\xE8\xA6\x9A \xF0\x9F\xA4\x96\n"
                       "objects: [{name: a, capture: camera}]\nparticipants: [{id: P1}]\n"),
            "");
}

}  // namespace
}  // namespace palpate::study

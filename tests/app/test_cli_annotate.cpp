// `palpate gui --annotate --cloud X --out labels.ply` through the command line: a missing --out,
// an unreadable cloud, --out without --annotate and an --out that is not a labelling of the cloud
// are refused with exit 2 before any window opens; a valid run draws (--view-screenshot), quits
// (--quit-after) and writes no labels without a Confirm; an existing labelling of the same points
// is continued and left as it was.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "palpate/core/annotation_files.h"
#include "palpate/core/cloud_io.h"
#include "temp_dir.h"

namespace {

using palpate::testing::CliResult;
using palpate::testing::runCli;
using palpate::testing::TempDir;
namespace fs = std::filesystem;

const std::string kCloud = std::string(PALPATE_TEST_DATA) + "/milk_color.pcd";
// Headless drawing: Qt's offscreen platform over Xvfb's display.
const char* kEnv = "QT_QPA_PLATFORM=offscreen ";

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliAnnotate, RefusesMissingOutUnreadableCloudAndAForeignOutWithExit2) {
  const TempDir dir("palpate-cli-annotate");
  CliResult r = runCli("gui --annotate --cloud " + kCloud, kEnv);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--annotate needs --out"), std::string::npos) << r.output;
  r = runCli("gui --annotate --cloud " + (dir / "missing.pcd") + " --out " + (dir / "l.ply"), kEnv);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.pcd"), std::string::npos) << r.output;
  r = runCli("gui --cloud " + kCloud + " --out " + (dir / "l.ply"), kEnv);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("add --annotate"), std::string::npos) << r.output;
  const std::string foreign = dir / "foreign.ply";
  std::ofstream(foreign) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                            "property float y\nproperty float z\nproperty uchar label\n"
                            "end_header\n0 0 0 1\n";
  r = runCli("gui --annotate --cloud " + kCloud + " --out " + foreign, kEnv);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("remove it or choose another --out"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "l.ply"));
}

TEST(CliAnnotate, DrawsQuitsAndWritesNoLabelsWithoutConfirm) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X display (run under xvfb-run)";
  const TempDir dir("palpate-cli-annotate");
  const std::string out = dir / "labels.ply", shot = dir / "view.png";
  CliResult r = runCli("gui --annotate --cloud " + kCloud + " --out " + out +
                           " --view-screenshot " + shot + " --quit-after 2500",
                       kEnv);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(shot)) << r.output;
  EXPECT_GT(fs::file_size(shot), 1000u);
  EXPECT_FALSE(fs::exists(out)) << "labels written without a Confirm";

  // An earlier labelling of the same points (the finite ones, in order) is continued, untouched.
  const palpate::LoadedCloud loaded = palpate::loadCloud(kCloud);
  palpate::Cloud finite;
  for (const auto& p : *loaded.cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) finite.push_back(p);
  }
  palpate::PointLabels labels(finite.size(), 0);
  for (std::size_t i = 0; i < labels.size(); i += 7) labels[i] = 1;
  palpate::saveAnnotationFile(out, finite, labels);
  const std::string before = bytes(out);
  r = runCli("gui --annotate --cloud " + kCloud + " --out " + out + " --view-screenshot " + shot +
                 " --quit-after 2500",
             kEnv);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(bytes(out), before);
}

}  // namespace

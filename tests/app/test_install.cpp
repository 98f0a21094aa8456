// `cmake --install` into a temporary prefix: the installed palpate finds its resources there and
// runs the installed sample study from outside the source tree.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;

struct Shell {
  int code = -1;
  std::string output;
};
Shell shell(const std::string& command) {
  Shell r;
  FILE* pipe = popen((command + " 2>&1 </dev/null").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  while (fgets(buf, sizeof(buf), pipe)) r.output += buf;
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(Install, TheInstalledToolFindsItsResourcesAndRunsTheSampleStudy) {
  const testing::TempDir tmp("palpate-install");
  const fs::path root = tmp.fsPath();
  const fs::path prefix = root / "prefix", work = root / "work";
  fs::create_directories(work);
  const Shell install = shell(std::string("'") + PALPATE_CMAKE + "' --install '" +
                              PALPATE_BUILD_DIR + "' --prefix " + quote(prefix));
  ASSERT_EQ(install.code, 0) << install.output;
  const fs::path share = prefix / "share" / "palpate";
  EXPECT_TRUE(fs::is_regular_file(prefix / "bin" / "palpate"));
#ifdef PALPATE_GUI_BINARY
  // The commands that draw, beside it (docs/architecture.md "The two executables").
  EXPECT_TRUE(fs::is_regular_file(prefix / "libexec" / "palpate-gui"));
  EXPECT_FALSE(fs::exists(prefix / "bin" / "palpate-gui"));
#endif
  EXPECT_TRUE(fs::is_regular_file(share / "studies" / "sample_study.yaml"));
  EXPECT_TRUE(fs::is_regular_file(share / "studies" / "paper_study.yaml"));
  EXPECT_TRUE(fs::is_regular_file(share / "hands" / "robotiq_hand_e.json"));
  EXPECT_TRUE(fs::is_regular_file(share / "samples" / "objects" / "ycb" / "025_mug.ply"));
  EXPECT_TRUE(fs::is_regular_file(prefix / "share" / "applications" / "palpate.desktop"));

  // From a folder outside the source tree, without PALPATE_RESOURCES.
  const std::string run =
      "cd " + quote(work) + " && env -u PALPATE_RESOURCES " + quote(prefix / "bin" / "palpate");
  const Shell paths = shell(run + " paths");
  ASSERT_EQ(paths.code, 0) << paths.output;
  EXPECT_NE(paths.output.find("resources: " + share.string() + "\n"), std::string::npos)
      << paths.output;
  EXPECT_EQ(paths.output.find(PALPATE_SAMPLES), std::string::npos)
      << "the installed tool uses the source tree: " << paths.output;

#ifdef PALPATE_GUI_BINARY
  // The installed palpate hands a drawing command to the installed palpate-gui.
  const Shell render = shell(run + " render --help");
  ASSERT_EQ(render.code, 0) << render.output;
  EXPECT_NE(render.output.find("--subject-view"), std::string::npos) << render.output;
#endif

  const Shell study =
      shell(run + " study run " + quote(share / "studies" / "sample_study.yaml") + " --store " +
            quote(work / "store") + " --backend fake --participant scripted:policy --only P01");
  ASSERT_EQ(study.code, 0) << study.output;
  EXPECT_NE(study.output.find("0 remaining"), std::string::npos) << study.output;
  EXPECT_TRUE(fs::exists(work / "store" / "study.sqlite"));

  // The PCL module in <libdir>/palpate, where the installed tool loads it from to segment a scene
  // (docs/architecture.md "The two executables").
  bool module_installed = false;
  for (const auto& e : fs::recursive_directory_iterator(prefix)) {
    if (e.path().filename() == "libpalpate_pcl_compute.so") {
      module_installed = e.path().parent_path().filename() == "palpate";
    }
  }
  EXPECT_TRUE(module_installed);
  const Shell segment =
      shell(run + " segment " +
            quote(share / "samples" / "scenes" / "pcl" / "table_scene_mug_stereo_textured.pcd") +
            " --out " + quote(work / "segmented"));
  EXPECT_EQ(segment.code, 0) << segment.output;
  EXPECT_NE(segment.output.find("1 object(s) on the table"), std::string::npos) << segment.output;

  // The build tree's tool falls back to the source tree.
  const Shell built = shell("cd " + quote(work) + " && env -u PALPATE_RESOURCES " +
                            std::string(PALPATE_BINARY) + " paths");
  ASSERT_EQ(built.code, 0) << built.output;
  EXPECT_NE(built.output.find(fs::path(PALPATE_SAMPLES).parent_path().string()), std::string::npos)
      << built.output;
}

}  // namespace
}  // namespace palpate

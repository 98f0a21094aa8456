// The headless palpate and the palpate-gui it runs for the commands that draw (docs/architecture.md
// "The two executables"): what palpate loads, how it hands a drawing command over, and what it
// says when palpate-gui is missing.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include <sys/wait.h>

#include "cli_runner.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using testing::runCli;

std::string commandOutput(const std::string& command) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return out;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  pclose(pipe);
  return out;
}
// Every shared library the program loads (ldd), and those it names itself (readelf's NEEDED).
std::string sharedLibraries(const std::string& binary) {
  return commandOutput("ldd '" + binary + "'");
}
std::string directLibraries(const std::string& binary) {
  return commandOutput("readelf -d '" + binary + "' | grep NEEDED");
}

TEST(TwoExecutables, TheHeadlessPartLoadsNoQtAndNoVtkRendering) {
  const std::string libs = sharedLibraries(PALPATE_BINARY);
  ASSERT_NE(libs.find("libc.so"), std::string::npos) << libs;  // ldd ran
  for (const char* gui : {"libQt5", "libvtkRenderingOpenGL2", "libvtkGUISupportQt",
                          "libvtkInteraction", "libvtkRenderingFreeType", "libvtkRenderingContext",
                          "libvtkRenderingAnnotation", "libQCustomPlot", "libpcl_visualization"}) {
    EXPECT_EQ(libs.find(gui), std::string::npos) << gui << " in:\n" << libs;
  }
  // Nor PCL's segmentation and features libraries (the PCL module loads them when a command needs
  // supervoxels, LCCP or VFH) or OpenCV (its inferno colour map is a table made at build time).
  for (const char* heavy :
       {"libpcl_segmentation", "libpcl_features", "libopencv", "libgdal", "libGLX", "libX11"}) {
    EXPECT_EQ(libs.find(heavy), std::string::npos) << heavy << " in:\n" << libs;
  }
  // What remains of VTK comes with libpcl_io itself (docs/architecture.md "The two
  // executables"); palpate names no VTK, GL or X library.
  const std::string direct = directLibraries(PALPATE_BINARY);
  ASSERT_NE(direct.find("libpcl_common"), std::string::npos) << direct;  // readelf ran
  for (const char* gui : {"libQt5", "libvtk", "libGL", "libX11", "libQCustomPlot"}) {
    EXPECT_EQ(direct.find(gui), std::string::npos) << gui << " in:\n" << direct;
  }
}

// Output of a shell command and its exit code.
std::pair<int, std::string> shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1 </dev/null").c_str(), "r");
  if (!pipe) return {-1, out};
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(TwoExecutables, OnlyTheCommandsThatNeedThePclModuleLoadIt) {
  const testing::TempDir tmp("palpate-no-module");
  const fs::path alone = tmp.fsPath() / "palpate";
  fs::copy_file(PALPATE_BINARY, alone);
  const std::string samples = PALPATE_SAMPLES;
  // A grasp pool needs neither supervoxels, LCCP nor VFH: it runs without the module.
  const auto grasps = shell(alone.string() + " grasps '" + samples +
                            "/objects/ycb/005_tomato_soup_can.ply' --on-table --max 210 --out '" +
                            (tmp.fsPath() / "g").string() + "'");
  EXPECT_EQ(grasps.first, 0) << grasps.second;
  EXPECT_TRUE(fs::exists(tmp.fsPath() / "g" / "pool.json")) << grasps.second;
  // Segmenting a scene does; without the module it says what is missing and the remedy.
  const auto segment = shell(alone.string() + " segment '" + samples +
                             "/scenes/pcl/table_scene_mug_stereo_textured.pcd' --out '" +
                             (tmp.fsPath() / "s").string() + "'");
  EXPECT_EQ(segment.first, 2) << segment.second;
  EXPECT_NE(segment.second.find("libpalpate_pcl_compute.so"), std::string::npos) << segment.second;
  EXPECT_NE(segment.second.find("reinstall Palpate"), std::string::npos) << segment.second;
  // Beside its module (the build tree) the same command segments the scene.
  const auto beside = shell(std::string(PALPATE_BINARY) + " segment '" + samples +
                            "/scenes/pcl/table_scene_mug_stereo_textured.pcd' --out '" +
                            (tmp.fsPath() / "s2").string() + "'");
  EXPECT_EQ(beside.first, 0) << beside.second;
  EXPECT_NE(beside.second.find("1 object(s) on the table"), std::string::npos) << beside.second;
}

#ifdef PALPATE_GUI_BINARY
TEST(TwoExecutables, TheGuiPartHoldsWhatDraws) {
  const std::string libs = sharedLibraries(PALPATE_GUI_BINARY);
  EXPECT_NE(libs.find("libQt5Widgets"), std::string::npos) << libs;
  EXPECT_NE(libs.find("libvtkRenderingOpenGL2"), std::string::npos) << libs;
}

TEST(TwoExecutables, TheHelpListsTheDrawingCommandsAndEachHandsOver) {
  const auto help = runCli("--help");
  ASSERT_EQ(help.code, 0) << help.output;
  for (const char* cmd : {"gui", "render", "figures", "segment", "grasps", "study"}) {
    EXPECT_NE(help.output.find(std::string("  ") + cmd + " "), std::string::npos) << cmd << ":\n"
                                                                                  << help.output;
  }
  // Each drawing command's own options: palpate-gui parsed them.
  EXPECT_NE(runCli("render --help").output.find("--subject-view"), std::string::npos);
  EXPECT_NE(runCli("gui --help").output.find("--quit-after"), std::string::npos);
  EXPECT_NE(runCli("figures --help").output.find("--store"), std::string::npos);
  // A bad flag is refused by the command itself, with its exit code and remedy.
  const auto bad = runCli("render --no-such-flag");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("palpate render --help"), std::string::npos) << bad.output;
}

TEST(TwoExecutables, WithoutTheGuiPartADrawingCommandNamesTheRemedy) {
  const testing::TempDir tmp("palpate-alone");
  const fs::path alone = tmp.fsPath() / "palpate";
  fs::copy_file(PALPATE_BINARY, alone);
  for (const char* args : {"gui --help", "render x.ply --out x.png", ""}) {
    const std::string cmd = alone.string() + " " + args + " 2>&1 </dev/null";
    std::string out;
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char buf[4096];
    while (fgets(buf, sizeof buf, pipe)) out += buf;
    const int status = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(status), 3) << args << ": " << out;
    EXPECT_NE(out.find("palpate-gui"), std::string::npos) << out;
    EXPECT_NE(out.find("reinstall Palpate"), std::string::npos) << out;
  }
  // The headless commands do not need it.
  const std::string version = alone.string() + " --version 2>&1";
  FILE* pipe = popen(version.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[256] = {};
  const bool read = fgets(buf, sizeof buf, pipe) != nullptr;
  EXPECT_EQ(pclose(pipe), 0);
  EXPECT_TRUE(read);
  EXPECT_EQ(std::string(buf).rfind("palpate ", 0), 0u) << buf;
}
#endif

}  // namespace
}  // namespace palpate

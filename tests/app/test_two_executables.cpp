// The headless palpate and the palpate-gui it runs for the commands that draw (docs/architecture.md
// "The two executables"): what palpate loads, how it hands a drawing command over, and what it
// says when palpate-gui is missing.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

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
  // What remains of VTK (and OpenCV's GLX) comes with libpcl_io and libopencv_core themselves
  // (docs/architecture.md "The two executables"); palpate names no VTK, GL or X library.
  const std::string direct = directLibraries(PALPATE_BINARY);
  ASSERT_NE(direct.find("libpcl_common"), std::string::npos) << direct;  // readelf ran
  for (const char* gui : {"libQt5", "libvtk", "libGL", "libX11", "libQCustomPlot"}) {
    EXPECT_EQ(direct.find(gui), std::string::npos) << gui << " in:\n" << direct;
  }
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

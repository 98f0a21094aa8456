// The palpate executable's GUI paths: it survives having no display, `palpate render` writes
// screenshots (or says why it cannot), and the GUI writes the subject's events as they happen.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <QColor>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "palpate/core/cloud_io.h"
#include "palpate/widgets/view_metrics.h"
#include "study_test_util.h"
#include "widget_test_util.h"

namespace palpate::testing {
namespace {

namespace fs = std::filesystem;

// A folder inside this test process's own temporary folder (tests/common/temp_dir.h).
fs::path freshDir(const std::string& name) {
  static const palpate::testing::TempDir root("palpate-widgets");
  const fs::path dir = root.fsPath() / name;
  fs::create_directories(dir);
  return dir;
}

// An ASCII PLY of a small sphere with per-vertex label and saliency, as `palpate saliency`
// writes them (label int, saliency float).
std::string writeLayerPly(const fs::path& dir) {
  const CloudPtr cloud = sphereCloud(2000);
  const std::string path = (dir / "layers.ply").string();
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << cloud->size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property float saliency\nproperty int label\nend_header\n";
  for (const auto& p : *cloud) {
    const float s = std::exp(-std::pow((p.z - 0.08f) / 0.01f, 2.f));
    const int label = p.z > 0.05f ? (p.x > 0 ? 1 : 2) : -1;
    out << p.x << " " << p.y << " " << p.z << " " << int(p.r) << " " << int(p.g) << " " << int(p.b)
        << " " << s << " " << label << "\n";
  }
  return path;
}

std::string writePool(const fs::path& dir) {
  nlohmann::json grasps = nlohmann::json::array();
  for (int i = 0; i < 12; ++i) {
    const double a = i * M_PI / 6;
    // Approach towards the sphere's axis, closing along z; quaternion of [a; b; c] columns.
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    const Pose f =
        graspFrame(Eigen::Vector3d(0, 0, 0.05) + 0.045 * n, -n, Eigen::Vector3d::UnitZ());
    const Eigen::Quaterniond q(f.linear());
    grasps.push_back({{"id", i},
                      {"position", {f.translation().x(), f.translation().y(), f.translation().z()}},
                      {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                      {"width", 0.03}});
  }
  const std::string path = (dir / "pool.json").string();
  std::ofstream(path) << nlohmann::json{{"grasps", grasps}}.dump();
  return path;
}

TEST(GuiBinary, OpensWithoutAnyDisplayAndSaysThe3DViewIsUnavailable) {
  const CliResult r = runCli("gui --quit-after 300 --synthetic-pool 20",
                             "env -u DISPLAY QT_QPA_PLATFORM=offscreen ");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("3D view unavailable"), std::string::npos) << r.output;
}

TEST(GuiBinary, WithoutAnyPlatformItExplainsInsteadOfAborting) {
  const CliResult r =
      runCli("gui --quit-after 100", "env -u DISPLAY -u WAYLAND_DISPLAY QT_QPA_PLATFORM=xcb ");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("needs a display"), std::string::npos) << r.output;
}

TEST(GuiBinary, RenderWithoutDisplayFailsWithARemedy) {
  const fs::path dir = freshDir("palpate_render_nodisplay");
  const std::string ply = writeLayerPly(dir);
  const CliResult r = runCli(
      "render " + ply + " --layer saliency --out " + (dir / "x.png").string(), "env -u DISPLAY ");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("Xvfb"), std::string::npos) << r.output;
}

TEST(GuiBinary, RenderWritesEveryLayerFromPrecomputedInputs) {
  PALPATE_REQUIRE_DISPLAY();
  const fs::path dir = freshDir("palpate_render_layers");
  const std::string ply = writeLayerPly(dir);
  const std::string pool = writePool(dir);
  for (const std::string layer : {"rgb", "regions", "supervoxels", "saliency", "pool"}) {
    const fs::path out = dir / (layer + ".png");
    const CliResult r = runCli("render " + ply + " --layer " + layer + " --pool " + pool +
                               " --subject 1,2 --width 320 --height 240 --out " + out.string());
    EXPECT_EQ(r.code, 0) << layer << ": " << r.output;
    EXPECT_TRUE(fs::exists(out) && fs::file_size(out) > 1000) << layer;
  }
  // A layer the file does not carry is named, with the remedy.
  const CliResult bad =
      runCli("render " + pool + " --layer regions --out " + (dir / "bad.png").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
}

TEST(GuiBinary, RenderComputesALayerTheCloudDoesNotCarry) {
  PALPATE_REQUIRE_DISPLAY();
  const fs::path dir = freshDir("palpate_render_computed");
  const std::string mug = std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply";
  for (const std::string layer : {"regions", "supervoxels", "saliency"}) {
    const fs::path out = dir / (layer + ".png");
    const CliResult r = runCli("render " + mug + " --layer " + layer +
                               " --width 320 --height 240 --out " + out.string());
    EXPECT_EQ(r.code, 0) << layer << ": " << r.output;
    EXPECT_NE(r.output.find("computed by computeSaliency"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(out) && fs::file_size(out) > 1000) << layer;
  }
}

TEST(GuiBinary, ScriptedPicksAreWrittenAsEventsWhileTheGuiRuns) {
  PALPATE_REQUIRE_DISPLAY();
  const fs::path dir = freshDir("palpate_gui_events");
  const std::string ply = writeLayerPly(dir);
  const std::string pool = writePool(dir);
  const fs::path events = dir / "events.jsonl", shot = dir / "view.png";
  const CliResult r =
      runCli("gui --cloud " + ply + " --pool " + pool +
                 " --mode subject --n-a 2 --script-picks 3,5 --events-out " + events.string() +
                 " --view-screenshot " + shot.string() + " --quit-after 2500",
             "QT_QPA_PLATFORM=offscreen ");
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(events);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["kind"], "select");
  EXPECT_EQ(lines[0]["grasp_id"], 3);
  EXPECT_EQ(lines[1]["picks"], (std::vector<int>{3, 5}));
  EXPECT_GT(lines[1]["monotonic_ns"].get<long long>(), lines[0]["monotonic_ns"].get<long long>());
  EXPECT_TRUE(fs::exists(shot) && fs::file_size(shot) > 1000);
}

TEST(GuiBinary, TheViewBackgroundReachesTheScreenshotAndTheSamplesAreListed) {
  PALPATE_REQUIRE_DISPLAY();
  const fs::path dir = freshDir("palpate_gui_background");
  // A 30 x 30 sample grid (a dome), saved with its grid cells: drawn as a grid surface.
  auto cloud = std::make_shared<Cloud>();
  CloudGrid grid;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 30; ++c) {
      PointT p;
      p.x = 0.004f * (c - 15), p.y = 0.004f * (r - 15);
      p.z = 0.5f - 0.02f * std::exp(-(p.x * p.x + p.y * p.y) / 0.001f);
      p.r = 200, p.g = 120, p.b = 60;
      cloud->push_back(p);
      grid.row.push_back(r);
      grid.col.push_back(c);
    }
  }
  const std::string pcd = (dir / "dome.pcd").string();
  saveCloud(pcd, *cloud, grid);
  for (const std::string colour : {"#ff0000", "#00ff80"}) {
    const fs::path shot = dir / ("view" + colour.substr(1) + ".png"), list = dir / "samples.json";
    const CliResult r = runCli("gui --cloud " + pcd + " --mode subject --view-background '" +
                                   colour + "' --view-screenshot " + shot.string() +
                                   " --samples-out " + list.string() + " --quit-after 2500",
                               "QT_QPA_PLATFORM=offscreen ");
    ASSERT_EQ(r.code, 0) << r.output;
    const widgets::RenderedImage img = widgets::readPng(shot.string());
    const QColor want(QString::fromStdString(colour));
    EXPECT_EQ(img.rgb[0], want.red()) << colour;  // the top-left pixel: background
    EXPECT_EQ(img.rgb[1], want.green()) << colour;
    EXPECT_EQ(img.rgb[2], want.blue()) << colour;
    const std::vector<widgets::ScreenSample> samples = widgets::readScreenSamples(list.string());
    ASSERT_EQ(samples.size(), 900u);
    for (const widgets::ScreenSample& q : samples) {  // each in the image, on the object
      ASSERT_TRUE(q.x >= 0 && q.y >= 0 && q.x < img.width && q.y < img.height);
    }
    const widgets::ScreenSample& mid = samples[15 * 30 + 15];
    EXPECT_EQ(mid.row, 15);
    EXPECT_EQ(mid.col, 15);
    const std::size_t at = 3 * (static_cast<std::size_t>(mid.y) * img.width + mid.x);
    EXPECT_FALSE(img.rgb[at] == want.red() && img.rgb[at + 1] == want.green() &&
                 img.rgb[at + 2] == want.blue())
        << "the middle sample's pixel shows the background";
  }
  const CliResult bad = runCli("gui --cloud " + pcd + " --view-background red --quit-after 0",
                               "QT_QPA_PLATFORM=offscreen ");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("#RRGGBB"), std::string::npos) << bad.output;
}

bool containsDir(const fs::path& root, const std::string& name) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_directory() && it->path().filename() == name) return true;
  }
  return false;
}

TEST(GuiBinary, WithoutFilesItOpensTheSampleStudyEvenWithoutADisplay) {
  const fs::path data = freshDir("palpate_gui_sample_study");
  // What `palpate` alone opens (GuiOptions{}), offscreen and without X: the window opens on the
  // sample study, says the 3D view is unavailable, and its store goes to the app data folder.
  const CliResult gui =
      runCli("gui --quit-after 1500",
             "env -u DISPLAY QT_QPA_PLATFORM=offscreen XDG_DATA_HOME=" + data.string() + " ");
  EXPECT_EQ(gui.code, 0) << gui.output;
  EXPECT_NE(gui.output.find("3D view unavailable"), std::string::npos) << gui.output;
  EXPECT_EQ(gui.output.find("Cannot open the study"), std::string::npos) << gui.output;
  EXPECT_TRUE(containsDir(data, "sample_study.study")) << gui.output;
}

TEST(GuiBinary, StudyReportRendersTheFig7PlotsHeadless) {
  TempDir dir;
  const std::string yaml = dir / "study.yaml";
  std::ofstream(yaml) << guiStudyYaml(0.0, 2);
  const std::string store = dir / "store", out = dir / "report";
  const CliResult run = runCli("study run " + yaml + " --store " + store +
                               " --backend fake --participant scripted:policy");
  ASSERT_EQ(run.code, 0) << run.output;
  const CliResult rep = runCli("study report " + yaml + " --store " + store + " --out " + out +
                                   " --include-scripted --include-pilot",
                               "env -u DISPLAY -u QT_QPA_PLATFORM ");
  ASSERT_EQ(rep.code, 0) << rep.output;
  EXPECT_NE(rep.output.find("6 plot file(s)"), std::string::npos) << rep.output;
  for (const char* f : {"fig7_cosine.png", "fig7_cosine.pdf", "fig7_cosine.svg",
                        "fig7_entropy_trial1.png", "table1.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f) && fs::file_size(fs::path(out) / f) > 0) << f;
  }
}

TEST(GuiBinary, AutoRunTakesTheFirstTrialToTheSubjectAndTheStoreSaysSo) {
  PALPATE_REQUIRE_DISPLAY();
  TempDir dir;
  const std::string yaml = dir / "study.yaml";
  std::ofstream(yaml) << guiStudyYaml(0.0, 2);
  const std::string store = dir / "store", shot = dir / "subject.png";
  // The fake backend: this is about the window's wiring, not the pipeline's speed. --quit-after
  // counts from when the trial is ready; `timeout` guards against a pipeline that never is.
  const CliResult gui = runCli("gui --study " + yaml + " --store " + store +
                                   " --backend fake --auto-run --mode subject --screenshot " +
                                   shot + " --quit-after 1500",
                               "QT_QPA_PLATFORM=offscreen timeout 300 ");
  EXPECT_EQ(gui.code, 0) << gui.output;
  EXPECT_TRUE(fs::exists(shot) && fs::file_size(shot) > 1000);
  const CliResult status = runCli("study status " + yaml + " --store " + store + " --json");
  ASSERT_EQ(status.code, 0) << status.output;
  const auto j = nlohmann::json::parse(status.output);
  const auto& p = j.at("participants").at(0);
  ASSERT_TRUE(p.contains("current")) << status.output;
  EXPECT_EQ(p["current"]["step"], "subject");
  EXPECT_EQ(p["current"]["object"], "mug");
  EXPECT_GT(p["current"]["n_a"].get<int>(), 0);
  EXPECT_EQ(p["current"]["picks"], nlohmann::json::array());
}

}  // namespace
}  // namespace palpate::testing

// Headless screenshots (vtkWindowToImageFilter after an explicit Render()), palette and layers.

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <QImage>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/saliency.h"
#include "palpate/widgets/offscreen_render.h"
#include "palpate/widgets/palette.h"
#include "temp_dir.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

using palpate::testing::coverage;
using palpate::testing::meanAbsDiff;

// The bundled YCB mug, sampled as the loader does for every mesh (20k points).
CloudPtr sampleObject() {
  return loadCloud(std::string(PALPATE_SAMPLES) + "/objects/ycb/025_mug.ply").cloud;
}

bool hasPixel(const RenderedImage& img, const Rgb8& c) {
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    if (img.rgb[i] == c[0] && img.rgb[i + 1] == c[1] && img.rgb[i + 2] == c[2]) return true;
  }
  return false;
}

TEST(Palette, LabelColoursAreStableDistinctAndNoLabelIsGrey) {
  EXPECT_EQ(labelColour(-1), kNoLabelGrey);
  EXPECT_EQ(labelColour(-7), kNoLabelGrey);
  EXPECT_EQ(labelColour(3), labelColour(3));
  for (int a = 0; a < 40; ++a) {
    EXPECT_NE(labelColour(a), kNoLabelGrey);
    for (int b = a + 1; b < 40; ++b) EXPECT_NE(labelColour(a), labelColour(b)) << a << " " << b;
  }
  EXPECT_EQ(heatColour(-1.0), heatColour(0.0));
  EXPECT_EQ(heatColour(2.0), heatColour(1.0));
  EXPECT_GT(heatColour(1.0)[0], 200);  // red at the salient end
  EXPECT_GT(heatColour(0.0)[2], 100);  // blue at the other
  EXPECT_EQ(heatColour(std::nan("")), kNoLabelGrey);
}

TEST(PointLayers, MismatchedOrOutOfRangeArraysAreRefused) {
  const CloudPtr cloud = palpate::testing::sphereCloud(10);
  PointLayers layers;
  layers.regions.assign(9, 0);
  EXPECT_THROW(validateLayers(*cloud, layers), Error);
  layers.regions.assign(10, 0);
  layers.saliency.assign(10, 0.5f);
  layers.saliency[4] = 1.5f;
  EXPECT_THROW(validateLayers(*cloud, layers), Error);
  layers.saliency[4] = std::nanf("");
  EXPECT_NO_THROW(validateLayers(*cloud, layers));
  EXPECT_EQ(colorLayerFromString("supervoxels"), ColorLayer::kSupervoxels);
  EXPECT_THROW(colorLayerFromString("heat"), Error);
}

TEST(OffscreenRender, SaliencyScreenshotOfTheSampleObjectIsNotBlankAndDiffersFromRgb) {
  PALPATE_REQUIRE_DISPLAY();
  SceneContent content;
  content.cloud = sampleObject();
  // The real map (core's computeSaliency, the paper's defaults) of the sample object.
  const SaliencyMap map = computeSaliency(*content.cloud);
  ASSERT_GT(map.salient_points, 0u);
  content.layers.saliency = map.saliency;
  RenderOptions o;
  o.width = 480;
  o.height = 360;
  const RenderedImage rgb = renderOffscreen(content, o);
  o.layer = ColorLayer::kSaliency;
  o.depth_shading = false;  // the palette's exact colours (eye-dome lighting shades them)
  const RenderedImage sal = renderOffscreen(content, o);
  ASSERT_EQ(sal.width, 480);
  ASSERT_EQ(sal.height, 360);
  EXPECT_GT(coverage(rgb), 0.05);
  EXPECT_GT(coverage(sal), 0.05);
  EXPECT_GT(meanAbsDiff(rgb, sal), 3.0);
  // The heat map's salient end (red) is in the saliency image only.
  EXPECT_TRUE(hasPixel(sal, heatColour(1.0)));
  EXPECT_FALSE(hasPixel(rgb, heatColour(1.0)));
  const palpate::testing::TempDir dir;
  const std::string path = dir / "palpate_saliency.png";
  writePng(sal, path);
  const QImage back(QString::fromStdString(path));
  EXPECT_EQ(back.width(), 480);
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
}

TEST(OffscreenRender, LabelLayersUseThePaletteExactlyAndGreyForNoLabel) {
  PALPATE_REQUIRE_DISPLAY();
  SceneContent content;
  content.cloud = palpate::testing::sphereCloud(20000);
  // Octants as labels; the lower half's -x quarter unlabelled.
  for (const auto& p : *content.cloud) {
    const int l = (p.x > 0) + 2 * (p.y > 0) + 4 * (p.z > 0.05f);
    content.layers.regions.push_back(l == 0 ? -1 : l);
  }
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.layer = ColorLayer::kRegions;
  o.point_size = 4;
  o.depth_shading = false;  // the palette's exact colours (eye-dome lighting shades them)
  o.style = ObjectStyle::kPoints;  // unlit points (a surface is lit by the headlight)
  const RenderedImage img = renderOffscreen(content, o);
  EXPECT_TRUE(hasPixel(img, kNoLabelGrey));
  for (int l : {4, 5, 6, 7}) EXPECT_TRUE(hasPixel(img, labelColour(l))) << l;  // upper half
}

TEST(OffscreenRender, PoolAndPicksAreDrawnInTheirColours) {
  PALPATE_REQUIRE_DISPLAY();
  SceneContent content;
  content.cloud = palpate::testing::sphereCloud(3000);
  for (int i = 0; i < 6; ++i) {
    Grasp g;
    g.id = i;
    g.width = 0.03;
    const double a = i * M_PI / 3;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    g.frame = graspFrame(Eigen::Vector3d(0, 0, 0.05) + 0.05 * n, -n, Eigen::Vector3d::UnitZ());
    content.grasps.push_back(g);
  }
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.view = StandardView::kTop;
  const RenderedImage none = renderOffscreen(content, o);
  content.subject_pick_ids = {1};
  content.algorithm_pick_ids = {4};
  const RenderedImage picked = renderOffscreen(content, o);
  EXPECT_GT(meanAbsDiff(none, picked), 0.01);
  content.algorithm_pick_ids = {42};
  EXPECT_THROW(renderOffscreen(content, o), Error);
}

TEST(OffscreenRender, WithoutADisplayItSaysToUseXvfb) {
  const char* old = std::getenv("DISPLAY");
  const std::string saved = old ? old : "";
  unsetenv("DISPLAY");
  SceneContent content;
  content.cloud = palpate::testing::sphereCloud(100);
  try {
    renderOffscreen(content);
    ADD_FAILURE() << "rendered without a display";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Xvfb"), std::string::npos) << e.what();
  }
  if (old) setenv("DISPLAY", saved.c_str(), 1);
}

TEST(OffscreenRender, RefusesAbsentLayersAndBadSizes) {
  PALPATE_REQUIRE_DISPLAY();
  SceneContent content;
  content.cloud = palpate::testing::sphereCloud(100);
  RenderOptions o;
  o.layer = ColorLayer::kSaliency;
  EXPECT_THROW(renderOffscreen(content, o), Error);
  o.layer = ColorLayer::kRgb;
  o.width = 4;
  EXPECT_THROW(renderOffscreen(content, o), Error);
}

}  // namespace
}  // namespace palpate::widgets

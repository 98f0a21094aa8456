// The subject's default view keeps the object legible under its full pool (docs/subject_view.md):
// for each bundled scene's object of interest and the pool `palpate grasps` would plan on it, the
// share of the object's pixels (the object rendered alone, same camera) that still show the object
// with the pool drawn. Printed per scene; the bar is 70%. Needs an X display (Xvfb).

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/scene.h"
#include "palpate/widgets/offscreen_render.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

namespace fs = std::filesystem;

struct Visibility {
  std::size_t object_pixels = 0;
  std::size_t still_object = 0;
  double share() const {
    return object_pixels ? static_cast<double>(still_object) / object_pixels : 0.0;
  }
};

// Object pixels: where the object alone differs from the background (the top-left pixel). Still
// the object: where the frame with the pool is within `tolerance` of it in every channel.
Visibility measure(const RenderedImage& alone, const RenderedImage& with, int tolerance = 30) {
  Visibility v;
  const std::uint8_t* bg = alone.rgb.data();
  for (std::size_t i = 0; i + 2 < alone.rgb.size(); i += 3) {
    bool object = false, same = true;
    for (int c = 0; c < 3; ++c) {
      object |= std::abs(alone.rgb[i + c] - bg[c]) > 10;
      same &= std::abs(alone.rgb[i + c] - with.rgb[i + c]) <= tolerance;
    }
    if (!object) continue;
    ++v.object_pixels;
    v.still_object += same;
  }
  return v;
}

TEST(SubjectView, EveryBundledObjectStaysVisibleUnderItsFullPool) {
  PALPATE_REQUIRE_DISPLAY();
  const fs::path scenes = fs::path(PALPATE_SAMPLES) / "scenes";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(scenes)) {
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& file : files) {
    const LoadedCloud loaded = loadCloud(file.string());
    const Scene scene = prepareScene(*loaded.cloud);
    ASSERT_GE(scene.object_of_interest, 0) << file;
    const CloudPtr object = scene.objects[static_cast<std::size_t>(scene.object_of_interest)].cloud;
    PoolParams pp;
    pp.table_plane = scene.table_plane;
    const GraspPool pool = generateGraspPool(*object, robotiqHandE(), pp);
    ASSERT_FALSE(pool.grasps.empty()) << file;

    RenderOptions o;  // what `palpate render --subject-view` draws
    o.color_bar = false;
    o.algorithm_picks = false;
    SceneContent alone;
    alone.cloud = object;
    SceneContent with = alone;
    with.grasps = pool.grasps;
    const RenderedImage a = renderOffscreen(alone, o);
    const RenderedImage b = renderOffscreen(with, o);
    const Visibility v = measure(a, b);
    const std::string rel = fs::relative(file, scenes).string();
    std::printf("subject view: %-45s %4zu grasps, object %6zu px, visible %5.1f%%\n", rel.c_str(),
                pool.grasps.size(), v.object_pixels, 100.0 * v.share());
    // The object fills the view (framed on it): at least a tenth of the image.
    EXPECT_GT(v.object_pixels, a.rgb.size() / 3 / 10) << rel;
    EXPECT_GE(v.share(), 0.70) << rel;
  }
}

}  // namespace
}  // namespace palpate::widgets

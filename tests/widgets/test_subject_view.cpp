// The subject's default view keeps the object legible under its full pool (docs/subject_view.md):
// for each bundled scene's object of interest and the pool `palpate grasps` would plan on it, the
// share of the object's pixels (the object rendered alone, same camera) that still show the object
// with the pool drawn, and with the pool and 20 or 60 picks. Printed per scene; the bars are 70%
// (pool), 80% (20 picks) and 70% (60 picks). The object is drawn as the surface over its capture's
// grid. Needs an X display (Xvfb).

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/scene.h"
#include "palpate/widgets/offscreen_render.h"
#include "palpate/widgets/view_metrics.h"
#include "widget_test_util.h"

namespace palpate::widgets {
namespace {

namespace fs = std::filesystem;

// Every k-th of the pool's grasps, n of them: picks spread over the object.
std::vector<int> spreadPicks(const GraspPool& pool, std::size_t n) {
  std::vector<int> ids;
  const std::size_t step = std::max<std::size_t>(1, pool.grasps.size() / n);
  for (std::size_t i = 0; i < pool.grasps.size() && ids.size() < n; i += step) {
    ids.push_back(pool.grasps[i].id);
  }
  return ids;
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
    const SceneObject& obj = scene.objects[static_cast<std::size_t>(scene.object_of_interest)];
    const CloudPtr object = obj.cloud;
    PoolParams pp;
    pp.table_plane = scene.table_plane;
    const GraspPool pool = generateGraspPool(*object, robotiqHandE(), pp);
    ASSERT_FALSE(pool.grasps.empty()) << file;

    RenderOptions o;  // what `palpate render --subject-view` draws
    o.color_bar = false;
    o.algorithm_picks = false;
    o.depth_shading = false;
    o.surface_shading = true;
    SceneContent alone;
    alone.cloud = object;
    alone.grid = gridCells(*loaded.cloud, obj.indices);  // the surface over the capture's grid
    SceneContent with = alone;
    with.grasps = pool.grasps;
    const RenderedImage a = renderOffscreen(alone, o);
    const CoverMeasure v = measureCover(a, renderOffscreen(with, o), 30, 10);
    with.subject_pick_ids = spreadPicks(pool, 20);
    const CoverMeasure v20 = measureCover(a, renderOffscreen(with, o), 30, 10);
    with.subject_pick_ids = spreadPicks(pool, 60);
    const CoverMeasure v60 = measureCover(a, renderOffscreen(with, o), 30, 10);
    const std::string rel = fs::relative(file, scenes).string();
    std::printf(
        "subject view: %-40s %4zu grasps, object %6zu px, visible %5.1f%%, with 20 picks "
        "%5.1f%%, with 60 %5.1f%%\n",
        rel.c_str(), pool.grasps.size(), v.object_px, 100.0 * v.share(), 100.0 * v20.share(),
        100.0 * v60.share());
    // The object fills the view (framed on it): at least a tenth of the image.
    EXPECT_GT(v.object_px, a.rgb.size() / 3 / 10) << rel;
    EXPECT_GE(v.share(), 0.70) << rel;
    EXPECT_GE(v20.share(), 0.80) << rel;  // issue 22's bars, the pool drawn too
    EXPECT_GE(v60.share(), 0.70) << rel;
  }
}

}  // namespace
}  // namespace palpate::widgets

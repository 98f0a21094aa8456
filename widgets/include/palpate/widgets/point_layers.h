#pragma once

#include <string>
#include <vector>

#include "palpate/core/types.h"

namespace palpate::widgets {

// How the cloud's points are coloured; exactly one is shown at a time.
enum class ColorLayer {
  kRgb,          // the capture's colours
  kRegions,      // smooth regions, one colour per region, edge points grey (paper Fig. 1)
  kSupervoxels,  // supervoxels, small regions and edge points grey (Fig. 2)
  kSaliency,     // per-point tactile saliency in [0, 1] as a heat map with a colour bar (III-B)
};
const char* toString(ColorLayer layer);
// "rgb" | "regions" | "supervoxels" | "saliency"; throws palpate::Error naming the text.
ColorLayer colorLayerFromString(const std::string& text);

// Per-point arrays behind the colour layers, each aligned with the cloud (same size) or empty when
// that layer is not available. Labels < 0 mean "no label". These are the SaliencyMap's
// regions.labels, supervoxels.point_supervoxel and saliency.
struct PointLayers {
  std::vector<int> regions;
  std::vector<int> supervoxels;
  std::vector<float> saliency;  // [0, 1]; NaN allowed (drawn grey)

  bool has(ColorLayer layer) const;
};

// Throws palpate::Error when a non-empty array's size differs from the cloud's, or a saliency
// value is outside [0, 1] (naming the array, the index and the remedy).
void validateLayers(const Cloud& cloud, const PointLayers& layers);

// How the object is drawn (docs/subject_view.md "The object"). kSurface: a shaded surface, the
// triangles over the depth grid when the cloud has one (an organized cloud, or a CloudGrid from
// the capture), else splats sized from the local spacing and oriented by the normals. kPoints:
// each point as a square (supervoxel debugging).
enum class ObjectStyle { kSurface, kPoints };
const char* toString(ObjectStyle style);
// "surface" | "points"; throws palpate::Error naming the text.
ObjectStyle objectStyleFromString(const std::string& text);

// Overlays drawn over the cloud, each toggled on its own.
enum class Overlay {
  kTactilePoses,    // Fig. 3: green from small regions, blue from supervoxels
  kPool,            // the grasp pool as gripper outlines (Fig. 6, grey)
  kSubjectPicks,    // the subject's picks (Fig. 6, green)
  kAlgorithmPicks,  // the algorithm's picks (Fig. 6, blue); hidden in subject mode
  kColorBar,        // the saliency colour bar (shown only with the saliency layer)
};

// Standard views along the base frame's axes (Z up, docs/method.md "Frames").
// kCapture: from the side the capture was taken from (the drawn grid surface's mean facing, up
// along +z), so the subject first sees what the camera saw; kIsometric when there is no grid.
enum class StandardView { kFront, kBack, kLeft, kRight, kTop, kBottom, kIsometric, kCapture };
const char* toString(StandardView view);

}  // namespace palpate::widgets

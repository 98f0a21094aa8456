#include "palpate/widgets/point_layers.h"

#include <cmath>

#include "palpate/core/error.h"

namespace palpate::widgets {

const char* toString(ColorLayer layer) {
  switch (layer) {
    case ColorLayer::kRgb:
      return "rgb";
    case ColorLayer::kRegions:
      return "regions";
    case ColorLayer::kSupervoxels:
      return "supervoxels";
    case ColorLayer::kSaliency:
      return "saliency";
  }
  return "?";
}

ColorLayer colorLayerFromString(const std::string& text) {
  for (ColorLayer l :
       {ColorLayer::kRgb, ColorLayer::kRegions, ColorLayer::kSupervoxels, ColorLayer::kSaliency}) {
    if (text == toString(l)) return l;
  }
  throw Error("unknown colour layer '" + text +
              "'; use one of rgb, regions, supervoxels, saliency");
}

const char* toString(ObjectStyle style) {
  return style == ObjectStyle::kPoints ? "points" : "surface";
}

ObjectStyle objectStyleFromString(const std::string& text) {
  if (text == "surface") return ObjectStyle::kSurface;
  if (text == "points") return ObjectStyle::kPoints;
  throw Error("unknown object style '" + text + "'; use surface or points");
}

bool PointLayers::has(ColorLayer layer) const {
  switch (layer) {
    case ColorLayer::kRgb:
      return true;
    case ColorLayer::kRegions:
      return !regions.empty();
    case ColorLayer::kSupervoxels:
      return !supervoxels.empty();
    case ColorLayer::kSaliency:
      return !saliency.empty();
  }
  return false;
}

namespace {
template <typename T>
void checkSize(const Cloud& cloud, const std::vector<T>& values, const char* name) {
  if (!values.empty() && values.size() != cloud.size()) {
    throw Error(std::string("the ") + name + " layer has " + std::to_string(values.size()) +
                " values for a cloud of " + std::to_string(cloud.size()) +
                " points; compute it on this very cloud (same points, same order)");
  }
}
}  // namespace

void validateLayers(const Cloud& cloud, const PointLayers& layers) {
  checkSize(cloud, layers.regions, "regions");
  checkSize(cloud, layers.supervoxels, "supervoxels");
  checkSize(cloud, layers.saliency, "saliency");
  for (std::size_t i = 0; i < layers.saliency.size(); ++i) {
    const float v = layers.saliency[i];
    if (!std::isnan(v) && (v < 0.f || v > 1.f)) {
      throw Error("saliency value " + std::to_string(v) + " at point " + std::to_string(i) +
                  " is outside [0, 1]; pass the SaliencyMap's per-point value, not a distance");
    }
  }
}

const char* toString(StandardView view) {
  switch (view) {
    case StandardView::kFront:
      return "front";
    case StandardView::kBack:
      return "back";
    case StandardView::kLeft:
      return "left";
    case StandardView::kRight:
      return "right";
    case StandardView::kTop:
      return "top";
    case StandardView::kBottom:
      return "bottom";
    case StandardView::kIsometric:
      return "isometric";
    case StandardView::kCapture:
      return "capture";
  }
  return "?";
}

}  // namespace palpate::widgets

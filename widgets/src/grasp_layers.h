#pragma once

// The grasp layers of a CloudScene (docs/subject_view.md): the pool's light markers as one merged
// poly-data with a colour per point (state and dimming are recolourings, never rebuilds), the
// full outlines of the subject's and the algorithm's picks (rebuilt when the picks change) and
// the hovered grasp's outline (the only thing rebuilt on hover).

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "palpate/widgets/screen_picker.h"

class vtkPolyData;
class vtkRenderer;

namespace palpate::widgets::detail {

// Sets `poly` to lines from a flat list of segment end points (2k, 2k+1), float points.
void fillLines(vtkPolyData* poly, const std::vector<Eigen::Vector3d>& ends);

class GraspLayers {
 public:
  explicit GraspLayers(vtkRenderer* renderer);
  ~GraspLayers();
  GraspLayers(const GraspLayers&) = delete;
  GraspLayers& operator=(const GraspLayers&) = delete;

  // Replaces the glyphs; every state kGlyphPool, nothing dimmed.
  void setGlyphs(const std::vector<GlyphShape>& glyphs);
  // One GlyphStateBits value per glyph (size checked by the caller).
  void setStates(const std::vector<std::uint8_t>& states);
  // One flag per glyph: drawn faded (its contacts face away from the camera).
  void setDimmed(const std::vector<char>& dimmed);
  void setVisibility(bool pool, bool subject, bool algorithm);
  void setPoolOpacity(double opacity);
  double poolOpacity() const;
  void setBackground(const double rgb[3]);

  // Counters for tests and benchmarks: how often each layer's geometry was rebuilt.
  struct Rebuilds {
    int markers = 0, outlines = 0, hover = 0, recolours = 0;
  };
  Rebuilds rebuilds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpate::widgets::detail

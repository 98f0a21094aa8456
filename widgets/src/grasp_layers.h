#pragma once

// The grasp layers of a CloudScene (docs/subject_view.md "The grasps"): the pool's light marks as
// one merged poly-data with a colour per point (state and dimming are recolourings, never
// rebuilds); the compact marks of the subject's picks (numbered in pick order) and of the
// algorithm's (rebuilt when the picks change); and the hovered grasp's full outline (the only
// thing rebuilt on hover), in one colour for an unpicked grasp and another for a picked one.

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

  // Replaces the glyphs; every state kGlyphPool, nothing dimmed, no pick order.
  void setGlyphs(const std::vector<GlyphShape>& glyphs);
  // One GlyphStateBits value per glyph (size checked by the caller).
  void setStates(const std::vector<std::uint8_t>& states);
  // Rows of the subject's picks in pick order (rows checked by the caller): their numbers.
  void setPickOrder(const std::vector<int>& rows);
  // One flag per glyph: drawn faded (its contacts face away from the camera).
  void setDimmed(const std::vector<char>& dimmed);
  // One flag per glyph: its number (if it has one) is shown (its stem's end is in sight).
  void setLabelAnchorsVisible(const std::vector<char>& visible);
  void setVisibility(bool pool, bool subject, bool algorithm);
  void setPoolOpacity(double opacity);
  double poolOpacity() const;
  void setBackground(const double rgb[3]);
  // The numbers drawn now (tests): text and glyph row of each visible label.
  std::vector<std::pair<int, int>> shownLabels() const;

  // Counters for tests and benchmarks: how often each layer's geometry was rebuilt.
  struct Rebuilds {
    int markers = 0, picks = 0, hover = 0, recolours = 0;
  };
  Rebuilds rebuilds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpate::widgets::detail

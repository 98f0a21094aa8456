#include "grasp_layers.h"

#include <algorithm>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include "palpate/widgets/cloud_scene.h"

namespace palpate::widgets::detail {
namespace {

// Fig. 6 colours (0-255 RGB): pool grey, participant green, algorithm blue, hover yellow.
constexpr unsigned char kPoolColour[3] = {205, 205, 205};
constexpr unsigned char kSubjectColour[3] = {26, 217, 51};
constexpr unsigned char kAlgorithmColour[3] = {38, 89, 255};
constexpr unsigned char kHoverColour[3] = {255, 217, 0};
constexpr double kDimShare = 0.30;  // a dimmed marker: this much of its colour, the rest background

// The marker's points per glyph: contact 0, contact 1, origin, stem end.
constexpr int kMarkerPoints = 4;


struct LineLayer {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;
  LineLayer(const unsigned char colour[3], double width) {
    mapper->SetInputData(poly);
    mapper->ScalarVisibilityOff();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
    actor->GetProperty()->SetLineWidth(static_cast<float>(width));
    actor->GetProperty()->SetPointSize(6.0f);
    actor->GetProperty()->LightingOff();
    actor->PickableOff();
  }
};

}  // namespace

void fillLines(vtkPolyData* poly, const std::vector<Eigen::Vector3d>& ends) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(ends.size()));
  for (std::size_t i = 0; i < ends.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), ends[i].data());
  }
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(ends.size() / 2),
                       static_cast<vtkIdType>(ends.size()));
  for (std::size_t i = 0; i + 1 < ends.size(); i += 2) {
    const vtkIdType ids[2] = {static_cast<vtkIdType>(i), static_cast<vtkIdType>(i + 1)};
    lines->InsertNextCell(2, ids);
  }
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->Modified();
}

struct GraspLayers::Impl {
  vtkSmartPointer<vtkRenderer> renderer;
  // The pool's markers: one poly-data, lines (contact to contact, origin to stem end) and the
  // two contacts as vertices, coloured per point.
  vtkNew<vtkPolyData> markers;
  vtkNew<vtkPolyDataMapper> marker_mapper;
  vtkNew<vtkActor> marker_actor;
  vtkSmartPointer<vtkUnsignedCharArray> colours;
  // Outlines. Width 1: wider lines take a geometry-shader path that costs ~0.5 ms per glyph on
  // Mesa's software renderer; only the hovered one is drawn wider.
  LineLayer algorithm{kAlgorithmColour, 1.0};
  LineLayer subject{kSubjectColour, 1.0};
  LineLayer hover{kHoverColour, 2.0};
  std::vector<GlyphShape> glyphs;
  std::vector<std::uint8_t> states;
  std::vector<char> dimmed;
  bool show_pool = true, show_subject = true, show_algorithm = true;
  double background[3] = {0.16, 0.17, 0.20};
  Rebuilds counts;

  explicit Impl(vtkRenderer* r) : renderer(r) {
    marker_mapper->SetInputData(markers);
    marker_mapper->SetScalarModeToUsePointData();
    marker_mapper->SetColorModeToDirectScalars();
    marker_mapper->ScalarVisibilityOn();
    marker_actor->SetMapper(marker_mapper);
    marker_actor->GetProperty()->SetLineWidth(1.0f);
    marker_actor->GetProperty()->SetPointSize(4.0f);
    marker_actor->GetProperty()->LightingOff();
    marker_actor->PickableOff();
    for (vtkActor* a :
         {marker_actor.Get(), algorithm.actor.Get(), subject.actor.Get(), hover.actor.Get()}) {
      renderer->AddActor(a);
    }
  }
  ~Impl() {
    for (vtkActor* a :
         {marker_actor.Get(), algorithm.actor.Get(), subject.actor.Get(), hover.actor.Get()}) {
      renderer->RemoveActor(a);
    }
  }

  bool algorithmShown(std::uint8_t s) const { return (s & kGlyphAlgorithm) && show_algorithm; }

  void colourOf(std::size_t i, unsigned char out[3]) const {
    const std::uint8_t s = states[i];
    const unsigned char* c = kPoolColour;
    if (s & kGlyphHovered) {
      c = kHoverColour;
    } else if ((s & kGlyphSubject) && show_subject) {
      c = kSubjectColour;
    } else if (algorithmShown(s)) {
      c = kAlgorithmColour;
    }
    const bool dim = c == kPoolColour && i < dimmed.size() && dimmed[i];
    for (int k = 0; k < 3; ++k) {
      out[k] = dim ? static_cast<unsigned char>(kDimShare * c[k] +
                                                (1.0 - kDimShare) * 255.0 * background[k])
                   : c[k];
    }
  }

  void recolour(std::size_t i) {
    unsigned char c[3];
    colourOf(i, c);
    for (int k = 0; k < kMarkerPoints; ++k) {
      colours->SetTypedTuple(static_cast<vtkIdType>(kMarkerPoints * i + k), c);
    }
  }

  void recolourAll() {
    if (!colours) return;
    for (std::size_t i = 0; i < glyphs.size(); ++i) recolour(i);
    colours->Modified();
    ++counts.recolours;
  }

  void buildMarkers() {
    const std::size_t n = glyphs.size();
    vtkNew<vtkPoints> points;
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(static_cast<vtkIdType>(kMarkerPoints * n));
    vtkNew<vtkCellArray> lines, verts;
    lines->AllocateExact(static_cast<vtkIdType>(2 * n), static_cast<vtkIdType>(4 * n));
    verts->AllocateExact(static_cast<vtkIdType>(2 * n), static_cast<vtkIdType>(2 * n));
    for (std::size_t i = 0; i < n; ++i) {
      const GlyphShape& g = glyphs[i];
      const vtkIdType b = static_cast<vtkIdType>(kMarkerPoints * i);
      points->SetPoint(b, g.contacts[0].data());
      points->SetPoint(b + 1, g.contacts[1].data());
      points->SetPoint(b + 2, g.handle.data());
      points->SetPoint(b + 3, g.stem_end.data());
      const vtkIdType contact_line[2] = {b, b + 1}, stem[2] = {b + 2, b + 3};
      lines->InsertNextCell(2, contact_line);
      lines->InsertNextCell(2, stem);
      verts->InsertNextCell(1, &b);
      const vtkIdType other = b + 1;
      verts->InsertNextCell(1, &other);
    }
    colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colours->SetName("colours");
    colours->SetNumberOfComponents(3);
    colours->SetNumberOfTuples(static_cast<vtkIdType>(kMarkerPoints * n));
    markers->Initialize();
    markers->SetPoints(points);
    markers->SetLines(lines);
    markers->SetVerts(verts);
    markers->GetPointData()->SetScalars(colours);
    markers->Modified();
    ++counts.markers;
    recolourAll();
  }

  void buildOutlines() {
    std::vector<Eigen::Vector3d> subject_ends, algorithm_ends;
    for (std::size_t i = 0; i < glyphs.size(); ++i) {
      const auto& seg = glyphs[i].segments;
      if (states[i] & kGlyphSubject) {
        subject_ends.insert(subject_ends.end(), seg.begin(), seg.end());
      } else if (algorithmShown(states[i])) {
        // A grasp in both sets is drawn green (the subject's); its marker says so too.
        algorithm_ends.insert(algorithm_ends.end(), seg.begin(), seg.end());
      }
    }
    fillLines(subject.poly, subject_ends);
    fillLines(algorithm.poly, algorithm_ends);
    ++counts.outlines;
  }

  void buildHover() {
    std::vector<Eigen::Vector3d> ends;
    for (std::size_t i = 0; i < glyphs.size(); ++i) {
      if (!(states[i] & kGlyphHovered)) continue;
      const GlyphShape& g = glyphs[i];
      ends.insert(ends.end(), g.segments.begin(), g.segments.end());
      for (const Eigen::Vector3d& p : {g.contacts[0], g.contacts[1], g.handle, g.stem_end}) {
        ends.push_back(p);
      }
    }
    fillLines(hover.poly, ends);
    ++counts.hover;
  }

  void updateVisibility() {
    marker_actor->SetVisibility(show_pool && !glyphs.empty());
    subject.actor->SetVisibility(show_subject);
    algorithm.actor->SetVisibility(show_algorithm);
    hover.actor->SetVisibility(show_pool);  // hover helps the subject aim
  }
};

GraspLayers::GraspLayers(vtkRenderer* renderer) : impl_(std::make_unique<Impl>(renderer)) {}
GraspLayers::~GraspLayers() = default;

void GraspLayers::setGlyphs(const std::vector<GlyphShape>& glyphs) {
  Impl& d = *impl_;
  d.glyphs = glyphs;
  d.states.assign(glyphs.size(), kGlyphPool);
  d.dimmed.assign(glyphs.size(), 0);
  d.buildMarkers();
  d.buildOutlines();
  d.buildHover();
  d.updateVisibility();
}

void GraspLayers::setStates(const std::vector<std::uint8_t>& states) {
  Impl& d = *impl_;
  bool picks_changed = false, hover_changed = false;
  std::vector<std::size_t> changed;
  for (std::size_t i = 0; i < states.size() && i < d.states.size(); ++i) {
    const std::uint8_t diff = states[i] ^ d.states[i];
    if (!diff) continue;
    changed.push_back(i);
    picks_changed |= (diff & (kGlyphSubject | kGlyphAlgorithm)) != 0;
    hover_changed |= (diff & kGlyphHovered) != 0;
  }
  if (changed.empty()) return;
  d.states = states;
  if (picks_changed) d.buildOutlines();
  if (hover_changed) d.buildHover();
  for (std::size_t i : changed) d.recolour(i);
  d.colours->Modified();
  ++d.counts.recolours;
}

void GraspLayers::setDimmed(const std::vector<char>& dimmed) {
  Impl& d = *impl_;
  if (dimmed == d.dimmed || dimmed.size() != d.glyphs.size()) return;
  d.dimmed = dimmed;
  d.recolourAll();
}

void GraspLayers::setVisibility(bool pool, bool subject, bool algorithm) {
  Impl& d = *impl_;
  const bool algorithm_changed = d.show_algorithm != algorithm;
  const bool subject_changed = d.show_subject != subject;
  d.show_pool = pool;
  d.show_subject = subject;
  d.show_algorithm = algorithm;
  if (algorithm_changed) d.buildOutlines();
  if (algorithm_changed || subject_changed) d.recolourAll();
  d.updateVisibility();
}

void GraspLayers::setPoolOpacity(double opacity) {
  impl_->marker_actor->GetProperty()->SetOpacity(std::clamp(opacity, 0.0, 1.0));
}

double GraspLayers::poolOpacity() const { return impl_->marker_actor->GetProperty()->GetOpacity(); }

void GraspLayers::setBackground(const double rgb[3]) {
  for (int k = 0; k < 3; ++k) impl_->background[k] = rgb[k];
  impl_->recolourAll();
}

GraspLayers::Rebuilds GraspLayers::rebuilds() const { return impl_->counts; }

}  // namespace palpate::widgets::detail

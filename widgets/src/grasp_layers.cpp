#include "grasp_layers.h"

#include <algorithm>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "palpate/widgets/cloud_scene.h"

namespace palpate::widgets::detail {
namespace {

// Fig. 6 colours (0-255 RGB): pool grey, participant green, algorithm blue, hover yellow; a
// hovered grasp the subject already picked is outlined in orange (a click removes it).
constexpr unsigned char kPoolColour[3] = {205, 205, 205};
constexpr unsigned char kSubjectColour[3] = {26, 217, 51};
constexpr unsigned char kAlgorithmColour[3] = {38, 89, 255};
constexpr unsigned char kHoverColour[3] = {255, 217, 0};
constexpr unsigned char kHoverPickedColour[3] = {255, 110, 40};
constexpr double kDimShare = 0.30;  // a dimmed marker: this much of its colour, the rest background

// The mark's points per glyph: contact 0, contact 1, stem base, stem end.
constexpr int kMarkerPoints = 4;
constexpr float kPoolDotPx = 4.0f;  // the pool's contact dots
constexpr float kPickDotPx = 8.0f;  // a pick's contact dots
constexpr float kPickStemPx = 2.0f;
constexpr double kLabelOut = 0.004;  // m: a pick's number this far beyond its stem's end

// Points, vertex cells at the contacts and stem lines of some glyphs' marks.
void fillMarks(vtkPolyData* poly, const std::vector<GlyphShape>& glyphs,
               const std::vector<std::size_t>& which) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(kMarkerPoints * which.size()));
  vtkNew<vtkCellArray> lines, verts;
  lines->AllocateExact(static_cast<vtkIdType>(which.size()),
                       static_cast<vtkIdType>(2 * which.size()));
  verts->AllocateExact(static_cast<vtkIdType>(2 * which.size()),
                       static_cast<vtkIdType>(2 * which.size()));
  for (std::size_t k = 0; k < which.size(); ++k) {
    const GlyphShape& g = glyphs[which[k]];
    const vtkIdType b = static_cast<vtkIdType>(kMarkerPoints * k);
    points->SetPoint(b, g.contacts[0].data());
    points->SetPoint(b + 1, g.contacts[1].data());
    points->SetPoint(b + 2, g.stem_base.data());
    points->SetPoint(b + 3, g.stem_end.data());
    const vtkIdType stem[2] = {b + 2, b + 3};
    lines->InsertNextCell(2, stem);
    verts->InsertNextCell(1, &b);
    const vtkIdType other = b + 1;
    verts->InsertNextCell(1, &other);
  }
  poly->Initialize();
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->SetVerts(verts);
  poly->Modified();
}

struct LineLayer {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;
  LineLayer(const unsigned char colour[3], double width, float point_px = 6.0f) {
    mapper->SetInputData(poly);
    mapper->ScalarVisibilityOff();
    actor->SetMapper(mapper);
    setColour(colour);
    actor->GetProperty()->SetLineWidth(static_cast<float>(width));
    actor->GetProperty()->SetPointSize(point_px);
    actor->GetProperty()->LightingOff();
    actor->PickableOff();
  }
  void setColour(const unsigned char colour[3]) {
    actor->GetProperty()->SetColor(colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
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
  // The pool's marks: one poly-data, the stems as lines and the two contacts as vertices,
  // coloured per point.
  vtkNew<vtkPolyData> markers;
  vtkNew<vtkPolyDataMapper> marker_mapper;
  vtkNew<vtkActor> marker_actor;
  vtkSmartPointer<vtkUnsignedCharArray> colours;
  // The picks' compact marks (larger dots, a thicker stem) and the hovered grasp's outline.
  LineLayer algorithm{kAlgorithmColour, kPickStemPx, kPickDotPx};
  LineLayer subject{kSubjectColour, kPickStemPx, kPickDotPx};
  LineLayer hover{kHoverColour, 2.0, kPickDotPx};
  std::vector<vtkSmartPointer<vtkTextActor>> labels;  // per pick in order: its number
  std::vector<int> order;                             // rows of the subject's picks, in order
  std::vector<char> label_seen;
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
    marker_actor->GetProperty()->SetPointSize(kPoolDotPx);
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
    for (auto& l : labels) renderer->RemoveActor2D(l);
  }

  bool algorithmShown(std::uint8_t s) const { return (s & kGlyphAlgorithm) && show_algorithm; }

  void colourOf(std::size_t i, unsigned char out[3]) const {
    const std::uint8_t s = states[i];
    const unsigned char* c = kPoolColour;
    if ((s & kGlyphHovered) && !(s & kGlyphSubject)) {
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
    std::vector<std::size_t> all(glyphs.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    fillMarks(markers, glyphs, all);
    colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colours->SetName("colours");
    colours->SetNumberOfComponents(3);
    colours->SetNumberOfTuples(static_cast<vtkIdType>(kMarkerPoints * glyphs.size()));
    markers->GetPointData()->SetScalars(colours);
    ++counts.markers;
    recolourAll();
  }

  void buildPicks() {
    std::vector<std::size_t> mine, theirs;
    for (std::size_t i = 0; i < glyphs.size(); ++i) {
      if (states[i] & kGlyphSubject) {
        mine.push_back(i);
      } else if (algorithmShown(states[i])) {
        // A grasp in both sets is drawn green (the subject's); its marker says so too.
        theirs.push_back(i);
      }
    }
    fillMarks(subject.poly, glyphs, mine);
    fillMarks(algorithm.poly, glyphs, theirs);
    ++counts.picks;
  }

  void buildLabels() {
    for (auto& l : labels) renderer->RemoveActor2D(l);
    labels.clear();
    for (std::size_t k = 0; k < order.size(); ++k) {
      const GlyphShape& g = glyphs[static_cast<std::size_t>(order[k])];
      auto text = vtkSmartPointer<vtkTextActor>::New();
      text->SetInput(std::to_string(k + 1).c_str());
      vtkTextProperty* p = text->GetTextProperty();
      p->SetFontSize(13);
      p->BoldOn();
      p->ShadowOn();
      p->SetColor(kSubjectColour[0] / 255.0, kSubjectColour[1] / 255.0, kSubjectColour[2] / 255.0);
      p->SetJustificationToCentered();
      p->SetVerticalJustificationToCentered();
      const Eigen::Vector3d at = g.stem_end - kLabelOut * g.approach;
      text->GetPositionCoordinate()->SetCoordinateSystemToWorld();
      text->GetPositionCoordinate()->SetValue(at.x(), at.y(), at.z());
      text->PickableOff();
      renderer->AddActor2D(text);
      labels.push_back(text);
    }
    updateLabels();
  }

  void updateLabels() {
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const auto row = static_cast<std::size_t>(order[k]);
      const bool seen = row >= label_seen.size() || label_seen[row];
      labels[k]->SetVisibility(show_subject && seen);
    }
  }

  void buildHover() {
    std::vector<Eigen::Vector3d> ends;
    bool picked = false;
    for (std::size_t i = 0; i < glyphs.size(); ++i) {
      if (!(states[i] & kGlyphHovered)) continue;
      const GlyphShape& g = glyphs[i];
      picked = picked || ((states[i] & kGlyphSubject) && show_subject);
      ends.insert(ends.end(), g.segments.begin(), g.segments.end());
      ends.push_back(g.stem_base);
      ends.push_back(g.stem_end);
    }
    fillLines(hover.poly, ends);
    hover.setColour(picked ? kHoverPickedColour : kHoverColour);
    ++counts.hover;
  }

  void updateVisibility() {
    marker_actor->SetVisibility(show_pool && !glyphs.empty());
    subject.actor->SetVisibility(show_subject);
    algorithm.actor->SetVisibility(show_algorithm);
    hover.actor->SetVisibility(show_pool);  // hover helps the subject aim
    updateLabels();
  }
};

GraspLayers::GraspLayers(vtkRenderer* renderer) : impl_(std::make_unique<Impl>(renderer)) {}
GraspLayers::~GraspLayers() = default;

void GraspLayers::setGlyphs(const std::vector<GlyphShape>& glyphs) {
  Impl& d = *impl_;
  d.glyphs = glyphs;
  d.states.assign(glyphs.size(), kGlyphPool);
  d.dimmed.assign(glyphs.size(), 0);
  d.label_seen.assign(glyphs.size(), 1);
  d.order.clear();
  d.buildMarkers();
  d.buildPicks();
  d.buildHover();
  d.buildLabels();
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
    // A hover change, or a pick change of the hovered grasp (its outline's colour).
    hover_changed |= (diff & kGlyphHovered) != 0 || (states[i] & kGlyphHovered) != 0;
  }
  if (changed.empty()) return;
  d.states = states;
  if (picks_changed) d.buildPicks();
  if (hover_changed) d.buildHover();
  for (std::size_t i : changed) d.recolour(i);
  d.colours->Modified();
  ++d.counts.recolours;
}

void GraspLayers::setPickOrder(const std::vector<int>& rows) {
  Impl& d = *impl_;
  if (rows == d.order) return;
  d.order = rows;
  d.buildLabels();
}

void GraspLayers::setDimmed(const std::vector<char>& dimmed) {
  Impl& d = *impl_;
  if (dimmed == d.dimmed || dimmed.size() != d.glyphs.size()) return;
  d.dimmed = dimmed;
  d.recolourAll();
}

void GraspLayers::setLabelAnchorsVisible(const std::vector<char>& visible) {
  Impl& d = *impl_;
  if (visible.size() != d.glyphs.size() || visible == d.label_seen) return;
  d.label_seen = visible;
  d.updateLabels();
}

std::vector<std::pair<int, int>> GraspLayers::shownLabels() const {
  std::vector<std::pair<int, int>> out;
  for (std::size_t k = 0; k < impl_->labels.size(); ++k) {
    if (impl_->labels[k]->GetVisibility())
      out.emplace_back(static_cast<int>(k + 1), impl_->order[k]);
  }
  return out;
}

void GraspLayers::setVisibility(bool pool, bool subject, bool algorithm) {
  Impl& d = *impl_;
  const bool algorithm_changed = d.show_algorithm != algorithm;
  const bool subject_changed = d.show_subject != subject;
  d.show_pool = pool;
  d.show_subject = subject;
  d.show_algorithm = algorithm;
  if (algorithm_changed) d.buildPicks();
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

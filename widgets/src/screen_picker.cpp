#include "palpate/widgets/screen_picker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "palpate/core/error.h"

namespace palpate::widgets {

GlyphShape gripperGlyph(const Grasp& grasp, const GripperOutline& o) {
  const Eigen::Isometry3d& f = grasp.frame;
  const double half = 0.5 * grasp.width;
  const double tip = o.tip_offset;
  const double palm = o.tip_offset - o.finger_depth;
  const double outer = half + o.finger_thickness;
  auto at = [&f](double x, double y) { return Eigen::Vector3d(f * Eigen::Vector3d(x, y, 0.0)); };
  GlyphShape g;
  g.handle = f.translation();
  g.contacts[0] = at(0.0, -half);
  g.contacts[1] = at(0.0, half);
  g.approach = f.linear().col(0).normalized();
  g.stem_base = g.handle;
  g.stem_end = at(-o.marker_stem, 0.0);
  const Eigen::Vector3d pts[][2] = {
      // Each finger as a thin rectangle: inner face (pad side) and outer face, joined at the tip.
      {at(tip, -half), at(palm, -half)},
      {at(tip, -outer), at(palm, -outer)},
      {at(tip, -half), at(tip, -outer)},
      {at(tip, half), at(palm, half)},
      {at(tip, outer), at(palm, outer)},
      {at(tip, half), at(tip, outer)},
      {at(palm, -outer), at(palm, outer)},             // palm bar
      {at(palm, 0.0), at(palm - o.stem_length, 0.0)},  // stem towards the wrist
  };
  g.segments.reserve(2 * std::size(pts));
  for (const auto& s : pts) {
    g.segments.push_back(s[0]);
    g.segments.push_back(s[1]);
  }
  return g;
}

void snapContacts(GlyphShape& glyph, const Grasp& grasp, const Cloud& cloud,
                  const std::vector<int>& near, const GripperOutline& o) {
  const Eigen::Isometry3d inv = grasp.frame.inverse();
  const double hx = 0.5 * o.pad_length, hz = 0.5 * o.pad_width, hy = 0.5 * grasp.width + 0.005;
  constexpr double kAxisReach = 0.004;     // m: points this close to the approach axis are on it
  constexpr double kContactLift = 0.0015;  // m
  double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin, xmin = ymin;
  for (int i : near) {
    const PointT& p = cloud[static_cast<std::size_t>(i)];
    const Eigen::Vector3d w(p.x, p.y, p.z);
    const Eigen::Vector3d q = inv * w;
    if (q.y() * q.y() + q.z() * q.z() <= kAxisReach * kAxisReach && q.x() < xmin) {
      xmin = q.x();
      glyph.stem_base = grasp.frame * Eigen::Vector3d(q.x(), 0.0, 0.0);
    }
    if (!(std::abs(q.x()) <= hx && std::abs(q.z()) <= hz && std::abs(q.y()) <= hy)) continue;
    // Each dot sits kContactLift outside the surface, towards its pad, so a surface drawn
    // through the point does not hide half of it.
    if (q.y() < ymin) {
      ymin = q.y();
      glyph.contacts[0] = w - kContactLift * grasp.closing();
    }
    if (q.y() > ymax) {
      ymax = q.y();
      glyph.contacts[1] = w + kContactLift * grasp.closing();
    }
  }
  glyph.stem_end = glyph.stem_base - o.marker_stem * glyph.approach;
}

bool ViewProjection::project(const Eigen::Vector3d& world, Eigen::Vector2d& pixel,
                             double& depth) const {
  const Eigen::Vector4d h = world_to_ndc * world.homogeneous();
  if (!(h.w() > 0.0)) return false;
  const Eigen::Vector3d ndc = h.head<3>() / h.w();
  if (ndc.z() < -1.0 || ndc.z() > 1.0) return false;
  // As vtkViewport::NormalizedDisplayToDisplay over the whole widget, then y flipped to Qt's.
  pixel.x() = 0.5 * (ndc.x() + 1.0) * width;
  pixel.y() = height - 0.5 * (ndc.y() + 1.0) * height;
  depth = ndc.z();
  return true;
}

double ViewProjection::eyeDepth(const Eigen::Vector3d& world) const {
  return -(world_to_eye.row(2).dot(world.homogeneous()));
}

// --- DepthOccluder ----------------------------------------------------------------------------

DepthOccluder::DepthOccluder(const Cloud& cloud, const ViewProjection& view, double splat_radius_px,
                             double tolerance_m, int cell_px)
    : view_(view), cell_(cell_px), tolerance_(tolerance_m) {
  if (view.width <= 0 || view.height <= 0 || cell_px < 1 || !(splat_radius_px > 0.0) ||
      !(tolerance_m >= 0.0)) {
    throw Error("occluder: view " + std::to_string(view.width) + " x " +
                std::to_string(view.height) + " px, cell " + std::to_string(cell_px) +
                " px, splat radius and tolerance must be positive");
  }
  cols_ = (view.width + cell_ - 1) / cell_;
  rows_ = (view.height + cell_ - 1) / cell_;
  depth_.assign(static_cast<std::size_t>(cols_) * rows_, std::numeric_limits<float>::infinity());
  const double r_cells = splat_radius_px / cell_;
  const int reach = static_cast<int>(std::floor(r_cells));
  const double r2 = (r_cells + 0.5) * (r_cells + 0.5);
  for (const PointT& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d w(p.x, p.y, p.z);
    Eigen::Vector2d px;
    double ndc = 0;
    if (!view_.project(w, px, ndc)) continue;
    const float d = static_cast<float>(view_.eyeDepth(w));
    const int cx = static_cast<int>(std::floor(px.x() / cell_));
    const int cy = static_cast<int>(std::floor(px.y() / cell_));
    for (int dy = -reach; dy <= reach; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= rows_) continue;
      for (int dx = -reach; dx <= reach; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= cols_ || dx * dx + dy * dy > r2) continue;
        float& cell = depth_[static_cast<std::size_t>(y) * cols_ + x];
        cell = std::min(cell, d);
      }
    }
  }
}

bool DepthOccluder::visibleAt(const Eigen::Vector2d& px, double eye_depth) const {
  if (depth_.empty()) return true;
  const int x = static_cast<int>(std::floor(px.x() / cell_));
  const int y = static_cast<int>(std::floor(px.y() / cell_));
  if (x < 0 || y < 0 || x >= cols_ || y >= rows_) return true;  // off the buffer: nothing drawn
  return eye_depth <= depth_[static_cast<std::size_t>(y) * cols_ + x] + tolerance_;
}

bool DepthOccluder::visible(const Eigen::Vector3d& world) const {
  if (depth_.empty()) return true;
  Eigen::Vector2d px;
  double ndc = 0;
  if (!view_.project(world, px, ndc)) return false;
  return visibleAt(px, view_.eyeDepth(world));
}

double DepthOccluder::coverage() const {
  if (depth_.empty()) return 0.0;
  std::size_t n = 0;
  for (float d : depth_) n += std::isfinite(d);
  return static_cast<double>(n) / static_cast<double>(depth_.size());
}

// --- ScreenPicker -----------------------------------------------------------------------------

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

namespace {

// Samples of the stem (8 mm; at the subject view's scale, ~3-5 px per mm, one every few px).
constexpr int kStemSamples = 6;

}  // namespace

void ScreenPicker::setGlyphs(std::vector<GlyphShape> glyphs) { glyphs_ = std::move(glyphs); }

void ScreenPicker::sampleGlyph(std::size_t i, const ViewProjection& view,
                               const DepthOccluder* occluder,
                               std::vector<std::vector<Sample>>& runs) const {
  runs.clear();
  const GlyphShape& g = glyphs_[i];
  auto piece = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n) {
    std::vector<Sample> run;
    run.reserve(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector3d w =
          n > 0 ? Eigen::Vector3d(a + (b - a) * (static_cast<double>(k) / n)) : a;
      Sample s;
      if (view.project(w, s.px, s.depth)) {
        s.visible = !occluder || occluder->visibleAt(s.px, view.eyeDepth(w));
      }
      run.push_back(s);
    }
    runs.push_back(std::move(run));
  };
  // The stem first, from its outer end: visibleAnchors takes the first visible sample. Each
  // contact dot is a piece of one sample.
  piece(g.stem_end, g.stem_base, kStemSamples);
  piece(g.contacts[0], g.contacts[0], 0);
  piece(g.contacts[1], g.contacts[1], 0);
}

std::vector<PickResult> ScreenPicker::candidates(const ViewProjection& view,
                                                 const Eigen::Vector2d& click,
                                                 const PickParams& params,
                                                 const DepthOccluder* occluder) const {
  if (view.width <= 0 || view.height <= 0) {
    throw Error("pick: the view is " + std::to_string(view.width) + " x " +
                std::to_string(view.height) + " px; pick only in a shown, non-empty view");
  }
  std::vector<PickResult> out;
  std::vector<std::vector<Sample>> runs;
  for (std::size_t i = 0; i < glyphs_.size(); ++i) {
    sampleGlyph(i, view, occluder, runs);
    double best = std::numeric_limits<double>::infinity(), best_depth = 0.0;
    for (const auto& run : runs) {
      for (std::size_t k = 0; k < run.size(); ++k) {
        if (!run[k].visible) continue;
        // A visible sample alone, or the visible piece to the next visible sample.
        double d = (run[k].px - click).norm();
        if (k + 1 < run.size() && run[k + 1].visible) {
          d = std::min(d, segmentDistance(click, run[k].px, run[k + 1].px));
        }
        if (d < best || (d == best && run[k].depth < best_depth)) {
          best = d;
          best_depth = run[k].depth;
        }
      }
    }
    if (best <= params.radius_px) {
      out.push_back(PickResult{static_cast<int>(i), best, best_depth});
    }
  }
  std::sort(out.begin(), out.end(), [](const PickResult& a, const PickResult& b) {
    if (a.distance_px != b.distance_px) return a.distance_px < b.distance_px;
    if (a.depth != b.depth) return a.depth < b.depth;
    return a.index < b.index;
  });
  return out;
}

PickResult ScreenPicker::pick(const ViewProjection& view, const Eigen::Vector2d& click,
                              const PickParams& params, const DepthOccluder* occluder) const {
  const std::vector<PickResult> c = candidates(view, click, params, occluder);
  return c.empty() ? PickResult{} : c.front();
}

std::vector<Eigen::Vector2d> ScreenPicker::visibleAnchors(const ViewProjection& view,
                                                          const DepthOccluder* occluder) const {
  std::vector<Eigen::Vector2d> out(glyphs_.size(), Eigen::Vector2d::Constant(std::nan("")));
  std::vector<std::vector<Sample>> runs;
  for (std::size_t i = 0; i < glyphs_.size(); ++i) {
    sampleGlyph(i, view, occluder, runs);
    for (const auto& run : runs) {
      const auto it =
          std::find_if(run.begin(), run.end(), [](const Sample& s) { return s.visible; });
      if (it != run.end()) {
        out[i] = it->px;
        break;
      }
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> ScreenPicker::visiblePoints(std::size_t i, const ViewProjection& view,
                                                         const DepthOccluder* occluder) const {
  if (i >= glyphs_.size()) {
    throw Error("mark " + std::to_string(i) + " is not one of the " +
                std::to_string(glyphs_.size()) + " glyphs");
  }
  std::vector<std::vector<Sample>> runs;
  sampleGlyph(i, view, occluder, runs);
  std::vector<Eigen::Vector2d> out;
  for (const auto& run : runs) {
    for (const Sample& s : run) {
      if (s.visible) out.push_back(s.px);
    }
  }
  return out;
}

int nearestProjectedPoint(const Cloud& cloud, const ViewProjection& view,
                          const Eigen::Vector2d& click, double radius_px) {
  if (!(radius_px > 0)) throw Error("point pick: radius_px must be > 0");
  int best = -1;
  double best_depth = std::numeric_limits<double>::infinity();
  const double r2 = radius_px * radius_px;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    Eigen::Vector2d px;
    double depth = 0;
    if (!view.project(p.getVector3fMap().cast<double>(), px, depth)) continue;
    if ((px - click).squaredNorm() > r2 || depth >= best_depth) continue;
    best = static_cast<int>(i);
    best_depth = depth;
  }
  return best;
}

}  // namespace palpate::widgets

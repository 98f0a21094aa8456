#include "palpate/widgets/pad_view.h"

#include <algorithm>
#include <cmath>

#include <QLinearGradient>
#include <QPainter>
#include <QPen>

#include "palpate/core/error.h"
#include "palpate/widgets/palette.h"

namespace palpate::widgets {

PadView::PadView(QWidget* parent) : QWidget(parent) {
  setObjectName("padView");
  setMinimumSize(kMinWidth, kMinHeight);
  clear();
}

void PadView::clear(const QString& caption) {
  const PadObservation none;
  pads_ = {none.pressure_kpa, none.pressure_kpa};
  for (auto& c : contacts_) c.setConstant(geometry_.rows, geometry_.cols, false);
  caption_ = caption;
  update();
}

std::array<int, 2> PadView::taxelOf(const Eigen::Vector3d& point, const PadGeometry& g) {
  const double col = std::floor((point.x() + g.length / 2) / g.pitchX());
  const double row = std::floor((point.y() + g.width / 2) / g.pitchY());
  if (!(col >= 0 && col < g.cols && row >= 0 && row < g.rows)) return {-1, -1};
  return {static_cast<int>(row), static_cast<int>(col)};
}

void PadView::setProbe(const ProbeObservation& probe, const QString& caption) {
  for (const auto& pad : probe.pads) {
    const Eigen::MatrixXd& m = pad.pressure_kpa;
    if (m.rows() != geometry_.rows || m.cols() != geometry_.cols) {
      throw Error("pad view: probe of grasp " + std::to_string(probe.grasp_id) + " has a " +
                  std::to_string(m.rows()) + " x " + std::to_string(m.cols()) +
                  " pressure image; the pads have " + std::to_string(geometry_.rows) + " x " +
                  std::to_string(geometry_.cols) + " taxels");
    }
  }
  for (int k = 0; k < 2; ++k) {
    pads_[k] = probe.pads[k].pressure_kpa;
    contacts_[k].setConstant(geometry_.rows, geometry_.cols, false);
    for (const Eigen::Vector3d& point : probe.pads[k].contact_points) {
      const auto [r, c] = taxelOf(point, geometry_);
      if (r >= 0) contacts_[k](r, c) = true;
    }
  }
  caption_ = caption;
  update();
}

void PadView::setPressure(const Eigen::MatrixXd& pad0, const Eigen::MatrixXd& pad1,
                          const QString& caption) {
  for (const Eigen::MatrixXd* m : {&pad0, &pad1}) {
    if (m->rows() != geometry_.rows || m->cols() != geometry_.cols || !m->allFinite()) {
      throw Error("pad view: a pressure image is " + std::to_string(m->rows()) + " x " +
                  std::to_string(m->cols()) + (m->allFinite() ? "" : " with non-finite taxels") +
                  "; the pads have " + std::to_string(geometry_.rows) + " x " +
                  std::to_string(geometry_.cols) + " calibrated taxels (kPa)");
    }
  }
  pads_ = {pad0, pad1};
  for (auto& c : contacts_) c.setConstant(geometry_.rows, geometry_.cols, false);
  caption_ = caption;
  update();
}

namespace {
constexpr int kGap = 12;
constexpr double kScaleBar = 10;  // colour bar height (px)
constexpr double kKpaPerPsi = 6.894757;
}  // namespace

PadView::Layout PadView::layoutFor(int width, int height) const {
  Layout l;
  const QFontMetrics fm = fontMetrics();
  // The caption wrapped to the width, at most two lines.
  const QRect wrap(0, 0, std::max(1, width - 2 * kGap), height);
  const int text_h = fm.boundingRect(wrap, Qt::TextWordWrap, caption_).height();
  l.caption_h = std::min(2 * fm.lineSpacing(), text_h) + 4;
  l.label_y = l.caption_h;  // two lines per pad: its name, its peak
  l.image_y = l.label_y + 2 * fm.lineSpacing() + 2;
  // Under the images: a gap, the psi ticks, the bar, the kPa ticks.
  const double scale_h = 4 + fm.lineSpacing() + kScaleBar + fm.lineSpacing() + 2;
  l.cell = std::max(1.0, std::min((width - 3.0 * kGap) / (2.0 * geometry_.cols),
                                  (height - l.image_y - scale_h) / geometry_.rows));
  l.scale_y = l.image_y + geometry_.rows * l.cell + 4 + fm.lineSpacing();
  return l;
}

QRectF PadView::imageRect(int pad) const {
  const Layout l = layoutFor(width(), height());
  const double w = geometry_.cols * l.cell;
  return {kGap + pad * (w + kGap), l.image_y, w, geometry_.rows * l.cell};
}

QRectF PadView::scaleRect() const {
  const Layout l = layoutFor(width(), height());
  return {double(kGap), l.scale_y, 2 * geometry_.cols * l.cell + kGap, kScaleBar};
}

void PadView::paintPad(QPainter& p, int pad, const QRectF& image, double label_y) const {
  const int rows = geometry_.rows, cols = geometry_.cols;
  const double cell = image.width() / cols;
  double peak = 0;  // over the taxels with a reading
  for (Eigen::Index i = 0; i < pads_[pad].size(); ++i) {
    if (std::isfinite(pads_[pad](i))) peak = std::max(peak, pads_[pad](i));
  }
  const int touched = static_cast<int>(contacts_[pad].count());
  QString peak_text = QString("peak %1 kPa").arg(peak, 0, 'f', 1);
  if (touched > 0) peak_text += QString(", %1 in contact").arg(touched);
  const QFontMetrics fm = fontMetrics();
  const int w = static_cast<int>(image.width());
  p.setPen(palette().windowText().color());
  p.drawText(QPointF(image.x(), label_y + fm.ascent()), QString("Finger %1").arg(pad));
  p.drawText(QPointF(image.x(), label_y + fm.lineSpacing() + fm.ascent()),
             fm.elidedText(peak_text, Qt::ElideRight, w));
  p.setPen(Qt::NoPen);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double v = pads_[pad](r, c);
      if (std::isfinite(v)) {
        const Rgb8 rgb = heatColour(v / geometry_.max_pressure_kpa);
        p.setBrush(QColor(rgb[0], rgb[1], rgb[2]));
      } else {
        p.setBrush(QColor(150, 150, 150));  // no reading
      }
      p.drawRect(QRectF(image.x() + c * cell, image.y() + r * cell, cell - 0.5, cell - 0.5));
    }
  }
  // Contact taxels: a white square outline inside the cell, legible on every heat colour.
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(QColor(255, 255, 255), std::max(1.0, cell / 8)));
  const double inset = cell / 4;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!contacts_[pad](r, c)) continue;
      p.drawRect(QRectF(image.x() + c * cell + inset, image.y() + r * cell + inset,
                        cell - 2 * inset - 0.5, cell - 2 * inset - 0.5));
    }
  }
}

void PadView::paintScale(QPainter& p, const QRectF& bar) const {
  // The sensor's range as a gradient, 0-5 psi; ticks every psi, in psi above and kPa below.
  QLinearGradient g(bar.topLeft(), bar.topRight());
  for (int k = 0; k <= 10; ++k) {
    const Rgb8 rgb = heatColour(k / 10.0);
    g.setColorAt(k / 10.0, QColor(rgb[0], rgb[1], rgb[2]));
  }
  p.setPen(Qt::NoPen);
  p.setBrush(g);
  p.drawRect(bar);
  const QFontMetrics fm = fontMetrics();
  const double psi_max = geometry_.max_pressure_kpa / kKpaPerPsi;
  p.setPen(palette().windowText().color());
  for (int psi = 0; psi <= static_cast<int>(std::floor(psi_max + 1e-6)); ++psi) {
    const double x = bar.left() + bar.width() * psi / psi_max;
    p.drawLine(QPointF(x, bar.top() - 2), QPointF(x, bar.bottom() + 2));
    const QString top = psi == 0 ? QString("0 psi") : QString::number(psi);
    const QString bottom = QString::number(psi * kKpaPerPsi, 'f', psi == 0 ? 0 : 1) +
                           (psi == 0 ? QString(" kPa") : QString());
    const auto place = [&](const QString& text) {
      const int tw = fm.horizontalAdvance(text);
      return std::clamp(x - tw / 2.0, 0.0, width() - tw - 1.0);
    };
    p.drawText(QPointF(place(top), bar.top() - 4), top);
    p.drawText(QPointF(place(bottom), bar.bottom() + 3 + fm.ascent()), bottom);
  }
}

void PadView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  const Layout l = layoutFor(width(), height());
  for (int pad = 0; pad < 2; ++pad) paintPad(p, pad, imageRect(pad), l.label_y);
  paintScale(p, scaleRect());
  p.setPen(palette().windowText().color());
  p.drawText(QRect(kGap, 0, width() - 2 * kGap, static_cast<int>(l.caption_h)),
             Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, caption_);
}

}  // namespace palpate::widgets

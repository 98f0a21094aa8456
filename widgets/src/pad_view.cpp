#include "palpate/widgets/pad_view.h"

#include <algorithm>
#include <cmath>

#include <QPainter>
#include <QPen>

#include "palpate/core/error.h"
#include "palpate/widgets/palette.h"

namespace palpate::widgets {

PadView::PadView(QWidget* parent) : QWidget(parent) {
  setObjectName("padView");
  setMinimumSize(240, 110);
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

void PadView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  const int gap = 12;
  // The caption wrapped to the width, at most half the height.
  const QRect wrap(0, 0, std::max(1, width() - 2 * gap), height());
  const int text_h = fontMetrics().boundingRect(wrap, Qt::TextWordWrap, caption_).height();
  const int caption_h = std::min(height() / 2, text_h + 4);
  const int rows = geometry_.rows, cols = geometry_.cols;
  const double cell =
      std::max(1.0, std::min((width() - 3.0 * gap) / (2.0 * cols),
                             (height() - caption_h - 2.0 * gap - fontMetrics().height()) / rows));
  for (int pad = 0; pad < 2; ++pad) {
    const double x0 = gap + pad * (cols * cell + gap);
    const double y0 = caption_h + fontMetrics().height() + 2;
    p.setPen(palette().windowText().color());
    double peak = 0;  // over the taxels with a reading
    for (Eigen::Index i = 0; i < pads_[pad].size(); ++i) {
      if (std::isfinite(pads_[pad](i))) peak = std::max(peak, pads_[pad](i));
    }
    const int touched = static_cast<int>(contacts_[pad].count());
    QString label = QString("Finger %1: peak %2 kPa").arg(pad).arg(peak, 0, 'f', 1);
    if (touched > 0) label += QString(", %1 contact").arg(touched);
    p.drawText(QPointF(x0, y0 - 4),
               fontMetrics().elidedText(label, Qt::ElideRight, static_cast<int>(cols * cell)));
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
        p.drawRect(QRectF(x0 + c * cell, y0 + r * cell, cell - 0.5, cell - 0.5));
      }
    }
    // Contact taxels: a white square outline inside the cell, legible on every heat colour.
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(255, 255, 255), std::max(1.0, cell / 8)));
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (!contacts_[pad](r, c)) continue;
        const double inset = cell / 4;
        p.drawRect(QRectF(x0 + c * cell + inset, y0 + r * cell + inset, cell - 2 * inset - 0.5,
                          cell - 2 * inset - 0.5));
      }
    }
  }
  p.setPen(palette().windowText().color());
  p.drawText(QRect(gap, 0, width() - 2 * gap, caption_h),
             Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, caption_);
}

}  // namespace palpate::widgets

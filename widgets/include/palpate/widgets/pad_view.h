#pragma once

#include <array>

#include <Eigen/Core>
#include <QRectF>
#include <QWidget>

#include "palpate/core/tactile_data.h"

class QPainter;

namespace palpate::widgets {

// The pressure images of both tactile pads (core's PadGeometry: 10 x 18 taxels each) as heat maps
// side by side, updated after every probe or for a probe chosen in the operator's list. Colour
// scale: the sensor's fixed range, 0-5 psi = 0-34.47 kPa (PadGeometry::max_pressure_kpa, the
// limits the entropy quantizes with, eq. 5-6), drawn under the images with ticks in psi above
// and kPa below. A taxel without a reading (NaN) is grey; a probe's contact taxels are outlined.
// At its minimum size each image is at least 110 x 60 px.
class PadView : public QWidget {
  Q_OBJECT
 public:
  explicit PadView(QWidget* parent = nullptr);

  const PadGeometry& geometry() const { return geometry_; }
  // Throws palpate::Error unless both images are rows x cols of the pad and finite.
  void setPressure(const Eigen::MatrixXd& pad0_kpa, const Eigen::MatrixXd& pad1_kpa,
                   const QString& caption = {});
  // A stored probe: both images (NaN taxels allowed) and its contact taxels marked. Throws
  // palpate::Error unless both images are rows x cols of the pad.
  void setProbe(const ProbeObservation& probe, const QString& caption = {});
  // No images, the caption only (e.g. "No probes executed yet for this trial").
  void clear(const QString& caption = "No probe yet");
  const Eigen::MatrixXd& pressure(int pad) const { return pads_.at(pad); }
  QString caption() const { return caption_; }
  // Per pad, which taxels are marked as in contact (rows x cols, true = contact).
  const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>& contacts(int pad) const {
    return contacts_.at(pad);
  }
  // The taxel (row, col) under a contact point in the pad frame (m); (-1, -1) outside the pad.
  static std::array<int, 2> taxelOf(const Eigen::Vector3d& point, const PadGeometry& geometry);

  QSize sizeHint() const override { return {400, 230}; }
  QSize minimumSizeHint() const override { return {kMinWidth, kMinHeight}; }
  // Where pad `pad`'s image and the colour scale are drawn at the widget's current size.
  QRectF imageRect(int pad) const;
  QRectF scaleRect() const;

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  static constexpr int kMinWidth = 290, kMinHeight = 220;
  struct Layout {
    double caption_h = 0, label_y = 0, image_y = 0, cell = 1, scale_y = 0;
  };
  Layout layoutFor(int width, int height) const;
  void paintPad(QPainter& p, int pad, const QRectF& image, double label_y) const;
  void paintScale(QPainter& p, const QRectF& bar) const;

  PadGeometry geometry_;
  std::array<Eigen::MatrixXd, 2> pads_;
  std::array<Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>, 2> contacts_;
  QString caption_;
};

}  // namespace palpate::widgets

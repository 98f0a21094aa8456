#include "palpate/widgets/layer_panel.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QGroupBox>
#include <QMessageBox>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

#include "palpate/widgets/cloud_view.h"

namespace palpate::widgets {

LayerPanel::LayerPanel(CloudView* view, QWidget* parent) : QWidget(parent), view_(view) {
  setObjectName("layerPanel");
  auto* layout = new QVBoxLayout(this);

  auto* colours = new QGroupBox("Colour points by", this);
  auto* colour_layout = new QVBoxLayout(colours);
  auto* group = new QButtonGroup(this);
  const std::pair<ColorLayer, const char*> layers[] = {
      {ColorLayer::kRgb, "RGB (capture)"},
      {ColorLayer::kRegions, "Smooth regions (Fig. 1)"},
      {ColorLayer::kSupervoxels, "Supervoxels (Fig. 2)"},
      {ColorLayer::kSaliency, "Tactile saliency"},
  };
  for (const auto& [layer, text] : layers) {
    auto* b = new QRadioButton(text, colours);
    group->addButton(b);
    colour_layout->addWidget(b);
    layer_buttons_[layer] = b;
    connect(b, &QRadioButton::toggled, this, [this, layer = layer](bool on) {
      if (on && view_->colorLayer() != layer) view_->setColorLayer(layer);
    });
  }
  layout->addWidget(colours);

  auto* overlays = new QGroupBox("Show", this);
  auto* overlay_layout = new QVBoxLayout(overlays);
  const std::pair<Overlay, const char*> boxes[] = {
      {Overlay::kTactilePoses, "Tactile poses (Fig. 3)"},
      {Overlay::kPool, "Grasp pool"},
      {Overlay::kSubjectPicks, "Subject's picks (green)"},
      {Overlay::kAlgorithmPicks, "Algorithm's picks (blue)"},
      {Overlay::kColorBar, "Colour bar"},
  };
  for (const auto& [overlay, text] : boxes) {
    auto* c = new QCheckBox(text, overlays);
    overlay_layout->addWidget(c);
    overlay_boxes_[overlay] = c;
    connect(c, &QCheckBox::toggled, this,
            [this, overlay = overlay](bool on) { view_->setOverlayVisible(overlay, on); });
  }
  layout->addWidget(overlays);

  auto* views = new QGroupBox("View", this);
  auto* grid = new QGridLayout(views);
  auto* reset = new QPushButton("Reset", views);
  connect(reset, &QPushButton::clicked, view_, &CloudView::resetView);
  grid->addWidget(reset, 0, 0);
  int i = 1;
  for (StandardView v : {StandardView::kFront, StandardView::kBack, StandardView::kLeft,
                         StandardView::kRight, StandardView::kTop, StandardView::kBottom,
                         StandardView::kIsometric, StandardView::kCapture}) {
    QString name = toString(v);
    name[0] = name[0].toUpper();
    auto* b = new QPushButton(name, views);
    connect(b, &QPushButton::clicked, view_, [this, v] { view_->setStandardView(v); });
    grid->addWidget(b, i / 2, i % 2);
    ++i;
  }
  screenshot_ = new QPushButton("Save 3D view as PNG…", views);
  screenshot_->setObjectName("saveScreenshot");
  connect(screenshot_, &QPushButton::clicked, this, [this] {
    const QString path =
        QFileDialog::getSaveFileName(this, "Save the 3D view", "view.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    const QImage frame = view_->grabFrame();
    if (frame.isNull() || !frame.save(path, "PNG")) {
      QMessageBox::warning(this, "Screenshot",
                           view_->glAvailable() ? QString("Cannot write '%1'.").arg(path)
                                                : QString("The 3D view is unavailable: ") +
                                                      view_->unavailableReason());
    }
  });
  grid->addWidget(screenshot_, (i + 1) / 2, 0, 1, 2);
  layout->addWidget(views);
  layout->addStretch(1);
  refresh();
}

void LayerPanel::refresh() {
  const bool gl = view_->glAvailable();
  for (auto& [layer, b] : layer_buttons_) {
    b->setEnabled(gl && view_->hasLayer(layer));
    const QSignalBlocker block(b);
    b->setChecked(view_->colorLayer() == layer);
  }
  screenshot_->setEnabled(gl);
  for (auto& [overlay, c] : overlay_boxes_) {
    c->setEnabled(gl);
    const QSignalBlocker block(c);
    c->setChecked(gl && view_->overlayVisible(overlay));
  }
}

}  // namespace palpate::widgets

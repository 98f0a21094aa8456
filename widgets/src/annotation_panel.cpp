// The annotating subject's task panel (annotation_panel.h; docs/subject_view.md "Painting").

#include "palpate/widgets/annotation_panel.h"

#include <cmath>
#include <string>

#include <QButtonGroup>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QShortcut>
#include <QSlider>
#include <QStackedWidget>
#include <QVBoxLayout>

#include "palpate/study/annotation_task.h"
#include "palpate/widgets/annotation_tool.h"

namespace palpate::widgets {

namespace {
constexpr int kPanelWidth = 300;  // as the grasp task's panel: the view beside it keeps its width
constexpr double kRadiusStep = 1.25;  // [ and ] scale the brush by this
}  // namespace

AnnotationPanel::AnnotationPanel(AnnotationTool* tool, QWidget* parent)
    : QWidget(parent), tool_(tool) {
  setObjectName("annotationPanel");
  setFixedWidth(kPanelWidth);
  auto* layout = new QVBoxLayout(this);
  instructions_ = new QLabel(
      QString("<b>%1.</b><br>Drag with the left button to paint the points under the circle; "
              "Erase takes paint off. Right-drag to rotate, wheel to zoom, middle-drag to pan. "
              "[ and ] change the brush; Ctrl+Z undoes a stroke.")
          .arg(study::kAnnotationInstruction),
      this);
  instructions_->setObjectName("annotationInstructions");
  instructions_->setWordWrap(true);
  instructions_->setMinimumHeight(instructions_->heightForWidth(kPanelWidth - 24));
  count_ = new QLabel(this);
  count_->setObjectName("paintedCount");
  QFont big = count_->font();
  big.setPointSizeF(big.pointSizeF() * 1.4);
  big.setBold(true);
  count_->setFont(big);
  count_->setFixedHeight(QFontMetrics(big).lineSpacing() + 4);
  radius_label_ = new QLabel(this);
  radius_label_->setObjectName("brushLabel");
  radius_ = new QSlider(Qt::Horizontal, this);
  radius_->setObjectName("brushRadius");
  radius_->setRange(static_cast<int>(AnnotationTool::kMinRadiusPx),
                    static_cast<int>(AnnotationTool::kMaxRadiusPx));
  radius_->setValue(static_cast<int>(std::lround(tool_->radius())));
  radius_->setToolTip("Brush size on the screen ([ smaller, ] larger)");
  message_ = new QLabel(this);
  message_->setObjectName("annotationMessage");
  message_->setWordWrap(true);
  message_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
  message_->setFixedHeight(message_->fontMetrics().lineSpacing() * 3 + 4);

  layout->addWidget(instructions_);
  layout->addSpacing(8);
  layout->addWidget(count_);
  layout->addWidget(radius_label_);
  layout->addWidget(radius_);
  buildButtons();
  layout->addWidget(actions_);
  layout->addWidget(message_);
  layout->addStretch(1);

  connect(radius_, &QSlider::valueChanged, tool_, [this](int v) { tool_->setRadius(v); });
  connect(tool_, &AnnotationTool::radiusChanged, this, [this](double px) {
    const QSignalBlocker block(radius_);
    radius_->setValue(static_cast<int>(std::lround(px)));
    refresh();
  });
  connect(tool_, &AnnotationTool::paintingChanged, this, &AnnotationPanel::refresh);
  auto* smaller = new QShortcut(QKeySequence(Qt::Key_BracketLeft), this);
  auto* larger = new QShortcut(QKeySequence(Qt::Key_BracketRight), this);
  connect(smaller, &QShortcut::activated, tool_,
          [this] { tool_->setRadius(tool_->radius() / kRadiusStep); });
  connect(larger, &QShortcut::activated, tool_,
          [this] { tool_->setRadius(tool_->radius() * kRadiusStep); });
  refresh();
}

void AnnotationPanel::buildButtons() {
  paint_ = new QPushButton("Paint", this);
  paint_->setObjectName("paintMode");
  erase_ = new QPushButton("Erase", this);
  erase_->setObjectName("eraseMode");
  for (QPushButton* b : {paint_, erase_}) b->setCheckable(true);
  auto* group = new QButtonGroup(this);
  group->setExclusive(true);
  group->addButton(paint_);
  group->addButton(erase_);
  paint_->setChecked(true);
  undo_ = new QPushButton("Undo", this);
  redo_ = new QPushButton("Redo", this);
  // Ctrl+Z undoes; Ctrl+Shift+Z and Ctrl+Y redo, whatever the platform's key scheme (a
  // QKeySequence::Redo button would take only its first binding).
  for (const char* keys : {"Ctrl+Z", "Ctrl+Shift+Z", "Ctrl+Y"}) {
    auto* shortcut = new QShortcut(QKeySequence(keys), this);
    const bool undo = std::string(keys) == "Ctrl+Z";
    connect(shortcut, &QShortcut::activated, tool_, [this, undo] {
      QPushButton* b = undo ? undo_ : redo_;
      if (b->isEnabled()) b->click();
    });
  }
  reset_view_ = new QPushButton("Reset view", this);
  reset_view_->setObjectName("annotationResetView");
  reset_view_->setToolTip("Frame the whole object again");
  confirm_ = new QPushButton("Confirm…", this);
  confirm_->setObjectName("annotationConfirm");

  // Two pages of the same height: painting and the review.
  actions_ = new QStackedWidget(this);
  auto* painting = new QWidget(actions_);
  auto* pl = new QGridLayout(painting);
  pl->setContentsMargins(0, 0, 0, 0);
  pl->addWidget(paint_, 0, 0);
  pl->addWidget(erase_, 0, 1);
  pl->addWidget(undo_, 1, 0);
  pl->addWidget(redo_, 1, 1);
  pl->addWidget(reset_view_, 2, 0, 1, 2);
  pl->addWidget(confirm_, 3, 0, 1, 2);
  auto* review = new QWidget(actions_);
  review->setObjectName("annotationReview");
  auto* rl = new QGridLayout(review);
  rl->setContentsMargins(0, 0, 0, 0);
  review_text_ = new QLabel(review);
  review_text_->setObjectName("annotationReviewText");
  review_text_->setWordWrap(true);
  review_confirm_ = new QPushButton("Confirm", review);
  review_confirm_->setObjectName("annotationReviewConfirm");
  review_back_ = new QPushButton("Back", review);
  review_back_->setObjectName("annotationReviewBack");
  rl->addWidget(review_text_, 0, 0, 3, 2);
  rl->addWidget(review_back_, 3, 0);
  rl->addWidget(review_confirm_, 3, 1);
  actions_->addWidget(painting);
  actions_->addWidget(review);

  connect(paint_, &QPushButton::toggled, tool_, [this](bool on) { tool_->setErase(!on); });
  connect(undo_, &QPushButton::clicked, tool_, [this] { tool_->undo(); });
  connect(redo_, &QPushButton::clicked, tool_, [this] { tool_->redo(); });
  connect(reset_view_, &QPushButton::clicked, this, &AnnotationPanel::resetViewRequested);
  connect(confirm_, &QPushButton::clicked, this, [this] {
    if (tool_->active() && !finished_) setReviewing(true);
  });
  connect(review_back_, &QPushButton::clicked, this, [this] { setReviewing(false); });
  connect(review_confirm_, &QPushButton::clicked, this, [this] {
    setReviewing(false);
    emit confirmed();
  });
}

bool AnnotationPanel::reviewing() const { return actions_->currentIndex() == 1; }
QString AnnotationPanel::countText() const { return count_->text(); }
QString AnnotationPanel::reviewText() const { return review_text_->text(); }
void AnnotationPanel::setNotice(const QString& text) { message_->setText(text); }
QString AnnotationPanel::noticeText() const { return message_->text(); }

void AnnotationPanel::setFinished(bool finished) {
  finished_ = finished;
  if (finished) setReviewing(false);
  refresh();
}

void AnnotationPanel::setReviewing(bool on) {
  if (on) {
    review_text_->setText(
        QString("<b>You painted %1 points.</b> Turn the object and look over the orange paint. "
                "Confirm records it; Back lets you change it.")
            .arg(tool_->painted()));
  }
  tool_->setLocked(on || finished_);  // no painting behind the review
  actions_->setCurrentIndex(on ? 1 : 0);
  refresh();
}

void AnnotationPanel::refresh() {
  const bool running = tool_->active() && !finished_;
  const bool review = reviewing();
  count_->setText(tool_->active() ? QString("Painted %1 points").arg(tool_->painted())
                                  : QString("Nothing to paint"));
  radius_label_->setText(QString("Brush size: %1 px").arg(std::lround(tool_->radius())));
  const bool editing = running && !review && !tool_->locked();
  paint_->setEnabled(editing);
  erase_->setEnabled(editing);
  radius_->setEnabled(editing);
  undo_->setEnabled(editing && tool_->canUndo());
  redo_->setEnabled(editing && tool_->canRedo());
  confirm_->setEnabled(editing);
  review_confirm_->setEnabled(review && running);
  if (paint_->isChecked() == tool_->erase()) {
    const QSignalBlocker block(paint_);
    (tool_->erase() ? erase_ : paint_)->setChecked(true);
  }
}

}  // namespace palpate::widgets

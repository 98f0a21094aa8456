#include "palpate/widgets/subject_panel.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QShortcut>
#include <QSlider>
#include <QUndoStack>
#include <QVBoxLayout>

#include "palpate/widgets/subject_selection.h"

namespace palpate::widgets {

SubjectPanel::SubjectPanel(SubjectSelection* selection, QWidget* parent)
    : QWidget(parent), selection_(selection) {
  setObjectName("subjectPanel");
  auto* layout = new QVBoxLayout(this);
  instructions_ = new QLabel(
      "<b>Choose the grasps you think will feel the most about this object.</b><br>"
      "Each grey mark is a grasp the robot can execute: its two dots are where the tactile "
      "fingers squeeze the object, the short stem shows where the hand comes from. Faded marks "
      "are on the far side.<br><br>"
      "Point at a mark to see the whole gripper, click to pick it (green), click again to unpick. "
      "Where marks crowd, Tab / Shift+Tab steps through those under the cursor and Space picks. "
      "Z or Ctrl+Z undoes. Drag to rotate, right-drag or wheel to zoom, middle-drag to pan.",
      this);
  instructions_->setWordWrap(true);
  count_ = new QLabel(this);
  count_->setObjectName("countLabel");
  QFont big = count_->font();
  big.setPointSizeF(big.pointSizeF() * 1.6);
  big.setBold(true);
  count_->setFont(big);
  message_ = new QLabel(this);
  message_->setObjectName("messageLabel");
  message_->setWordWrap(true);
  undo_ = new QPushButton("Undo", this);
  redo_ = new QPushButton("Redo", this);
  confirm_ = new QPushButton("Confirm", this);
  undo_->setShortcut(QKeySequence::Undo);
  redo_->setShortcut(QKeySequence::Redo);
  confirm_->setDefault(true);
  auto* z = new QShortcut(QKeySequence(Qt::Key_Z), this);
  connect(z, &QShortcut::activated, selection_, [this] { selection_->undo(); });
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacity_->setObjectName("poolOpacity");
  opacity_->setRange(10, 100);
  opacity_->setValue(100);
  opacity_->setToolTip("How strongly the grasp marks are drawn");
  connect(opacity_, &QSlider::valueChanged, this,
          [this](int v) { emit poolOpacityChanged(v / 100.0); });
  auto* row = new QHBoxLayout;
  row->addWidget(undo_);
  row->addWidget(redo_);
  layout->addWidget(instructions_);
  layout->addSpacing(12);
  layout->addWidget(count_);
  layout->addLayout(row);
  layout->addWidget(confirm_);
  layout->addWidget(message_);
  layout->addSpacing(12);
  layout->addWidget(new QLabel("Grasp marks", this));
  layout->addWidget(opacity_);
  layout->addStretch(1);

  connect(undo_, &QPushButton::clicked, selection_, [this] { selection_->undo(); });
  connect(redo_, &QPushButton::clicked, selection_, [this] { selection_->redo(); });
  connect(confirm_, &QPushButton::clicked, selection_, [this] { selection_->confirm(); });
  connect(selection_, &SubjectSelection::countChanged, this, [this] {
    message_->clear();
    refresh();
  });
  connect(selection_, &SubjectSelection::confirmEnabledChanged, this, &SubjectPanel::refresh);
  connect(selection_, &SubjectSelection::refused, message_, &QLabel::setText);
  connect(selection_->undoStack(), &QUndoStack::indexChanged, this, &SubjectPanel::refresh);
  refresh();
}

QString SubjectPanel::countText() const { return count_->text(); }

void SubjectPanel::refresh() {
  const bool running = selection_->target() > 0 && !selection_->confirmed();
  count_->setText(
      selection_->target() > 0
          ? QString("Picked %1 of %2").arg(selection_->pickedCount()).arg(selection_->target())
          : QString("No selection running"));
  if (selection_->confirmed()) message_->setText("Thank you: your choice is recorded.");
  undo_->setEnabled(running && selection_->undoStack()->canUndo());
  redo_->setEnabled(running && selection_->undoStack()->canRedo());
  confirm_->setEnabled(selection_->canConfirm());
}

}  // namespace palpate::widgets

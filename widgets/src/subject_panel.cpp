#include "palpate/widgets/subject_panel.h"

#include <QEvent>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QShortcut>
#include <QSlider>
#include <QStackedWidget>
#include <QUndoStack>
#include <QVBoxLayout>

#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/subject_selection.h"

namespace palpate::widgets {

namespace {
constexpr int kPanelWidth = 300;  // fixed: the 3D view beside it never changes width
constexpr int kListHeight = 150;  // about 5 rows, then it scrolls

// A label whose height is `lines` lines of its font whatever its text.
QLabel* fixedLabel(QWidget* parent, int lines, const char* name) {
  auto* l = new QLabel(parent);
  l->setObjectName(name);
  l->setWordWrap(true);
  l->setAlignment(Qt::AlignLeft | Qt::AlignTop);
  l->setFixedHeight(l->fontMetrics().lineSpacing() * lines + 4);
  return l;
}
}  // namespace

SubjectPanel::SubjectPanel(SubjectSelection* selection, QWidget* parent)
    : QWidget(parent), selection_(selection) {
  setObjectName("subjectPanel");
  setFixedWidth(kPanelWidth);
  auto* layout = new QVBoxLayout(this);
  instructions_ = new QLabel(
      "<b>Choose the grasps you think will feel the most about this object.</b><br>"
      "Each grey mark is a grasp the robot can execute: two dots where the fingers squeeze, a "
      "short stem where the hand comes from. Click a mark to pick it (green), again to unpick; "
      "where marks crowd, Tab / Shift+Tab and Space. Drag to rotate, wheel to zoom, middle-drag "
      "to pan; Z undoes.",
      this);
  instructions_->setWordWrap(true);
  // Its full height always: a squeezed label would hide the end of the instructions.
  instructions_->setMinimumHeight(instructions_->heightForWidth(kPanelWidth - 24));
  count_ = new QLabel(this);
  count_->setObjectName("countLabel");
  QFont big = count_->font();
  big.setPointSizeF(big.pointSizeF() * 1.6);
  big.setBold(true);
  count_->setFont(big);
  count_->setFixedHeight(QFontMetrics(big).lineSpacing() + 4);

  // The picks, in pick order; rows are rebuilt when the picks change.
  list_ = new QWidget;
  list_->setObjectName("pickList");
  auto* list_layout = new QVBoxLayout(list_);
  list_layout->setContentsMargins(2, 2, 2, 2);
  list_layout->setSpacing(1);
  list_empty_ = new QLabel("Your picks appear here.", list_);
  list_empty_->setStyleSheet("color: #666");
  list_layout->addWidget(list_empty_);
  list_layout->addStretch(1);
  list_area_ = new QScrollArea(this);
  list_area_->setWidget(list_);
  list_area_->setWidgetResizable(true);
  list_area_->setFixedHeight(kListHeight);
  list_area_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);

  layout->addWidget(instructions_);
  layout->addSpacing(8);
  layout->addWidget(count_);
  layout->addWidget(list_area_);
  buildButtons(layout);
  message_ = fixedLabel(this, 3, "messageLabel");
  layout->addWidget(message_);
  layout->addWidget(new QLabel("Grasp marks", this));
  layout->addWidget(opacity_);
  layout->addStretch(1);

  connect(selection_, &SubjectSelection::countChanged, this, [this] {
    message_->clear();
    if (reviewing() && !selection_->canConfirm()) setReviewing(false);
    rebuildList();
    refresh();
  });
  connect(selection_, &SubjectSelection::confirmEnabledChanged, this, &SubjectPanel::refresh);
  connect(selection_, &SubjectSelection::refused, message_, &QLabel::setText);
  connect(selection_->undoStack(), &QUndoStack::indexChanged, this, &SubjectPanel::refresh);
  rebuildList();
  refresh();
}

void SubjectPanel::buildButtons(QVBoxLayout* layout) {
  undo_ = new QPushButton("Undo", this);
  redo_ = new QPushButton("Redo", this);
  confirm_ = new QPushButton("Confirm…", this);
  confirm_->setObjectName("confirmButton");
  undo_->setShortcut(QKeySequence::Undo);
  redo_->setShortcut(QKeySequence::Redo);
  auto* z = new QShortcut(QKeySequence(Qt::Key_Z), this);
  connect(z, &QShortcut::activated, selection_, [this] {
    if (!reviewing()) selection_->undo();
  });
  reset_view_ = new QPushButton("Reset view", this);
  reset_view_->setObjectName("resetView");
  reset_view_->setToolTip("Frame the whole object again");
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacity_->setObjectName("poolOpacity");
  opacity_->setRange(10, 100);
  opacity_->setValue(100);
  opacity_->setToolTip("How strongly the grasp marks are drawn");
  connect(opacity_, &QSlider::valueChanged, this,
          [this](int v) { emit poolOpacityChanged(v / 100.0); });

  // Two pages of the same height: picking (Undo, Redo, Confirm…) and the review.
  actions_ = new QStackedWidget(this);
  auto* picking = new QWidget(actions_);
  auto* pl = new QGridLayout(picking);
  pl->setContentsMargins(0, 0, 0, 0);
  pl->addWidget(undo_, 0, 0);
  pl->addWidget(redo_, 0, 1);
  pl->addWidget(reset_view_, 1, 0, 1, 2);
  pl->addWidget(confirm_, 2, 0, 1, 2);
  auto* review = new QWidget(actions_);
  review->setObjectName("review");
  auto* rl = new QGridLayout(review);
  rl->setContentsMargins(0, 0, 0, 0);
  review_text_ = new QLabel(review);
  review_text_->setObjectName("reviewText");
  review_text_->setWordWrap(true);
  review_confirm_ = new QPushButton("Confirm", review);
  review_confirm_->setObjectName("reviewConfirm");
  review_back_ = new QPushButton("Back", review);
  review_back_->setObjectName("reviewBack");
  rl->addWidget(review_text_, 0, 0, 2, 2);
  rl->addWidget(review_back_, 2, 0);
  rl->addWidget(review_confirm_, 2, 1);
  actions_->addWidget(picking);
  actions_->addWidget(review);
  layout->addWidget(actions_);

  connect(undo_, &QPushButton::clicked, selection_, [this] { selection_->undo(); });
  connect(redo_, &QPushButton::clicked, selection_, [this] { selection_->redo(); });
  connect(reset_view_, &QPushButton::clicked, this, &SubjectPanel::resetViewRequested);
  connect(confirm_, &QPushButton::clicked, this, [this] {
    if (selection_->canConfirm()) setReviewing(true);
  });
  connect(review_back_, &QPushButton::clicked, this, [this] { setReviewing(false); });
  connect(review_confirm_, &QPushButton::clicked, this, [this] {
    setReviewing(false);
    selection_->confirm();
  });
}

QString SubjectPanel::countText() const { return count_->text(); }
QString SubjectPanel::reviewText() const { return review_text_->text(); }
bool SubjectPanel::reviewing() const { return actions_->currentIndex() == 1; }
void SubjectPanel::setNotice(const QString& text) { message_->setText(text); }
QString SubjectPanel::noticeText() const { return message_->text(); }

void SubjectPanel::setReviewing(bool on) {
  if (on) {
    review_text_->setText(QString("<b>You chose %1 grasps.</b> Look over them in the list and the "
                                  "view. Confirm records them; Back lets you change them.")
                              .arg(selection_->pickedCount()));
  }
  actions_->setCurrentIndex(on ? 1 : 0);
  refresh();
}

QPushButton* SubjectPanel::removeButton(int grasp_id) const {
  QWidget* row = pickRow(grasp_id);
  return row ? row->findChild<QPushButton*>("removePick") : nullptr;
}

QWidget* SubjectPanel::pickRow(int grasp_id) const {
  for (std::size_t i = 0; i < listed_.size(); ++i) {
    if (listed_[i] == grasp_id) return rows_[i];
  }
  return nullptr;
}

void SubjectPanel::rebuildList() {
  if (hovered_ >= 0) {  // the row under the pointer goes away with the rest
    hovered_ = -1;
    emit graspHovered(-1);
  }
  for (QWidget* row : rows_) {
    row->hide();
    row->deleteLater();
  }
  rows_.clear();
  listed_ = selection_->target() > 0 ? selection_->model()->subjectPickIds() : std::vector<int>{};
  auto* layout = static_cast<QVBoxLayout*>(list_->layout());
  const bool locked = selection_->confirmed();
  for (std::size_t i = 0; i < listed_.size(); ++i) {
    auto* row = new QWidget(list_);
    row->setObjectName("pickRow");
    row->setAttribute(Qt::WA_Hover);
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(4, 1, 4, 1);
    h->addWidget(new QLabel(QString("Pick %1").arg(i + 1), row), 1);
    auto* remove = new QPushButton("Remove", row);
    remove->setObjectName("removePick");
    remove->setEnabled(!locked);
    remove->setToolTip("Unpick this grasp (Undo brings it back)");
    const int id = listed_[i];
    connect(remove, &QPushButton::clicked, this, [this, id] {
      const int r = selection_->model()->rowOfId(id);
      if (r >= 0 && selection_->model()->subjectPicked(r)) selection_->toggle(r);
    });
    h->addWidget(remove);
    row->installEventFilter(this);
    layout->insertWidget(static_cast<int>(i), row);
    rows_.push_back(row);
  }
  list_empty_->setVisible(listed_.empty());
}

bool SubjectPanel::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() == QEvent::Enter || event->type() == QEvent::Leave) {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (rows_[i] != watched) continue;
      const int id = event->type() == QEvent::Enter ? listed_[i] : -1;
      rows_[i]->setStyleSheet(id >= 0 ? "#pickRow { background: #fff3b0; }" : "");
      if (id != hovered_) {
        hovered_ = id;
        emit graspHovered(id);
      }
    }
  }
  return QWidget::eventFilter(watched, event);
}

void SubjectPanel::refresh() {
  const bool running = selection_->target() > 0 && !selection_->confirmed();
  const bool review = reviewing();
  count_->setText(
      selection_->target() > 0
          ? QString("Picked %1 of %2").arg(selection_->pickedCount()).arg(selection_->target())
          : QString("No selection running"));
  if (selection_->confirmed()) message_->setText("Thank you: your choice is recorded.");
  undo_->setEnabled(running && !review && selection_->undoStack()->canUndo());
  redo_->setEnabled(running && !review && selection_->undoStack()->canRedo());
  confirm_->setEnabled(selection_->canConfirm());
  review_confirm_->setEnabled(review && selection_->canConfirm());
  for (QWidget* row : rows_) {
    if (auto* b = row->findChild<QPushButton*>("removePick")) b->setEnabled(running && !review);
  }
}

}  // namespace palpate::widgets

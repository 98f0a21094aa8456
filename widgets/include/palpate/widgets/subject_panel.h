#pragma once

#include <vector>

#include <QWidget>

class QFrame;
class QLabel;
class QPushButton;
class QScrollArea;
class QSlider;
class QStackedWidget;
class QVBoxLayout;

namespace palpate::widgets {

class SubjectSelection;

// What the participant sees beside the 3D view (paper IV; docs/subject_view.md "The task
// panel"): instructions, "Picked k of n_a", the list of their picks (pick number and a Remove
// button; pointing at a row highlights that grasp in the view), Undo / Redo (Ctrl+Z or Z undoes),
// Reset view, and Confirm, enabled only with exactly n_a picks, which opens a review ("You chose
// 20 grasps": Confirm / Back) before anything is committed. No parameter and no algorithm pick is
// shown here. The buttons call SubjectSelection; the panel holds no logic. Its width and the
// heights of its text areas are fixed, so a change of text never resizes the 3D view beside it.
class SubjectPanel : public QWidget {
  Q_OBJECT
 public:
  explicit SubjectPanel(SubjectSelection* selection, QWidget* parent = nullptr);

  QPushButton* undoButton() const { return undo_; }
  QPushButton* redoButton() const { return redo_; }
  // Opens the review (enabled only with exactly n_a picks); the review's buttons commit or go
  // back.
  QPushButton* confirmButton() const { return confirm_; }
  QPushButton* reviewConfirmButton() const { return review_confirm_; }
  QPushButton* reviewBackButton() const { return review_back_; }
  QPushButton* resetViewButton() const { return reset_view_; }
  QSlider* opacitySlider() const { return opacity_; }
  QString countText() const;
  QString reviewText() const;
  bool reviewing() const;
  // The pick list's rows, in pick order: the grasp id of each and its Remove button.
  std::vector<int> listedGrasps() const { return listed_; }
  QPushButton* removeButton(int grasp_id) const;
  QWidget* pickRow(int grasp_id) const;
  // A line for the subject under the buttons (fixed height; "" clears it).
  void setNotice(const QString& text);
  QString noticeText() const;

 signals:
  // The pool opacity slider moved: opacity in [0, 1] for CloudView::setPoolOpacity.
  void poolOpacityChanged(double opacity);
  // The pointer entered a row of the pick list (the grasp's id) or left it (-1): the owner
  // highlights that grasp in the view.
  void graspHovered(int grasp_id);
  void resetViewRequested();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void buildButtons(QVBoxLayout* layout);
  void refresh();
  void rebuildList();
  void setReviewing(bool on);

  SubjectSelection* selection_;
  QLabel* instructions_;
  QLabel* count_;
  QLabel* message_;
  QScrollArea* list_area_;
  QWidget* list_;
  QLabel* list_empty_;
  std::vector<int> listed_;
  std::vector<QWidget*> rows_;
  QStackedWidget* actions_;
  QPushButton* undo_;
  QPushButton* redo_;
  QPushButton* confirm_;
  QLabel* review_text_;
  QPushButton* review_confirm_;
  QPushButton* review_back_;
  QPushButton* reset_view_;
  QSlider* opacity_;
  int hovered_ = -1;
};

}  // namespace palpate::widgets

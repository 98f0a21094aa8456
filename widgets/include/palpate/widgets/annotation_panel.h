#pragma once

#include <QWidget>

class QLabel;
class QPushButton;
class QSlider;
class QStackedWidget;

namespace palpate::widgets {

class AnnotationTool;

// What the annotating subject sees beside the 3D view (docs/subject_view.md "Painting"): the
// instruction, how many points are painted, the brush size (slider; [ and ] step it), Paint /
// Erase, Undo / Redo (Ctrl+Z; Ctrl+Shift+Z or Ctrl+Y), Reset view, and Confirm, which opens a
// review
// ("You painted 812 points": Confirm / Back) before confirmed() is emitted. Nothing of the
// algorithm. The buttons call the AnnotationTool; the panel holds no logic. Its width and text
// heights are fixed, so the 3D view beside it keeps its size.
class AnnotationPanel : public QWidget {
  Q_OBJECT
 public:
  explicit AnnotationPanel(AnnotationTool* tool, QWidget* parent = nullptr);

  QSlider* radiusSlider() const { return radius_; }
  QPushButton* paintButton() const { return paint_; }
  QPushButton* eraseButton() const { return erase_; }
  QPushButton* undoButton() const { return undo_; }
  QPushButton* redoButton() const { return redo_; }
  QPushButton* resetViewButton() const { return reset_view_; }
  QPushButton* confirmButton() const { return confirm_; }
  QPushButton* reviewConfirmButton() const { return review_confirm_; }
  QPushButton* reviewBackButton() const { return review_back_; }
  bool reviewing() const;
  QString countText() const;
  QString reviewText() const;
  // A line for the subject under the buttons (fixed height; "" clears it).
  void setNotice(const QString& text);
  QString noticeText() const;
  // After Confirm is recorded (or in a finished trial): nothing can be changed.
  void setFinished(bool finished);
  bool finished() const { return finished_; }

 signals:
  void resetViewRequested();
  // The subject confirmed in the review: the owner records the labels (tool->labels()).
  void confirmed();

 private:
  void buildButtons();
  void refresh();
  void setReviewing(bool on);

  AnnotationTool* tool_;
  QLabel* instructions_;
  QLabel* count_;
  QLabel* radius_label_;
  QSlider* radius_;
  QPushButton* paint_;
  QPushButton* erase_;
  QStackedWidget* actions_;
  QPushButton* undo_;
  QPushButton* redo_;
  QPushButton* reset_view_;
  QPushButton* confirm_;
  QLabel* review_text_;
  QPushButton* review_confirm_;
  QPushButton* review_back_;
  QLabel* message_;
  bool finished_ = false;
};

}  // namespace palpate::widgets

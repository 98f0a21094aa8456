#pragma once

#include <QWidget>

class QLabel;
class QPushButton;
class QSlider;

namespace palpate::widgets {

class SubjectSelection;

// What the participant sees beside the 3D view (paper IV): instructions, "picked k of n_a",
// Undo / Redo / Confirm (Ctrl+Z or Z undoes) and the pool's opacity. Confirm is enabled only with
// exactly n_a picks. No parameter and no algorithm pick is shown here. The buttons call
// SubjectSelection; the panel holds no logic.
class SubjectPanel : public QWidget {
  Q_OBJECT
 public:
  explicit SubjectPanel(SubjectSelection* selection, QWidget* parent = nullptr);

  QPushButton* undoButton() const { return undo_; }
  QPushButton* redoButton() const { return redo_; }
  QPushButton* confirmButton() const { return confirm_; }
  QSlider* opacitySlider() const { return opacity_; }
  QString countText() const;

 signals:
  // The pool opacity slider moved: opacity in [0, 1] for CloudView::setPoolOpacity.
  void poolOpacityChanged(double opacity);

 private:
  void refresh();

  SubjectSelection* selection_;
  QLabel* instructions_;
  QLabel* count_;
  QLabel* message_;
  QPushButton* undo_;
  QPushButton* redo_;
  QPushButton* confirm_;
  QSlider* opacity_;
};

}  // namespace palpate::widgets

#pragma once

#include <vector>

#include <QObject>
#include <QString>

#include "palpate/study/session_store.h"
#include "palpate/widgets/camera_pose.h"

class QUndoStack;

namespace palpate::widgets {

class GraspListModel;

// One thing the subject did, in the order it happened; the session store commits each one as it
// arrives (study::OperatorWorkflow::apply). The kinds are the study's (session_store.h).
using study::SubjectEventKind;

struct SubjectEvent {
  SubjectEventKind kind = SubjectEventKind::kSelect;
  int grasp_id = -1;       // select / deselect / undo / redo: the grasp whose state changed
  bool picked = false;     // that grasp's pick state after the event
  CameraPose camera;       // view change: the new camera; otherwise the camera of the last change
  std::vector<int> picks;  // grasp ids picked after the event, in pick order
};

// The subject's task (paper IV): pick exactly n_a grasps of the pool, blind to the algorithm.
// Every pick and unpick is a QUndoCommand on the GraspListModel; undo and redo are events too.
// Picks beyond n_a are refused (the subject unpicks one first); after confirm nothing changes.
class SubjectSelection : public QObject {
  Q_OBJECT
 public:
  explicit SubjectSelection(GraspListModel* model, QObject* parent = nullptr);
  ~SubjectSelection() override;

  // Starts a trial's selection: clears the subject's picks and the undo history.
  // Throws palpate::Error when n_a < 1 or exceeds the pool.
  void begin(int n_a);

  int target() const { return target_; }
  int pickedCount() const;
  bool confirmed() const { return confirmed_; }
  bool canConfirm() const;
  GraspListModel* model() const { return model_; }
  QUndoStack* undoStack() const { return stack_; }

  // Pick an unpicked row or unpick a picked one. Returns false, with refused(reason), when the
  // selection is confirmed, not begun, full (n_a picks) or the row is invalid.
  bool toggle(int row);
  bool undo();
  bool redo();
  // Emits kConfirm and locks the selection; false (with refused) unless exactly n_a are picked.
  bool confirm();
  // The view's camera changed (after an interaction); recorded until the selection is confirmed.
  void recordViewChange(const CameraPose& camera);

  // Used by the pick command: applies a state and reports it as `kind`.
  void apply(int row, bool picked, SubjectEventKind kind);

 signals:
  void event(const palpate::widgets::SubjectEvent& event);
  void countChanged(int picked, int target);
  void confirmEnabledChanged(bool enabled);
  void refused(const QString& reason);

 private:
  void publish(SubjectEvent e);
  void updateState();

  GraspListModel* model_;
  QUndoStack* stack_;
  int target_ = 0;
  bool begun_ = false;
  bool confirmed_ = false;
  bool can_confirm_ = false;
  CameraPose camera_;
};

}  // namespace palpate::widgets

Q_DECLARE_METATYPE(palpate::widgets::SubjectEvent)

#include "palpate/widgets/subject_selection.h"

#include <QUndoCommand>
#include <QUndoStack>

#include "palpate/core/error.h"
#include "palpate/widgets/grasp_list_model.h"

namespace palpate::widgets {

namespace {

// Pick or unpick one row. The first redo() is the action itself (select / deselect); later
// redo()s and undo()s are reported as such, so the store sees exactly what the subject did.
class PickCommand : public QUndoCommand {
 public:
  PickCommand(SubjectSelection* selection, int row, bool pick)
      : selection_(selection), row_(row), pick_(pick) {
    const int id = selection->model()->grasps()[static_cast<std::size_t>(row)].id;
    setText(QString(pick ? "pick grasp %1" : "unpick grasp %1").arg(id));
  }
  void redo() override {
    const SubjectEventKind kind =
        first_ ? (pick_ ? SubjectEventKind::kSelect : SubjectEventKind::kDeselect)
               : SubjectEventKind::kRedo;
    first_ = false;
    selection_->apply(row_, pick_, kind);
  }
  void undo() override { selection_->apply(row_, !pick_, SubjectEventKind::kUndo); }

 private:
  SubjectSelection* selection_;
  int row_;
  bool pick_;
  bool first_ = true;
};

}  // namespace

SubjectSelection::SubjectSelection(GraspListModel* model, QObject* parent)
    : QObject(parent), model_(model), stack_(new QUndoStack(this)) {
  PALPATE_CHECK(model_ != nullptr, "SubjectSelection needs a model");
  qRegisterMetaType<SubjectEvent>();
  connect(model_, &GraspListModel::graspsReset, this, [this] {
    begun_ = false;
    stack_->clear();
    updateState();
  });
}

SubjectSelection::~SubjectSelection() = default;

void SubjectSelection::begin(int n_a) {
  if (n_a < 1 || n_a > model_->rowCount()) {
    throw Error("subject selection: n_a = " + std::to_string(n_a) + " for a pool of " +
                std::to_string(model_->rowCount()) +
                " grasps; n_a is the algorithm set's size, between 1 and the pool size");
  }
  stack_->clear();
  model_->clearSubjectPicks();
  target_ = n_a;
  begun_ = true;
  confirmed_ = false;
  updateState();
}

int SubjectSelection::pickedCount() const {
  return static_cast<int>(model_->subjectPickRows().size());
}

bool SubjectSelection::canConfirm() const {
  return begun_ && !confirmed_ && pickedCount() == target_;
}

bool SubjectSelection::toggle(int row) {
  if (!begun_) {
    emit refused("No selection is running.");
    return false;
  }
  if (confirmed_) {
    emit refused("The selection is confirmed; it can no longer change.");
    return false;
  }
  if (row < 0 || row >= model_->rowCount()) {
    emit refused("No grasp there.");
    return false;
  }
  const bool pick = !model_->subjectPicked(row);
  if (pick && pickedCount() >= target_) {
    emit refused(QString("You have picked %1 of %1. Unpick one to choose another.").arg(target_));
    return false;
  }
  stack_->push(new PickCommand(this, row, pick));  // push() calls redo()
  return true;
}

bool SubjectSelection::undo() {
  if (confirmed_ || !stack_->canUndo()) return false;
  stack_->undo();
  return true;
}

bool SubjectSelection::redo() {
  if (confirmed_ || !stack_->canRedo()) return false;
  stack_->redo();
  return true;
}

bool SubjectSelection::confirm() {
  if (!canConfirm()) {
    emit refused(QString("Pick exactly %1 grasps before confirming (%2 picked).")
                     .arg(target_)
                     .arg(pickedCount()));
    return false;
  }
  confirmed_ = true;
  SubjectEvent e;
  e.kind = SubjectEventKind::kConfirm;
  publish(std::move(e));
  updateState();
  return true;
}

void SubjectSelection::recordViewChange(const CameraPose& camera) {
  camera_ = camera;
  if (!begun_ || confirmed_) return;
  SubjectEvent e;
  e.kind = SubjectEventKind::kViewChange;
  publish(std::move(e));
}

void SubjectSelection::apply(int row, bool picked, SubjectEventKind kind) {
  model_->setSubjectPicked(row, picked);
  SubjectEvent e;
  e.kind = kind;
  e.grasp_id = model_->grasps()[static_cast<std::size_t>(row)].id;
  e.picked = picked;
  publish(std::move(e));
  updateState();
}

void SubjectSelection::publish(SubjectEvent e) {
  e.camera = camera_;
  e.picks = model_->subjectPickIds();
  emit event(e);
}

void SubjectSelection::updateState() {
  emit countChanged(pickedCount(), target_);
  const bool can = canConfirm();
  if (can != can_confirm_) {
    can_confirm_ = can;
    emit confirmEnabledChanged(can);
  }
}

}  // namespace palpate::widgets

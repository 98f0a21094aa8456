#pragma once

#include <cstdint>

#include <QWidget>

#include "palpate/study/session_store.h"

class QLabel;
class QProgressBar;
class QPushButton;

namespace palpate::widgets {

class PadView;
class ProbeInspector;
class StudyController;
class StudyNavigator;

// The operator's side of a study (paper IV): the navigator (objects x trials with status), the
// pipeline with a progress bar and cancel, handing the view to the subject and taking it back,
// the execution of the conditions with progress and abort, and the trial's probes (ProbeInspector:
// its executed grasps by condition, each one's pad images, entropy and matched pair; the newest
// live while the conditions execute). Buttons call the StudyController; no study logic lives here.
class OperatorPanel : public QWidget {
  Q_OBJECT
 public:
  explicit OperatorPanel(StudyController* controller, QWidget* parent = nullptr);

  // Re-reads the trials and the state of the selected one (after any change to the store).
  void refresh();
  std::int64_t currentTrial() const { return trial_; }
  void selectTrial(std::int64_t trial_id);
  // The subject confirmed (or the view was handed back): enables what comes next.
  void setSubjectActive(bool active);

  StudyNavigator* navigator() const { return navigator_; }
  QPushButton* runButton() const { return run_; }
  QPushButton* cancelButton() const { return cancel_; }
  QPushButton* handButton() const { return hand_; }
  QPushButton* practiceButton() const { return practice_; }
  QPushButton* executeButton() const { return execute_; }
  QPushButton* abortButton() const { return abort_; }
  QProgressBar* progressBar() const { return progress_; }
  PadView* padView() const;
  ProbeInspector* probeInspector() const { return probes_; }
  QString statusText() const;

 signals:
  void trialChosen(qint64 trial_id);
  void handToSubject(qint64 trial_id);
  // A practice trial for the subject (paper IV's participants rehearse first): nothing recorded.
  void practiceRequested();
  void resultsChanged();

 private:
  void updateButtons();
  void showError(const QString& text);
  // Reads the selected trial's probes into the inspector (only while idle: a running job owns
  // the store).
  void loadProbes();

  StudyController* controller_;
  StudyNavigator* navigator_;
  QLabel* trial_label_;
  QLabel* status_;
  QProgressBar* progress_;
  QPushButton* run_;
  QPushButton* cancel_;
  QPushButton* hand_;
  QPushButton* practice_;
  QPushButton* execute_;
  QPushButton* abort_;
  ProbeInspector* probes_;
  std::int64_t trial_ = 0;
  study::TrialRow row_;  // the selected trial as last read while idle
  bool have_row_ = false;
  bool subject_active_ = false;
};

}  // namespace palpate::widgets

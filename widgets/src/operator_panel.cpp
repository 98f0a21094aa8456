#include "palpate/widgets/operator_panel.h"

#include <algorithm>

#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

#include "palpate/core/error.h"
#include "palpate/study/operator_workflow.h"
#include "palpate/widgets/pad_view.h"
#include "palpate/widgets/probe_inspector.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/study_navigator.h"

namespace palpate::widgets {

OperatorPanel::OperatorPanel(StudyController* controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
  setObjectName("operatorPanel");
  auto* layout = new QVBoxLayout(this);
  navigator_ = new StudyNavigator(this);
  layout->addWidget(navigator_, 1);

  trial_label_ = new QLabel("No trial selected", this);
  trial_label_->setObjectName("trialLabel");
  layout->addWidget(trial_label_);
  auto* steps = new QGroupBox("Trial", this);
  auto* grid = new QGridLayout(steps);
  run_ = new QPushButton("Run pipeline", steps);
  run_->setObjectName("runPipeline");
  run_->setToolTip("Capture, segment, grasp pool and the algorithm's selection (worker thread)");
  cancel_ = new QPushButton("Cancel", steps);
  cancel_->setObjectName("cancelPipeline");
  hand_ = new QPushButton("Hand to the subject", steps);
  hand_->setObjectName("handToSubject");
  hand_->setToolTip("Subject mode: object and pool only; take it back with Ctrl+Shift+O");
  execute_ = new QPushButton("Execute conditions", steps);
  execute_->setObjectName("executeConditions");
  execute_->setToolTip("Probe the human's and every condition's grasps on the robot, then metrics");
  abort_ = new QPushButton("Abort", steps);
  abort_->setObjectName("abortExecution");
  grid->addWidget(run_, 0, 0);
  grid->addWidget(cancel_, 0, 1);
  practice_ = new QPushButton("Practice trial", steps);
  practice_->setObjectName("practiceTrial");
  practice_->setToolTip("Let the subject rehearse on demo outlines; nothing is recorded");
  grid->addWidget(hand_, 1, 0);
  grid->addWidget(practice_, 1, 1);
  grid->addWidget(execute_, 2, 0);
  grid->addWidget(abort_, 2, 1);
  progress_ = new QProgressBar(steps);
  progress_->setObjectName("progress");
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setTextVisible(false);
  grid->addWidget(progress_, 3, 0, 1, 2);
  status_ = new QLabel(steps);
  status_->setObjectName("operatorStatus");
  status_->setWordWrap(true);
  grid->addWidget(status_, 4, 0, 1, 2);
  layout->addWidget(steps);

  auto* pads_box = new QGroupBox("Tactile pads: the trial's probes", this);
  pads_box->setObjectName("padsBox");
  auto* pads_layout = new QVBoxLayout(pads_box);
  probes_ = new ProbeInspector(pads_box);
  pads_layout->addWidget(probes_);
  layout->addWidget(pads_box, 2);

  connect(navigator_, &StudyNavigator::trialSelected, this, [this](qint64 id) {
    trial_ = id;
    updateButtons();
    loadProbes();
    emit trialChosen(id);
  });
  connect(run_, &QPushButton::clicked, this, [this] {
    try {
      progress_->setValue(0);
      controller_->runPipeline(trial_);
      status_->setText("Running the pipeline…");
    } catch (const Error& e) {
      showError(e.what());
    }
    updateButtons();
  });
  connect(execute_, &QPushButton::clicked, this, [this] {
    try {
      progress_->setValue(0);
      loadProbes();  // the sets and what a resumed execution has probed already
      controller_->execute(trial_);
      status_->setText("Executing the conditions…");
    } catch (const Error& e) {
      showError(e.what());
    }
    updateButtons();
  });
  for (QPushButton* b : {cancel_, abort_}) {
    connect(b, &QPushButton::clicked, this, [this] {
      controller_->cancel();
      status_->setText("Stopping at the next safe point…");
    });
  }
  connect(hand_, &QPushButton::clicked, this, [this] { emit handToSubject(trial_); });
  connect(practice_, &QPushButton::clicked, this, &OperatorPanel::practiceRequested);
  connect(controller_, &StudyController::progress, this, [this](double f, const QString& text) {
    progress_->setValue(static_cast<int>(1000 * std::clamp(f, 0.0, 1.0)));
    status_->setText(text);
  });
  connect(controller_, &StudyController::probed, this,
          [this](const study::ProbeResult& r, int done, int total) {
            probes_->addLiveProbe(r, done, total);
          });
  connect(controller_, &StudyController::finished, this, [this](qint64, bool stopped) {
    if (stopped) status_->setText("Stopped; run again to continue where it stood");
    refresh();
    emit resultsChanged();
  });
  connect(controller_, &StudyController::failed, this, [this](qint64, const QString& message) {
    showError(message);
    refresh();
  });
  refresh();
}

void OperatorPanel::showError(const QString& text) {
  status_->setText("<span style='color:#9a1010'>" + text.toHtmlEscaped() + "</span>");
}

QString OperatorPanel::statusText() const { return status_->text(); }

PadView* OperatorPanel::padView() const { return probes_->padView(); }

void OperatorPanel::refresh() {
  navigator_->setTrials(controller_->trials());
  if (trial_) navigator_->selectTrial(trial_);
  updateButtons();
  loadProbes();
}

void OperatorPanel::selectTrial(std::int64_t trial_id) {
  trial_ = trial_id;
  navigator_->selectTrial(trial_id);
  updateButtons();
  loadProbes();
}

void OperatorPanel::loadProbes() {
  if (controller_->busy()) return;
  if (!trial_) {
    probes_->clearTrial("No trial selected");
    return;
  }
  try {
    probes_->setTrialProbes(controller_->workflow().probes(trial_));
  } catch (const Error& e) {
    probes_->clearTrial(QString("The trial's probes cannot be read: %1").arg(e.what()));
  }
}

void OperatorPanel::setSubjectActive(bool active) {
  subject_active_ = active;
  updateButtons();
}

void OperatorPanel::updateButtons() {
  const bool busy = controller_->busy();
  // The store belongs to the worker while a job runs: use the row read before it started.
  if (!busy) {
    have_row_ = false;
    if (trial_) {
      try {
        row_ = controller_->store().trial(trial_);
        have_row_ = true;
      } catch (const Error&) {
      }
    }
  }
  const bool have = have_row_ && row_.id == trial_;
  const study::TrialRow& t = row_;
  trial_label_->setText(
      have ? QString("%1, %2, trial %3: %4")
                 .arg(QString::fromStdString(t.participant), QString::fromStdString(t.object))
                 .arg(t.trial_index + 1)
                 .arg(StudyNavigator::cellText(t))
           : QString("No trial selected: pick one in the table"));
  // What may be done next is the workflow's decision; the panel only maps it to buttons.
  const auto next = have ? study::operatorStepOf(t) : study::OperatorStep::kResults;
  const bool at_subject = have && next == study::OperatorStep::kSubject;
  run_->setEnabled(!busy && have && (next == study::OperatorStep::kRunPipeline || at_subject));
  run_->setText(at_subject ? "Reload trial" : "Run pipeline");
  cancel_->setEnabled(busy);
  hand_->setEnabled(!busy && at_subject && !subject_active_);
  execute_->setEnabled(!busy && have && next == study::OperatorStep::kExecute);
  abort_->setEnabled(busy && have && next == study::OperatorStep::kExecute);
  navigator_->setEnabled(!busy);
  practice_->setEnabled(!busy && !subject_active_);
}

}  // namespace palpate::widgets

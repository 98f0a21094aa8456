#pragma once

#include <string>

#include <QString>
#include <QWidget>

#include "palpate/study/trial_probes.h"

class QLabel;
class QTreeWidget;
class QTreeWidgetItem;

namespace palpate::widgets {

class PadView;

// The executed probes of the trial in view (docs/operator_view.md "Probes of a trial"): a list
// grouped by the set that chose each grasp (the participant's picks, the algorithm, the random and
// top-ranked controls), one row per executed grasp with its id, outcome, GLCM entropy and the
// cosine of its matched pair; choosing a row shows both pads' pressure images with the contact
// taxels marked and a caption with the grasp, its sets, entropy, contact taxels and the matched
// pair (or why a figure is missing). While a trial executes, each new probe is added and shown.
// It draws study::TrialProbes (study/trial_probes.h) and computes nothing of its own.
class ProbeInspector : public QWidget {
  Q_OBJECT
 public:
  explicit ProbeInspector(QWidget* parent = nullptr);

  // The trial's probes as the study layer read them. The probe shown stays chosen when it is
  // still listed; otherwise the pad view shows the newest probe, or says there is none.
  void setTrialProbes(const study::TrialProbes& probes);
  // No trial in view.
  void clearTrial(const QString& message);
  // A probe the execution has just recorded (the store is the worker's meanwhile): listed under
  // every set that has it (study::addExecutedProbe) and shown.
  void addLiveProbe(const study::ProbeResult& probe, int done, int total);
  // Chooses the row of `grasp_id` in the group of `condition` (as a click does); false when
  // there is no such row.
  bool chooseProbe(const std::string& condition, int grasp_id);

  const study::TrialProbes& probes() const { return probes_; }
  QTreeWidget* tree() const { return tree_; }
  PadView* padView() const { return pads_; }
  // The grasp the pad view shows (-1: none).
  int shownGrasp() const { return shown_grasp_; }

  // The caption of one row as the pad view shows it.
  static QString captionOf(const study::TrialProbeGroup& group, const study::TrialProbeRow& row,
                           const study::TrialProbes& all);

 signals:
  void probeShown(int grasp_id);

 private:
  void rebuild();
  void showRow(const std::string& condition, int grasp_id, const QString& prefix = {});
  QTreeWidgetItem* itemOf(const std::string& condition, int grasp_id) const;

  QTreeWidget* tree_;
  PadView* pads_;
  study::TrialProbes probes_;
  std::string shown_condition_;
  int shown_grasp_ = -1;
  bool rebuilding_ = false;
};

}  // namespace palpate::widgets

#pragma once

// The annotation task in the desktop tool (docs/subject_view.md "Painting"; docs/method.md
// "Annotation task"): the subject's panel and brush over the window's 3D view. In a study whose
// tasks include annotation, the operator's "Annotation" dock lists the annotation trials, hands
// one to the subject (begun or resumed, its committed strokes painted again) and offers a practice
// trial; every stroke is committed to the store as it ends and Confirm commits the labels. In file
// mode (`palpate gui --annotate --cloud X --out labels.ply`) one cloud is labelled to a PLY.

#include <cstdint>
#include <string>

#include <QObject>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/saliency_scores.h"
#include "palpate/core/types.h"

class QDockWidget;
class QMainWindow;
class QPushButton;
class QTableWidget;

namespace palpate::widgets {
class AnnotationPanel;
class AnnotationTool;
class CloudView;
class StudyController;
struct AnnotationTrialScene;
}  // namespace palpate::widgets

namespace palpate::study {
struct AnnotationStroke;
}

namespace palpate::app {

// What `gui --annotate` labels: the finite points of `cloud` in file order (with their depth
// grid when the file is organized or has one), and the labels already in `out` when it exists.
struct AnnotationInput {
  CloudPtr cloud;
  CloudGrid grid;
  PointLabels labels;  // all 0, or those of an existing `out`
  bool resumed = false;
};
// Throws palpate::Error naming the file and the remedy: no --out, an unreadable cloud, no finite
// point, an existing `out` that is not an annotation of these points.
AnnotationInput loadAnnotationInput(const std::string& cloud, const std::string& out);

class AnnotationSession : public QObject {
  Q_OBJECT
 public:
  AnnotationSession(QMainWindow* window, widgets::CloudView* view);

  // File mode: paints `input` (loadAnnotationInput); Confirm writes `out` (replacing it).
  void startFile(const AnnotationInput& input, const std::string& out);
  // Study mode: adds the operator's dock when the study's store has annotation trials.
  void attachStudy(widgets::StudyController* study);
  // The view holds an annotation (a trial, the practice or a file); end() lets it go.
  bool painting() const { return painting_; }
  void end();
  // The subject sees the panel only, the operator also their dock.
  void applyMode(bool subject);
  // Hands an annotation trial to the subject (a worker job; the scene arrives, then the view
  // goes to the subject). 0 = the first trial not yet confirmed.
  void handToSubject(std::int64_t trial_id = 0);
  void startPractice();
  void refreshTrials();

  widgets::AnnotationTool* tool() const { return tool_; }
  widgets::AnnotationPanel* panel() const { return panel_; }
  QDockWidget* panelDock() const { return panel_dock_; }
  QDockWidget* operatorDock() const { return operator_dock_; }
  QTableWidget* trialList() const { return list_; }
  QPushButton* handButton() const { return hand_; }
  QPushButton* practiceButton() const { return practice_button_; }
  std::int64_t currentTrial() const { return trial_; }
  bool practice() const { return practice_; }

 signals:
  // The view now shows an annotation scene: the window drops its grasp trial's state.
  void sceneTaken();
  void subjectModeRequested(bool subject);
  void message(const QString& text, bool error);

 private:
  void showScene(const widgets::AnnotationTrialScene& scene);
  void takeView(CloudConstPtr cloud, const CloudGrid& grid);
  void onStroke(const study::AnnotationStroke& stroke);
  void onConfirm();
  QWidget* buildOperatorPanel();

  QMainWindow* window_;
  widgets::CloudView* view_;
  widgets::AnnotationTool* tool_;
  widgets::AnnotationPanel* panel_;
  QDockWidget* panel_dock_;
  QDockWidget* operator_dock_ = nullptr;
  QTableWidget* list_ = nullptr;
  QPushButton* hand_ = nullptr;
  QPushButton* practice_button_ = nullptr;
  widgets::StudyController* study_ = nullptr;
  bool painting_ = false;
  bool practice_ = false;
  std::int64_t trial_ = 0;  // the annotation trial the view holds (0: practice or file)
  std::string out_;         // file mode's labels file
  CloudConstPtr cloud_;     // what is painted (file mode writes its points)
};

}  // namespace palpate::app

#pragma once

#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include <QMainWindow>

#include "gui_main.h"
#include "palpate/widgets/camera_pose.h"

class QCloseEvent;
class QDockWidget;
class QLabel;
class QListWidget;
class QMenu;

namespace palpate::widgets {
class CloudView;
class OperatorPanel;
class StudyController;
class SupervoxelInspector;
struct TrialScene;
class ComparisonPanel;
class GraspListModel;
class LayerPanel;
class SubjectPanel;
class SubjectSelection;
struct SubjectEvent;
}  // namespace palpate::widgets

namespace palpate::app {

class AnnotationSession;

// A dock of the operator's: its content in a scroll area, closable, listed in the View menu.
QDockWidget* operatorDock(QMainWindow* window, const QString& title, QWidget* content,
                          Qt::DockWidgetArea area);

// The desktop tool's window: the 3D view in the middle; the subject's panel; in operator mode also
// the study (navigator, pipeline, execution, pads), the layer toggles, the supervoxel inspector,
// the event log and the comparison (Table I, Fig. 7). Subject mode shows the object and the pool
// only (no algorithm picks, no parameters, no tactile layers, no menus). Study mode is the
// default; file mode shows one object from files (GuiOptions::fileMode). The study wiring is in
// gui_study.cpp.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(const GuiOptions& options, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Loads what the options name; a failure is shown in the window's message bar, not thrown.
  void start();
  // Hands the view to the subject or takes it back. Taking it back while the subject is still
  // picking asks the operator first (a protocol deviation, recorded in the store; gui_subject_mode.cpp
  // and docs/operator_view.md "Leaving subject mode"). Returns false when the operator declined.
  bool setSubjectMode(bool subject);
  // How the operator is asked (tests answer for them); the argument is the question's text.
  void setLeaveConfirmation(std::function<bool(const QString&)> ask) { ask_leave_ = std::move(ask); }
  // Either path may be empty.
  void saveScreenshots(const std::string& window_png, const std::string& view_png);

  widgets::CloudView* view() const { return view_; }
  widgets::SubjectSelection* selection() const { return selection_; }
  widgets::StudyController* study() const { return study_; }
  widgets::OperatorPanel* operatorPanel() const { return operator_panel_; }
  widgets::SupervoxelInspector* inspector() const { return inspector_; }
  widgets::ComparisonPanel* comparison() const { return comparison_; }
  widgets::SubjectPanel* subjectPanel() const { return subject_panel_; }
  QListWidget* eventLog() const { return events_; }
  QDockWidget* comparisonDock() const { return comparison_dock_; }
  QDockWidget* inspectorDock() const { return inspector_dock_; }
  // The subject's selection of a study trial is running (begun, not confirmed, not practice).
  bool selectionRunning() const;
  bool subjectMode() const { return subject_mode_; }
  bool autoRunning() const { return auto_running_; }
  // The annotation task's panel, brush and operator dock (gui_annotate.h).
  AnnotationSession* annotation() const { return annotation_; }

 signals:
  // --auto-run: the trial's scene is shown (and handed to the subject in subject mode), or the
  // run failed.
  void autoRunDone();

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  // The constructor's steps.
  void buildCentral();
  void buildDocks();
  void connectInspector();
  void connectSubjectTask();
  void buildAnnotation();
  QWidget* buildEventLog();
  // gui_subject_mode.cpp
  bool confirmLeavingSubject();
  void recordModeChange(bool left);
  void applyMode(bool subject);
  void hideUnfinishedPicks();
  void returnToSubject(qint64 trial_id);
  std::vector<QDockWidget*> operatorDocks() const;
  void showMessage(const QString& text, bool error);
  void recordEvent(const widgets::SubjectEvent& event);
  void loadInputs();
  // gui_study.cpp
  void openStudy();
  void showTrialScene(const widgets::TrialScene& scene);
  void handToSubject(qint64 trial_id);
  void startPractice();
  void refreshResults();
  void onSubjectEvent(const widgets::SubjectEvent& event);

  GuiOptions options_;
  widgets::GraspListModel* model_;
  widgets::SubjectSelection* selection_;
  widgets::CloudView* view_;
  widgets::SubjectPanel* subject_panel_;
  widgets::LayerPanel* layer_panel_;
  widgets::ComparisonPanel* comparison_;
  QListWidget* events_;
  QLabel* message_;
  QMenu* view_menu_ = nullptr;
  QDockWidget* subject_dock_;
  QDockWidget* layer_dock_;
  QDockWidget* events_dock_;
  QDockWidget* comparison_dock_;
  QDockWidget* operator_dock_ = nullptr;
  QDockWidget* inspector_dock_;
  widgets::SupervoxelInspector* inspector_;
  widgets::StudyController* study_ = nullptr;  // study mode only
  widgets::OperatorPanel* operator_panel_ = nullptr;
  qint64 scene_trial_ = 0;  // the trial whose scene the view shows
  qint64 selection_trial_ = 0;  // the trial whose selection the subject panel runs (0: none)
  bool restoring_ = false;  // replaying committed picks into the model: not new events
  bool auto_running_ = false;
  bool results_shown_ = false;  // the comparison dock was opened for the first results
  QString last_error_;  // printed on stderr already
  bool practice_ = false;  // the view holds a practice trial (nothing is recorded)
  qint64 hand_when_loaded_ = 0;  // hand this trial to the subject once its scene arrives
  std::ofstream events_out_;
  bool subject_mode_ = false;
  std::function<bool(const QString&)> ask_leave_;
  // The trial whose selection the operator interrupted (0: none) and the subject's camera then.
  qint64 interrupted_trial_ = 0;
  widgets::CameraPose interrupted_camera_;
  // Which operator docks were open when the view went to the subject (restored on return).
  std::map<QDockWidget*, bool> operator_docks_;
  QWidget* events_hidden_ = nullptr;  // shown instead of the log while picks are hidden
  AnnotationSession* annotation_ = nullptr;
};

}  // namespace palpate::app

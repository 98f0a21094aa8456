#include "gui_main_window.h"

#include <chrono>
#include <filesystem>
#include <iostream>

#include <QAction>
#include <QDateTime>
#include <QDockWidget>
#include <QFileDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QPainter>
#include <QScrollArea>
#include <QScrollBar>
#include <QStatusBar>
#include <QTimer>
#include <QVBoxLayout>
#include <nlohmann/json.hpp>

#include "gui_annotate.h"
#include "gui_inputs.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/tactile_poses.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/comparison_panel.h"
#include "palpate/widgets/demo_pool.h"
#include "palpate/widgets/grasp_list_model.h"
#include "palpate/widgets/layer_panel.h"
#include "palpate/widgets/operator_panel.h"
#include "palpate/widgets/study_controller.h"
#include "palpate/widgets/subject_panel.h"
#include "palpate/widgets/subject_selection.h"
#include "palpate/widgets/supervoxel_inspector.h"
#include "resources.h"

namespace palpate::app {

using widgets::ColorLayer;
using widgets::Overlay;

namespace {
// Fig. 6 shows a football; the bundled YCB mini soccer ball is the same kind of object.
const char* kDefaultObject = "objects/ycb/053_mini_soccer_ball.ply";

}  // namespace

// Every operator dock scrolls (its content keeps its own minimum size inside) and closes; the
// View menu opens it again. So the window's minimum size stays small whatever the docks hold.
QDockWidget* operatorDock(QMainWindow* window, const QString& title, QWidget* content,
                          Qt::DockWidgetArea area) {
  auto* scroll = new QScrollArea(window);
  scroll->setWidget(content);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  auto* d = new QDockWidget(title, window);
  d->setObjectName(title);
  d->setWidget(scroll);
  d->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                 QDockWidget::DockWidgetClosable);
  window->addDockWidget(area, d);
  return d;
}

MainWindow::MainWindow(const GuiOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options) {
  setWindowTitle("Palpate");
  model_ = new widgets::GraspListModel(this);
  selection_ = new widgets::SubjectSelection(model_, this);
  buildCentral();
  buildDocks();
  connectInspector();
  connectSubjectTask();
  buildMenus();
  buildAnnotation();
  if (!view_->glAvailable())
    showMessage("3D view unavailable: " + view_->unavailableReason(), true);
  if (!options_.events_out.empty()) {
    events_out_.open(options_.events_out, std::ios::app);
    if (!events_out_)
      showMessage(
          QString("Cannot write events to %1").arg(QString::fromStdString(options_.events_out)),
          true);
  }
}

// The message bar above the 3D view.
void MainWindow::buildCentral() {
  auto* central = new QWidget(this);
  auto* layout = new QVBoxLayout(central);
  layout->setContentsMargins(0, 0, 0, 0);
  message_ = new QLabel(central);
  message_->setObjectName("messageBar");
  message_->setWordWrap(true);
  message_->setVisible(false);
  view_ = new widgets::CloudView(model_, central);
  layout->addWidget(message_);
  layout->addWidget(view_, 1);
  setCentralWidget(central);
}

// The subject's task panel (right) and the operator's docks (left, and the comparison below).
void MainWindow::buildDocks() {
  subject_panel_ = new widgets::SubjectPanel(selection_, this);
  layer_panel_ = new widgets::LayerPanel(view_, this);
  comparison_ = new widgets::ComparisonPanel(this);
  // The subject's panel: fixed width, never closed, moved or floated (the subject uses it). It
  // scrolls only when the window is lower than the panel (operator mode with the comparison open).
  auto* subject_scroll = new QScrollArea(this);
  subject_scroll->setWidget(subject_panel_);
  subject_scroll->setWidgetResizable(true);
  subject_scroll->setFrameShape(QFrame::NoFrame);
  subject_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  subject_scroll->setFixedWidth(subject_panel_->minimumWidth() +
                                subject_scroll->verticalScrollBar()->sizeHint().width());
  subject_dock_ = new QDockWidget("Your task", this);
  subject_dock_->setObjectName("Your task");
  subject_dock_->setWidget(subject_scroll);
  subject_dock_->setFeatures(QDockWidget::NoDockWidgetFeatures);
  addDockWidget(Qt::RightDockWidgetArea, subject_dock_);
  layer_dock_ = operatorDock(this, "Layers", layer_panel_, Qt::LeftDockWidgetArea);
  // With the operator's docks on the left (the right keeps the task panel alone, so the view
  // is not narrowed by an event log that is often a one-line note).
  events_dock_ =
      operatorDock(this, "Events (to the session store)", buildEventLog(), Qt::LeftDockWidgetArea);
  tabifyDockWidget(layer_dock_, events_dock_);
  comparison_dock_ = operatorDock(this, "Comparison", comparison_, Qt::BottomDockWidgetArea);
  comparison_dock_->setVisible(false);
  inspector_ = new widgets::SupervoxelInspector(this);
  inspector_dock_ = operatorDock(this, "Supervoxel inspector", inspector_, Qt::LeftDockWidgetArea);
  tabifyDockWidget(layer_dock_, inspector_dock_);
  inspector_dock_->setVisible(false);
  QTimer::singleShot(0, subject_dock_, &QWidget::raise);  // once the tabs exist
}

// The supervoxel inspector: a click inspects the supervoxel under it, a new map redraws the layers.
void MainWindow::connectInspector() {
  // A click inspects the supervoxel under it (operator, inspector open).
  connect(view_, &widgets::CloudView::clicked, this, [this](const QPointF& pos) {
    if (subject_mode_ || !inspector_dock_->isVisible()) return;
    // In file mode a click on a glyph is a pick; in a study the operator's clicks never pick.
    if (!study_ && view_->pickAt(pos).index >= 0) return;
    inspector_->inspectPoint(view_->pointAt(pos));
  });
  connect(inspector_, &widgets::SupervoxelInspector::mapChanged, this,
          [this](std::shared_ptr<const SaliencyMap> map) {
            if (!map || !view_->cloud() || map->points != view_->cloud()->size()) return;
            try {
              widgets::PointLayers layers;
              layers.regions = map->regions.labels;
              layers.supervoxels = map->supervoxels.point_supervoxel;
              layers.saliency = map->saliency;
              view_->setLayers(layers);
              view_->setTactilePoses(tactilePoses(*view_->cloud(), *map));
            } catch (const Error& e) {
              showMessage(e.what(), true);
            }
            layer_panel_->refresh();
          });
}

// The subject's picks, view changes and task panel, to the view and the store.
void MainWindow::connectSubjectTask() {
  // In a study only the subject picks, and only the subject's view changes are theirs; in file
  // mode (demos) the operator may try the picking too.
  connect(view_, &widgets::CloudView::glyphClicked, selection_, [this](int row) {
    if (!study_ || subject_mode_) selection_->toggle(row);
  });
  connect(view_, &widgets::CloudView::viewChanged, selection_,
          [this](const widgets::CameraPose& camera) {
            if (subject_mode_) selection_->recordViewChange(camera);
          });
  connect(subject_panel_, &widgets::SubjectPanel::poolOpacityChanged, view_,
          &widgets::CloudView::setPoolOpacity);
  connect(subject_panel_, &widgets::SubjectPanel::resetViewRequested, view_,
          &widgets::CloudView::resetView);
  // A row of the pick list under the pointer highlights its grasp as hovering it in the view
  // does; where marks crowd under the cursor, the panel says which of them Tab has reached.
  connect(subject_panel_, &widgets::SubjectPanel::graspHovered, view_,
          &widgets::CloudView::setHighlightedGrasp);
  connect(view_, &widgets::CloudView::cycleChanged, subject_panel_,
          [this](int, int count, const QString& text) {
            const QString prefix = "Tab / Shift+Tab: ";
            if (count >= 2) {
              subject_panel_->setNotice(prefix + text + " marks under the cursor; Space picks");
            } else if (subject_panel_->noticeText().startsWith(prefix)) {
              subject_panel_->setNotice({});  // only the cycle's own line, never another message
            }
          });
  connect(selection_, &widgets::SubjectSelection::event, this, &MainWindow::recordEvent);
  connect(selection_, &widgets::SubjectSelection::event, this, &MainWindow::onSubjectEvent);
  connect(selection_, &widgets::SubjectSelection::refused, this,
          [this](const QString& why) { statusBar()->showMessage(why, 4000); });
}

// The annotation task (gui_annotate.h), which takes the view for its scenes.
void MainWindow::buildAnnotation() {
  annotation_ = new AnnotationSession(this, view_);
  connect(annotation_, &AnnotationSession::sceneTaken, this, [this] {
    // An annotation scene has the view: no grasp trial, pool or picks behind it.
    scene_trial_ = 0;
    selection_trial_ = 0;
    practice_ = false;
    model_->setGrasps({});
    model_->setAlgorithmPickIds({});
  });
  connect(annotation_, &AnnotationSession::subjectModeRequested, this,
          [this](bool subject) { setSubjectMode(subject); });
  connect(annotation_, &AnnotationSession::message, this, &MainWindow::showMessage);
}

MainWindow::~MainWindow() = default;

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  file->addAction("Open cloud…", this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, "Open object cloud", {}, "Clouds (*.pcd *.ply *.obj)");
    if (path.isEmpty()) return;
    options_.cloud = path.toStdString();
    options_.layers_from.clear();
    loadInputs();
  });
  file->addAction("Open pool…", this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, "Open grasp pool", {}, "Pool (pool.json *.json)");
    if (path.isEmpty()) return;
    options_.pool = path.toStdString();
    loadInputs();
  });
  file->addAction("Save 3D view as PNG…", this, [this] {
    const QString path =
        QFileDialog::getSaveFileName(this, "Save screenshot", "view.png", "PNG (*.png)");
    if (!path.isEmpty()) saveScreenshots({}, path.toStdString());
  });
  file->addSeparator();
  file->addAction("Quit", this, &QWidget::close, QKeySequence::Quit);

  QMenu* mode = menuBar()->addMenu("&Mode");
  QAction* operator_mode = mode->addAction("Operator", this, [this] { setSubjectMode(false); });
  QAction* subject_mode =
      mode->addAction("Hand the view to the subject", this, [this] { setSubjectMode(true); });
  operator_mode->setShortcut(QKeySequence("Ctrl+Shift+O"));
  subject_mode->setShortcut(QKeySequence("Ctrl+Shift+S"));
  // The menu bar is hidden from the subject; the operator's shortcuts still work.
  addAction(operator_mode);
  addAction(subject_mode);
  QMenu* view = menuBar()->addMenu("&View");
  view->addAction("Reset view", view_, &widgets::CloudView::resetView, QKeySequence("R"));
  view->addAction(
      "Full screen", this, [this] { isFullScreen() ? showNormal() : showFullScreen(); },
      QKeySequence::FullScreen);
  view->addSeparator();
  // Every dock opens and closes here (the study's dock is added once a study is open).
  for (QDockWidget* d :
       {subject_dock_, layer_dock_, events_dock_, comparison_dock_, inspector_dock_}) {
    view->addAction(d->toggleViewAction());
  }
  connect(inspector_dock_->toggleViewAction(), &QAction::toggled, this, [this](bool on) {
    // File mode computes on demand; a study trial brings its map along.
    if (on && !inspector_->map() && view_->cloud()) inspector_->setCloud(view_->cloud());
  });
  view_menu_ = view;
}

QWidget* MainWindow::buildEventLog() {
  auto* box = new QWidget(this);
  auto* layout = new QVBoxLayout(box);
  layout->setContentsMargins(0, 0, 0, 0);
  events_ = new QListWidget(box);
  events_->setObjectName("eventLog");
  auto* hidden = new QLabel(
      "The subject's selection is unfinished: their picks and events are hidden until they "
      "confirm.",
      box);
  hidden->setObjectName("eventsHidden");
  hidden->setWordWrap(true);
  hidden->setVisible(false);
  events_hidden_ = hidden;
  layout->addWidget(hidden);
  layout->addWidget(events_, 1);
  return box;
}

void MainWindow::showMessage(const QString& text, bool error) {
  // Said once on the terminal, however often the window repeats it.
  if (error && text != last_error_) std::cerr << "palpate: " << text.toStdString() << "\n";
  if (error) last_error_ = text;
  if (subject_mode_) {
    // In the task panel's fixed-height line: a banner above the view would resize it.
    subject_panel_->setNotice(text);
    return;
  }
  message_->setText(text);
  message_->setStyleSheet(error ? "QLabel { background: #fbe3e3; color: #7a1010; padding: 6px; }"
                                : "QLabel { background: #e8f1fb; padding: 6px; }");
  message_->setVisible(!text.isEmpty());
}

void MainWindow::start() {
  if (options_.annotate) {
    try {
      annotation_->startFile(loadAnnotationInput(options_.cloud, options_.annotate_out),
                             options_.annotate_out);
      events_dock_->setVisible(false);  // no study: nothing goes to a store
      statusBar()->showMessage(QString("%1: %2 points to paint")
                                   .arg(QString::fromStdString(options_.cloud))
                                   .arg(view_->cloud() ? view_->cloud()->size() : 0));
    } catch (const Error& e) {
      showMessage(e.what(), true);
    }
    setSubjectMode(options_.mode == "subject");
    return;
  }
  if (options_.fileMode()) {
    loadInputs();
  } else {
    openStudy();
  }
  setSubjectMode(options_.mode == "subject");
  if (!options_.script_picks.empty()) {
    try {
      for (int id : parseGraspIdList(options_.script_picks, "--script-picks")) {
        const int row = model_->rowOfId(id);
        if (row < 0)
          throw Error("--script-picks: grasp id " + std::to_string(id) + " is not in the pool");
        selection_->toggle(row);
      }
    } catch (const Error& e) {
      showMessage(e.what(), true);
    }
  }
}

void MainWindow::loadInputs() {
  namespace fs = std::filesystem;
  try {
    std::string cloud_path = options_.cloud;
    if (cloud_path.empty()) cloud_path = (fs::path(samplesDir()) / kDefaultObject).string();
    const LoadedCloud loaded = loadCloud(cloud_path);
    widgets::PointLayers layers;
    // One property of one file, checked against the cloud; absent files or properties are skipped.
    auto take = [&](const std::string& file, const char* property, auto& out, auto convert) {
      if (!fs::is_regular_file(file) || !hasPointProperty(file, property)) return;
      auto values = convert(readPointProperty(file, property));
      if (values.size() != loaded.cloud->size()) {
        throw Error("layer file '" + file + "' has " + std::to_string(values.size()) +
                    " points, the cloud " + std::to_string(loaded.cloud->size()) +
                    "; open the cloud the layers were computed on (e.g. its saliency.ply)");
      }
      out = std::move(values);
    };
    const std::string from = options_.layers_from.empty() ? cloud_path : options_.layers_from;
    if (fs::is_directory(from)) {  // `palpate saliency --out DIR`
      take((fs::path(from) / "regions.ply").string(), "label", layers.regions, toLabels);
      take((fs::path(from) / "supervoxels.ply").string(), "label", layers.supervoxels, toLabels);
      take((fs::path(from) / "saliency.ply").string(), "saliency", layers.saliency, toFloats);
    } else if (hasPointProperty(from, "saliency")) {  // a saliency.ply: its label is combined
      take(from, "saliency", layers.saliency, toFloats);
    } else {  // a regions.ply (or any cloud with a per-point label)
      take(from, "label", layers.regions, toLabels);
    }
    view_->setCloud(loaded.cloud, layers, loaded.grid);
    view_->setColorLayer(ColorLayer::kRgb);
    // Layers from files stay as given until the operator moves a slider.
    inspector_->setCloud(loaded.cloud, false);

    GraspPool pool;
    if (!options_.pool.empty()) {
      pool = loadGraspPool(options_.pool);
    } else if (options_.synthetic_pool > 0) {
      pool = widgets::syntheticGlyphPool(*loaded.cloud, options_.synthetic_pool, 1);
    }
    model_->setGrasps(pool.grasps);
    if (!options_.poses.empty()) view_->setTactilePoses(loadTactilePoses(options_.poses));
    std::vector<int> algorithm;
    if (!options_.selection.empty()) algorithm = loadSelectionIds(options_.selection);
    model_->setAlgorithmPickIds(algorithm);
    int n_a = options_.n_a > 0 ? options_.n_a : static_cast<int>(algorithm.size());
    if (n_a == 0 && !pool.grasps.empty()) n_a = std::min<int>(3, pool.grasps.size());
    if (!pool.grasps.empty()) selection_->begin(n_a);

    QString status =
        QString("%1: %2 points").arg(QString::fromStdString(cloud_path)).arg(loaded.finite_points);
    if (!pool.grasps.empty()) status += QString(", %1 grasps").arg(pool.grasps.size());
    if (options_.pool.empty() && options_.synthetic_pool > 0) {
      showMessage(
          "Demo glyphs: these gripper poses are synthetic (not a feasible grasp pool). "
          "Open a pool.json from `palpate grasps` for a real trial.",
          false);
    } else if (pool.grasps.empty()) {
      showMessage("No grasp pool loaded: File > Open pool… (pool.json from `palpate grasps`).",
                  false);
    }
    if (!view_->glAvailable()) {
      showMessage("3D view unavailable: " + view_->unavailableReason(), true);
    }
    statusBar()->showMessage(status);
  } catch (const Error& e) {
    showMessage(e.what(), true);
  }
  layer_panel_->refresh();
}

void MainWindow::startPractice() {
  annotation_->end();
  try {
    const LoadedCloud loaded =
        loadCloud((std::filesystem::path(samplesDir()) / kDefaultObject).string());
    scene_trial_ = 0;  // no trial: the subject's actions go nowhere
    selection_trial_ = 0;
    practice_ = true;
    view_->setCloud(loaded.cloud);
    view_->setTactilePoses({});
    model_->setGrasps(widgets::syntheticGlyphPool(*loaded.cloud, 30, 3).grasps);
    model_->setAlgorithmPickIds({});
    selection_->begin(3);
    view_->setPickingEnabled(true);
    setSubjectMode(true);
    showMessage("Practice: pick 3 outlines, try undo, then confirm. Nothing is recorded.", false);
  } catch (const Error& e) {
    showMessage(e.what(), true);
  }
}

void MainWindow::recordEvent(const widgets::SubjectEvent& e) {
  if (restoring_) return;  // committed picks replayed into the model are not new events
  // With the time (UTC, as the store's events and the exports have it).
  QString text = QDateTime::currentDateTimeUtc().toString("HH:mm:ss.zzz") + "  " +
                 QString(study::toString(e.kind));
  if (e.grasp_id >= 0)
    text += QString(" grasp %1 -> %2").arg(e.grasp_id).arg(e.picked ? "picked" : "unpicked");
  text += QString("  [%1 picked]").arg(e.picks.size());
  events_->addItem(text);
  events_->scrollToBottom();
  if (e.kind == widgets::SubjectEventKind::kConfirm) view_->setPickingEnabled(false);
  if (events_out_.is_open()) {
    using namespace std::chrono;
    nlohmann::json j = {
        {"kind", study::toString(e.kind)},
        {"grasp_id", e.grasp_id},
        {"picked", e.picked},
        {"picks", e.picks},
        {"camera",
         {{"position", {e.camera.position.x(), e.camera.position.y(), e.camera.position.z()}},
          {"focal_point",
           {e.camera.focal_point.x(), e.camera.focal_point.y(), e.camera.focal_point.z()}},
          {"view_up", {e.camera.view_up.x(), e.camera.view_up.y(), e.camera.view_up.z()}},
          {"view_angle_deg", e.camera.view_angle_deg}}},
        {"monotonic_ns",
         duration_cast<nanoseconds>(steady_clock::now().time_since_epoch()).count()},
        {"wall_ms", duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count()},
    };
    events_out_ << j.dump() << "\n";
    events_out_.flush();  // a crash must not lose an event already shown
  }
}

void MainWindow::saveScreenshots(const std::string& window_png, const std::string& view_png) {
  if (!window_png.empty()) {
    view_->render();
    QPixmap shot = grab();
    // QWidget::grab draws the GL view black under QT_QPA_PLATFORM=offscreen: paint the view's
    // own frame (vtkWindowToImageFilter) over it.
    const QImage frame = view_->grabFrame();
    if (!shot.isNull() && !frame.isNull() && view_->renderWidget()) {
      QWidget* gl = view_->renderWidget();
      QPainter painter(&shot);
      painter.drawImage(QRect(gl->mapTo(this, QPoint(0, 0)), gl->size()), frame);
    }
    if (shot.isNull() || !shot.save(QString::fromStdString(window_png))) {
      showMessage(QString("Cannot save the window to %1").arg(QString::fromStdString(window_png)),
                  true);
    }
  }
  if (!view_png.empty()) {
    const QImage frame = view_->grabFrame();
    if (frame.isNull() || !frame.save(QString::fromStdString(view_png))) {
      showMessage(QString("Cannot save the 3D view to %1 (%2)")
                      .arg(QString::fromStdString(view_png))
                      .arg(view_->glAvailable() ? "write failed" : "3D view unavailable"),
                  true);
    }
  }
}

}  // namespace palpate::app

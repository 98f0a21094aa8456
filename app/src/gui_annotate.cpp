// The annotation task in the desktop tool (gui_annotate.h).

#include "gui_annotate.h"

#include <cmath>
#include <filesystem>

#include <QDockWidget>
#include <QMainWindow>
#include <QScrollArea>
#include <QTimer>

#include "palpate/core/annotation_files.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/study/annotation_task.h"
#include "palpate/widgets/annotation_panel.h"
#include "palpate/widgets/annotation_tool.h"
#include "palpate/widgets/cloud_view.h"
#include "palpate/widgets/study_controller.h"

namespace palpate::app {

namespace fs = std::filesystem;

namespace {
// The finite points of `loaded`, in order, with their cells in its depth grid (its own
// organization or the file's grid_row / grid_col).
AnnotationInput finitePoints(const LoadedCloud& loaded) {
  const Cloud& in = *loaded.cloud;
  AnnotationInput out;
  out.cloud = std::make_shared<Cloud>();
  const bool organized = in.height > 1 && loaded.grid.empty();
  const bool gridded = loaded.grid.size() == in.size();
  for (std::size_t i = 0; i < in.size(); ++i) {
    const PointT& p = in[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    out.cloud->push_back(p);
    if (organized) {
      out.grid.row.push_back(static_cast<std::int32_t>(i / in.width));
      out.grid.col.push_back(static_cast<std::int32_t>(i % in.width));
    } else if (gridded) {
      out.grid.row.push_back(loaded.grid.row[i]);
      out.grid.col.push_back(loaded.grid.col[i]);
    }
  }
  return out;
}
}  // namespace

AnnotationInput loadAnnotationInput(const std::string& cloud, const std::string& out) {
  if (out.empty()) {
    throw Error("--annotate needs --out LABELS.ply: the PLY the painting is written to");
  }
  if (cloud.empty()) throw Error("--annotate needs --cloud X: the cloud to paint (PCD, PLY)");
  AnnotationInput in = finitePoints(loadCloud(cloud));
  if (in.cloud->empty()) {
    throw Error("'" + cloud + "' has no finite point to paint; open another cloud");
  }
  in.labels.assign(in.cloud->size(), 0);
  std::error_code ec;
  if (fs::exists(out, ec)) {
    // An earlier labelling of the same points continues; anything else is not overwritten.
    try {
      const AnnotationFile f = loadAnnotationFile(out);
      checkSamePoints(*in.cloud, cloud, *f.cloud, out);
      in.labels = f.labels;
      in.resumed = true;
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + "; --out '" + out +
                  "' exists and is not a labelling of this cloud: remove it or choose another "
                  "--out");
    }
  }
  return in;
}

AnnotationSession::AnnotationSession(QMainWindow* window, widgets::CloudView* view)
    : QObject(window), window_(window), view_(view) {
  tool_ = new widgets::AnnotationTool(view_, this);
  panel_ = new widgets::AnnotationPanel(tool_);
  auto* scroll = new QScrollArea(window_);
  scroll->setWidget(panel_);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  scroll->setFixedWidth(panel_->minimumWidth() + 16);
  panel_dock_ = new QDockWidget("Your task: paint", window_);
  panel_dock_->setObjectName("Your task: paint");
  panel_dock_->setWidget(scroll);
  panel_dock_->setFeatures(QDockWidget::NoDockWidgetFeatures);
  window_->addDockWidget(Qt::RightDockWidgetArea, panel_dock_);
  panel_dock_->setVisible(false);
  connect(tool_, &widgets::AnnotationTool::strokeCommitted, this, &AnnotationSession::onStroke);
  connect(panel_, &widgets::AnnotationPanel::confirmed, this, &AnnotationSession::onConfirm);
  connect(panel_, &widgets::AnnotationPanel::resetViewRequested, view_,
          &widgets::CloudView::resetView);
}

void AnnotationSession::takeView(CloudConstPtr cloud, const CloudGrid& grid) {
  emit sceneTaken();  // the window's grasp state goes first: no pool, no picks
  cloud_ = cloud;
  view_->setCloud(cloud, {}, grid);
  view_->setTactilePoses({});
  view_->setColorLayer(widgets::ColorLayer::kRgb);
  painting_ = true;
  panel_->setFinished(false);
  panel_->setNotice({});
  panel_dock_->setVisible(true);
  panel_dock_->raise();
}

void AnnotationSession::startFile(const AnnotationInput& input, const std::string& out) {
  out_ = out;
  trial_ = 0;
  practice_ = false;
  takeView(input.cloud, input.grid);
  std::vector<study::AnnotationStroke> earlier;
  if (input.resumed) {  // the file's labels as one stroke: Undo takes them off
    study::AnnotationStroke s;
    for (std::size_t i = 0; i < input.labels.size(); ++i) {
      if (input.labels[i]) s.points.push_back(static_cast<int>(i));
    }
    if (!s.points.empty()) earlier.push_back(s);
  }
  tool_->begin(earlier);
  panel_->setNotice(input.resumed ? QString("Continuing the labels of %1; Confirm replaces it.")
                                        .arg(QString::fromStdString(out))
                                  : QString("Confirm writes %1.").arg(QString::fromStdString(out)));
}

void AnnotationSession::end() {
  if (!painting_) return;
  painting_ = false;
  practice_ = false;
  trial_ = 0;
  tool_->end();
  panel_dock_->setVisible(false);
}

void AnnotationSession::applyMode(bool subject) {
  panel_dock_->setVisible(painting_);  // the operator's dock is one of the window's
  // Back from the subject's painting: the operator's annotation trials on top (once the window
  // has put its docks back).
  if (!subject && painting_ && operator_dock_) {
    QTimer::singleShot(0, operator_dock_, &QWidget::raise);
  }
  if (painting_) panel_dock_->raise();
  // A study's trial is painted by the subject only: the operator's view of it is locked.
  if (painting_ && study_ && trial_ != 0) tool_->setLocked(!subject || panel_->finished());
}

void AnnotationSession::onStroke(const study::AnnotationStroke& stroke) {
  if (!study_ || trial_ == 0) return;  // practice and file mode record nothing until Confirm
  if (!study_->commitAnnotationStroke(trial_, stroke)) {
    panel_->setNotice("This stroke was not recorded. Please tell the operator.");
  }
}

void AnnotationSession::onConfirm() {
  if (practice_) {
    panel_->setFinished(true);
    panel_->setNotice("Practice done. Please hand the screen back to the operator.");
    return;
  }
  if (study_ && trial_ != 0) {
    if (!study_->confirmAnnotation(trial_, tool_->labels())) {
      panel_->setNotice("Your painting could not be recorded. Please tell the operator.");
      return;
    }
    panel_->setFinished(true);
    panel_->setNotice(
        "Thank you: your painting is recorded. Please hand the screen back to the operator.");
    refreshTrials();
    return;
  }
  if (!out_.empty() && cloud_) {
    try {
      const std::string tmp = out_ + ".tmp.ply";
      saveAnnotationFile(tmp, *cloud_, tool_->labels());
      fs::rename(tmp, out_);
      panel_->setNotice(QString("Saved %1 painted points to %2.")
                            .arg(tool_->painted())
                            .arg(QString::fromStdString(out_)));
      emit message(panel_->noticeText(), false);
    } catch (const std::exception& e) {
      emit message(QString("Cannot write the labels: %1").arg(e.what()), true);
    }
  }
}

}  // namespace palpate::app

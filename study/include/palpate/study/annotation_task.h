#pragma once

// The annotation task (docs/method.md "Annotation task"): a study whose `tasks:` list
// `annotation` gives every participant one annotation trial per object and trial index (the
// tasks run in the listed order, each for every participant). The
// subject sees the object (no grasps, nothing of the algorithm) and paints where touching would
// tell them the most. Every participant labels the same points: the first trial of an (object,
// trial) captures it, and the algorithm's saliency map and the curvature baseline are computed on
// that capture and stored with it (the trial's "scene"). Each stroke is committed as it happens
// (the points it changed, the brush size, the camera pose); Confirm commits the per-point label
// vector. A kill loses no committed stroke: a resumed trial replays them.
//
// The store keeps these in tables of their own (annotation_scenes, annotation_trials,
// annotation_strokes, annotation_labels), created with the study when its tasks include
// annotation; a grasp study's store is unchanged.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palpate/core/cloud_grid.h"
#include "palpate/core/saliency_scores.h"
#include "palpate/core/types.h"
#include "palpate/study/analysis.h"
#include "palpate/study/session_store.h"
#include "palpate/study/trial_backend.h"

namespace palpate::study {

inline constexpr const char* kAnnotationInstruction =
    "Paint where touching would tell you the most about this object";

enum class AnnotationStatus { kPending, kActive, kDone };
const char* toString(AnnotationStatus status);  // "pending" | "active" | "done"

struct AnnotationTrialRow {
  std::int64_t id = 0;
  std::int64_t participant_id = 0;
  std::string participant;  // code
  int participant_index = 0;
  bool pilot = false;  // the participant's (or the study's) pilot flag
  int object_index = 0;
  std::string object;
  int trial_index = 0;  // 0-based
  int sequence = 0;     // presentation order within the participant
  AnnotationStatus status = AnnotationStatus::kPending;
  std::string subject_kind;    // who painted: "human" | "scripted"; "" before the trial starts
  std::string subject_source;  // scripted: "annotate:RULE"
};

// The points everyone labels for one (object, trial), and what is scored against the labels.
struct AnnotationScene {
  std::int64_t id = 0;
  int object_index = 0;
  int trial_index = 0;
  std::string file;               // the capture, absolute (STORE/clouds/annotation_O_T.pcd)
  std::string checksum;           // FNV-1a 64 of its bytes
  std::string source;             // the backend's capture source
  CloudPtr cloud;                 // loaded and verified
  CloudGrid grid;                 // its depth grid (the view draws the surface); may be empty
  std::vector<double> saliency;   // the algorithm's map per point (docs/method.md "Saliency map")
  PointLabels salient;            // its salient flag
  std::vector<double> geometric;  // the curvature baseline (saliency_scores.h curvatureMap)
};

enum class StrokeKind { kPaint, kErase, kUndo, kRedo };
const char* toString(StrokeKind kind);  // "paint" | "erase" | "undo" | "redo"

// One committed change of the painting: `points` now have label `value` (an undo lists the points
// the undone stroke changed, with their label before it).
struct AnnotationStroke {
  StrokeKind kind = StrokeKind::kPaint;
  std::vector<int> points;  // indices into the scene's cloud, each once
  std::uint8_t value = 1;
  double brush_px = 0.0;           // the brush's screen-space radius (pixels); 0 = scripted
  Pose camera = Pose::Identity();  // base_from_view when the stroke was made
};

// The labels the strokes leave, applied in order on all-zero labels.
PointLabels replayStrokes(std::size_t points, const std::vector<AnnotationStroke>& strokes);

// ---- the store's annotation tables (annotation_store.cpp) ----
bool hasAnnotationTables(const SessionStore& store);
// In participant position, then sequence order. Empty without the tables.
std::vector<AnnotationTrialRow> annotationTrials(const SessionStore& store);
// The scene of (object, trial), loaded and verified (checksum); nullopt before its first trial.
std::optional<AnnotationScene> annotationScene(const SessionStore& store, int object_index,
                                               int trial_index);
std::vector<AnnotationStroke> annotationStrokes(const SessionStore& store, std::int64_t trial_id);
// The confirmed labels; nullopt before Confirm.
std::optional<PointLabels> annotationLabels(const SessionStore& store, std::int64_t trial_id);

// ---- the task's steps (annotation_task.cpp); each commits before it returns ----
// Starts (pending -> active, recording who paints) or resumes an annotation trial; captures the
// scene and computes its maps if this is the first trial of its (object, trial).
AnnotationScene beginAnnotation(SessionStore& store, TrialBackend& backend, std::int64_t trial_id,
                                const std::string& subject_kind, const std::string& subject_source);
// Throws palpate::Error (nothing written) for a point outside the scene, a repeated point or a
// value other than 0 and 1, and unless the trial is active.
void commitStroke(SessionStore& store, std::int64_t trial_id, const AnnotationStroke& stroke);
// Commits the labels (one per scene point, 0 or 1) and ends the trial.
void confirmAnnotation(SessionStore& store, std::int64_t trial_id, const PointLabels& labels);

// What a subject sees: the scene's points and the painting so far, never the algorithm's map.
struct AnnotationView {
  const AnnotationTrialRow* trial = nullptr;
  const Cloud* cloud = nullptr;
  PointLabels labels;       // replayed from the committed strokes
  std::size_t strokes = 0;  // committed so far
};
struct AnnotationAction {
  bool confirm = false;
  AnnotationStroke stroke;  // when !confirm
};
class Annotator {
 public:
  virtual ~Annotator() = default;
  virtual std::string kind() const = 0;    // "scripted"
  virtual std::string source() const = 0;  // "annotate:RULE"
  // Must depend only on the view, so that a resumed trial continues as it would have.
  virtual AnnotationAction next(const AnnotationView& view) = 0;
};

// "scripted:annotate:RULE" or "annotate:RULE" (RULE of saliency_scores.h: curvature_decile,
// normal_edges): paints the rule's points in two strokes (the lower half of their indices, then
// the rest) and confirms. Recorded as scripted. Throws palpate::Error for another spec.
std::unique_ptr<Annotator> makeScriptedAnnotator(const std::string& spec);
bool isAnnotationSpec(const std::string& spec);

struct AnnotationRunOptions {
  std::string participant;                  // only this participant code ("" = all)
  const std::atomic<bool>* stop = nullptr;  // checked between strokes: the trial stays active
  std::function<void(std::size_t, std::size_t, const AnnotationTrialRow&)> progress;
};
struct AnnotationRunSummary {
  std::size_t trials_done = 0, trials_total = 0, trials_remaining = 0;
  bool stopped = false;
};
// Runs every unfinished annotation trial headless, one Annotator per participant.
AnnotationRunSummary runAnnotations(
    SessionStore& store, TrialBackend& backend,
    const std::function<std::unique_ptr<Annotator>(const ParticipantRow&)>& annotator_for,
    const AnnotationRunOptions& options = {});

// ---- scores, exports, report (annotation_export.cpp) ----
struct SceneScores {
  std::string object;
  int trial_index = 0;
  std::vector<std::string> participants;  // the annotators scored, in trial order
  std::vector<ScoreRow> rows;             // saliency_scores.h
};
// Confirmed annotations grouped by scene, scored with the scene's maps (the random baseline
// seeded by the study seed and the scene); pilot and scripted annotators as `options` says.
std::vector<SceneScores> scoreAnnotations(const SessionStore& store,
                                          const AnalysisOptions& options = {});
struct AnnotationExportSummary {
  std::vector<std::string> files;  // written, absolute
  std::size_t annotations = 0, scenes = 0, score_rows = 0;
};
// annotations.csv, saliency_map.csv and saliency_scores.csv (every annotator, scripted and pilot
// included; subject_kind and pilot columns say which). Nothing written for a store without
// annotation trials.
AnnotationExportSummary exportAnnotations(const SessionStore& store, const std::string& dir);
// Per scene with confirmed annotations (included as `options` says), in (object, trial) order:
// its points, the algorithm's map and the annotators' consensus (the mean label per point).
struct SceneConsensus {
  std::string object;
  int trial_index = 0;
  std::size_t annotators = 0;
  CloudPtr cloud;
  std::vector<double> saliency;
  std::vector<double> consensus;
};
std::vector<SceneConsensus> annotationConsensus(const SessionStore& store,
                                                const AnalysisOptions& options);
// The pooled means with bootstrap intervals of the report's table (per map, metric and whether
// against the consensus), over scoreAnnotations(store, options); empty without confirmed trials.
std::vector<ScoreSummary> annotationScoreSummaries(const SessionStore& store,
                                                   const AnalysisOptions& options);
// The report's "Saliency against annotators" section (markdown); "" without annotation trials.
std::string annotationReportSection(const SessionStore& store, const AnalysisOptions& options);

}  // namespace palpate::study

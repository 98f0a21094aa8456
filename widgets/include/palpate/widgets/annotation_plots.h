#pragma once

// The report's figure of the saliency map against the annotators (docs/method.md "Saliency
// against annotators"): the algorithm between chance and human agreement.

#include <string>
#include <vector>

#include "palpate/core/saliency_scores.h"
#include "palpate/study/annotation_task.h"

class QCustomPlot;

namespace palpate::widgets {

// One panel per metric: AUC-Judd and NSS against each annotator, CC against the consensus. In
// each, the random map (chance), the geometric map and the algorithm as their mean with the
// bootstrap 95% interval; the ceiling (the other annotators' consensus) as a dashed line over its
// shaded interval; chance's expected value (AUC 0.5, NSS 0, CC 0) as a dotted line. A metric
// without rows is drawn empty.
void plotSaliencyScores(QCustomPlot* plot, const std::vector<ScoreSummary>& summaries);

// saliency_vs_annotators.png, .pdf and .svg in `dir` (an existing folder); returns the files.
// Throws palpate::Error as exportPlot does.
std::vector<std::string> writeAnnotationPlots(const std::vector<ScoreSummary>& summaries,
                                              const std::string& dir);

// The algorithm's map beside the consensus for each object (its first scene with annotations):
// the scene's points seen along their axis of least spread (an orthographic view, nearer points
// drawn over farther ones), coloured by the heat map (heatColour) of the algorithm's saliency on
// the left and of the consensus (the share of annotators who painted the point) on the right.
// Drawn with QPainter, so no display is needed. saliency_vs_consensus_<object>.png in `dir`;
// returns the files. Throws palpate::Error when a file cannot be written.
std::vector<std::string> writeConsensusFigures(const std::vector<study::SceneConsensus>& scenes,
                                               const std::string& dir);

}  // namespace palpate::widgets

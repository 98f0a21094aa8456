#pragma once

// Files of the saliency-against-annotators scores (docs/method.md "Saliency against
// annotators"): a saliency map (a point cloud with a per-vertex `saliency`, and `salient` when
// the file has it, as `palpate saliency` writes saliency.ply) and an annotation (a point cloud with
// a per-vertex `label`, 1 = painted, 0 = not, as `palpate gui --annotate` writes it).

#include <string>

#include "palpate/core/saliency_scores.h"
#include "palpate/core/types.h"

namespace palpate {

struct SaliencyMapFile {
  CloudPtr cloud;
  std::vector<double> saliency;  // per point
  PointLabels salient;           // the file's `salient`, or saliency >= 0.5 without one
  bool has_salient = false;      // the file has a `salient` field
};
// Throws palpate::Error naming the file: unreadable (loadCloud's faults), a mesh, a non-finite
// point or value, no `saliency` field.
SaliencyMapFile loadSaliencyMapFile(const std::string& path);

struct AnnotationFile {
  CloudPtr cloud;
  PointLabels labels;  // per point
};
// Throws palpate::Error naming the file: unreadable, a mesh, a non-finite point, no `label`
// field, a label other than 0 or 1.
AnnotationFile loadAnnotationFile(const std::string& path);
// Binary little-endian PLY: x y z, red green blue (the cloud's), uchar label.
void saveAnnotationFile(const std::string& path, const Cloud& cloud, const PointLabels& labels);

// Throws palpate::Error naming both files unless `other` has the points of `reference` in the same
// order, each within `tolerance_m` (labels are per point: another cloud, a different order or a
// different sampling cannot be scored).
void checkSamePoints(const Cloud& reference, const std::string& reference_name, const Cloud& other,
                     const std::string& other_name, double tolerance_m = 1e-6);

}  // namespace palpate

#pragma once

// Surface shading of the cloud in the interactive view (docs/subject_view.md "Depth cues"): the
// points are lit by the camera's headlight through a normal per point, so the surface's shape
// reads without eye-dome lighting (which the Qt widget's frame cannot show). Normals are the
// cloud's own when nearly all points carry one, else estimated once per cloud (core's PCA
// normals, 16 neighbours); before each frame they are turned to face the camera, because VTK
// lights a point only from the side its normal faces.

#include <vector>

#include <vtkSmartPointer.h>

#include <Eigen/Core>

#include "palpate/core/types.h"

class vtkActor;
class vtkFloatArray;
class vtkPolyData;

namespace palpate::widgets::detail {

// One normal per point: the cloud's own when at least 90% of its points carry one, else PCA
// normals over 16 neighbours; zero where none can be estimated (too few or collinear points).
std::vector<Eigen::Vector3f> pointNormals(const Cloud& cloud);

class SurfaceShading {
 public:
  // Normals for `finite_cloud` (the points of `poly`, in order) set on `poly`; lighting on
  // `actor` as `enabled` says. Throws nothing: a cloud whose normals cannot be estimated (too
  // few or collinear points) is drawn unshaded.
  void setCloud(const Cloud& finite_cloud, vtkPolyData* poly, vtkActor* actor);
  // Takes effect at the next setCloud (call it again for the current cloud).
  void setEnabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }
  // Forgets the normals (the actor draws something else, e.g. the object's surface).
  void clear();
  // Lighting of `actor` through normals (ambient and diffuse as the points get), or unshaded.
  static void light(vtkActor* actor, bool on);
  // Flips every normal that faces away from `eye` (the camera position, m); marks the array
  // modified only when one changed.
  void faceCamera(const Eigen::Vector3d& eye);

 private:
  void apply(vtkPolyData* poly, vtkActor* actor) const;

  bool enabled_ = false;
  std::vector<Eigen::Vector3f> points_;
  vtkSmartPointer<vtkFloatArray> normals_;  // null: none (unshaded)
};

}  // namespace palpate::widgets::detail

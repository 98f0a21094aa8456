#include "surface_shading.h"

#include <algorithm>
#include <cmath>

#include <vtkActor.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>

#include "palpate/core/error.h"
#include "palpate/core/normals.h"

namespace palpate::widgets::detail {

namespace {
// Of the light, the part every point gets whatever its normal (so no side turns black) and the
// part that follows the angle to the headlight.
constexpr double kAmbient = 0.45;
constexpr double kDiffuse = 0.6;
}  // namespace

std::vector<Eigen::Vector3f> pointNormals(const Cloud& cloud) {
  std::size_t own = 0;
  for (const PointT& p : cloud) {
    const Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
    own += n.allFinite() && n.squaredNorm() > 0.25f;
  }
  NormalParams params;
  params.k = 16;
  params.use_cloud_normals = own >= cloud.size() * 9 / 10;
  std::vector<Eigen::Vector3f> out(cloud.size(), Eigen::Vector3f::Zero());
  try {
    const Normals est = computeNormals(cloud, params);
    if (est.normal.size() != cloud.size()) return out;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (est.normal[i].allFinite()) out[i] = est.normal[i];
    }
  } catch (const Error&) {
    // too few or collinear points: no normals (lit by the ambient part only)
  }
  return out;
}

void SurfaceShading::setCloud(const Cloud& cloud, vtkPolyData* poly, vtkActor* actor) {
  normals_ = nullptr;
  points_.clear();
  if (enabled_) {
    const std::vector<Eigen::Vector3f> est = pointNormals(cloud);
    const bool any = std::any_of(est.begin(), est.end(),
                                 [](const Eigen::Vector3f& n) { return n.squaredNorm() > 0.0f; });
    if (any) {
      normals_ = vtkSmartPointer<vtkFloatArray>::New();
      normals_->SetName("normals");
      normals_->SetNumberOfComponents(3);
      normals_->SetNumberOfTuples(static_cast<vtkIdType>(cloud.size()));
      points_.reserve(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        normals_->SetTypedTuple(static_cast<vtkIdType>(i), est[i].data());
        points_.emplace_back(cloud[i].x, cloud[i].y, cloud[i].z);
      }
    }
  }
  apply(poly, actor);
}

void SurfaceShading::clear() {
  normals_ = nullptr;
  points_.clear();
}

void SurfaceShading::light(vtkActor* actor, bool on) {
  vtkProperty* p = actor->GetProperty();
  if (on) {
    p->LightingOn();
    p->SetAmbient(kAmbient);
    p->SetDiffuse(kDiffuse);
    p->SetSpecular(0.0);
  } else {
    // Colours are data: unshaded, and unscaled (without lighting VTK draws ambient + diffuse
    // times the colour, so those go back to VTK's defaults 0 and 1).
    p->LightingOff();
    p->SetAmbient(0.0);
    p->SetDiffuse(1.0);
  }
}

void SurfaceShading::apply(vtkPolyData* poly, vtkActor* actor) const {
  poly->GetPointData()->SetNormals(normals_);
  light(actor, normals_ != nullptr);
}

void SurfaceShading::faceCamera(const Eigen::Vector3d& eye) {
  if (!normals_) return;
  const Eigen::Vector3f e = eye.cast<float>();
  float* n = normals_->GetPointer(0);
  bool changed = false;
  for (std::size_t i = 0; i < points_.size(); ++i, n += 3) {
    const Eigen::Vector3f d = e - points_[i];
    if (n[0] * d.x() + n[1] * d.y() + n[2] * d.z() < 0.0f) {
      n[0] = -n[0];
      n[1] = -n[1];
      n[2] = -n[2];
      changed = true;
    }
  }
  if (changed) normals_->Modified();
}

}  // namespace palpate::widgets::detail

#include "surface_shading.h"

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

void SurfaceShading::setCloud(const Cloud& cloud, vtkPolyData* poly, vtkActor* actor) {
  normals_ = nullptr;
  points_.clear();
  if (enabled_) {
    std::size_t own = 0;
    for (const PointT& p : cloud) {
      const Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
      own += n.allFinite() && n.squaredNorm() > 0.25f;
    }
    Normals est;
    NormalParams params;
    params.k = 16;
    params.use_cloud_normals = own >= cloud.size() * 9 / 10;
    try {
      est = computeNormals(cloud, params);
    } catch (const Error&) {
      est.normal.clear();  // too few or collinear points: unshaded
    }
    if (est.normal.size() == cloud.size()) {
      normals_ = vtkSmartPointer<vtkFloatArray>::New();
      normals_->SetName("normals");
      normals_->SetNumberOfComponents(3);
      normals_->SetNumberOfTuples(static_cast<vtkIdType>(cloud.size()));
      points_.reserve(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        Eigen::Vector3f n = est.normal[i];
        if (!n.allFinite()) n = Eigen::Vector3f::Zero();  // lit by the ambient part only
        normals_->SetTypedTuple(static_cast<vtkIdType>(i), n.data());
        points_.emplace_back(cloud[i].x, cloud[i].y, cloud[i].z);
      }
    }
  }
  apply(poly, actor);
}

void SurfaceShading::apply(vtkPolyData* poly, vtkActor* actor) const {
  poly->GetPointData()->SetNormals(normals_);
  vtkProperty* p = actor->GetProperty();
  if (normals_) {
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

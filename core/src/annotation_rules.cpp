// The scripted annotators' rules (saliency_scores.h; docs/method.md "Annotation task").

#include <algorithm>
#include <cmath>
#include <limits>

#include "palpate/core/error.h"
#include "palpate/core/saliency_scores.h"

namespace palpate {
namespace {

PointLabels curvatureDecile(const Normals& normals) {
  std::vector<double> curvature(normals.curvature.size(), std::numeric_limits<double>::quiet_NaN());
  std::size_t with = 0;
  for (std::size_t i = 0; i < curvature.size(); ++i) {
    if (!std::isfinite(normals.curvature[i])) continue;
    curvature[i] = normals.curvature[i];
    ++with;
  }
  const std::size_t count = std::max<std::size_t>(1, (with + 9) / 10);
  return topPoints(curvature, count);
}

PointLabels normalEdges(const Cloud& cloud, const Normals& normals,
                        const AnnotationRuleParams& params) {
  const NeighbourTable table = nearestNeighbours(cloud, params.k + 1);
  const float cos_limit = static_cast<float>(std::cos(params.angle_deg * M_PI / 180.0));
  PointLabels out(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& n = normals.normal[i];
    if (!n.allFinite()) continue;
    const int* row = table.row(i);
    for (int j = 0; j < table.k; ++j) {
      const int other = row[j];
      if (other < 0 || static_cast<std::size_t>(other) == i) continue;
      const Eigen::Vector3f& m = normals.normal[static_cast<std::size_t>(other)];
      if (m.allFinite() && n.dot(m) < cos_limit) {
        out[i] = 1;
        break;
      }
    }
  }
  return out;
}

}  // namespace

PointLabels scriptedAnnotation(const Cloud& cloud, AnnotationRule rule,
                               const AnnotationRuleParams& params) {
  if (params.k < 1 || params.k > 50) {
    throw Error("annotation rule: k = " + std::to_string(params.k) + " is outside [1, 50]");
  }
  if (!(params.angle_deg > 0.0 && params.angle_deg < 180.0)) {
    throw Error("annotation rule: angle_deg = " + std::to_string(params.angle_deg) +
                " is outside (0, 180)");
  }
  if (params.edge_normal_k < 3 || params.edge_normal_k > 50) {
    throw Error("annotation rule: edge_normal_k = " + std::to_string(params.edge_normal_k) +
                " is outside [3, 50]");
  }
  if (rule == AnnotationRule::kCurvatureDecile) {
    return curvatureDecile(computeNormals(cloud, params.normals));
  }
  NormalParams edge_normals = params.normals;
  edge_normals.k = params.edge_normal_k;
  return normalEdges(cloud, computeNormals(cloud, edge_normals), params);
}

}  // namespace palpate

#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/types.h"

namespace palpate::hw {

// A bounding volume hierarchy over a triangle mesh for nearest-hit ray casting (the simulated
// camera and tactile pads). Binned SAH build, up to 4 triangles per leaf, front-to-back traversal;
// const queries are thread-safe.
class MeshBvh {
 public:
  struct Hit {
    float t = 0;  // ray parameter (distance when the direction is unit)
    int triangle = -1;
    float u = 0, v = 0;  // barycentric coordinates of vertices 1 and 2
  };

  // Throws palpate::Error on an empty mesh or triangle indices out of range.
  explicit MeshBvh(const Mesh& mesh);

  // Nearest hit with t in (t_min, t_max); false when none.
  bool intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_min,
                 float t_max, Hit& hit) const;

  Eigen::Vector3f point(const Hit& hit) const;
  // Interpolated vertex normal (the geometric normal when the mesh has none), unit length.
  Eigen::Vector3f normal(const Hit& hit) const;
  Eigen::Vector3f geometricNormal(int triangle) const;
  // Interpolated vertex colour (0-255), or `fallback` when the mesh has none.
  Eigen::Vector3f color(const Hit& hit, const Eigen::Vector3f& fallback) const;

  const Eigen::Vector3f& boundsMin() const { return nodes_.front().min; }
  const Eigen::Vector3f& boundsMax() const { return nodes_.front().max; }
  std::size_t triangles() const { return tris_.size(); }
  const Mesh& mesh() const { return mesh_; }

 private:
  struct Node {
    Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
    std::int32_t first = 0;  // first triangle (leaf) or right child (inner)
    std::int32_t count = 0;  // triangles in a leaf, 0 for an inner node (left child = this + 1)
  };
  struct Tri {
    Eigen::Vector3f v0, e1, e2;
  };
  int build(int first, int count, std::vector<Eigen::Vector3f>& centroids,
            std::vector<Eigen::Vector3f>& lo, std::vector<Eigen::Vector3f>& hi);

  Mesh mesh_;
  std::vector<Node> nodes_;
  std::vector<Tri> tris_;          // in leaf order
  std::vector<std::int32_t> ids_;  // leaf order -> mesh triangle
};

}  // namespace palpate::hw

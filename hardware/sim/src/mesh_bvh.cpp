#include "palpate/hardware/sim/mesh_bvh.h"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>

#include "palpate/core/error.h"

namespace palpate::hw {
namespace {

constexpr int kLeafSize = 4;
constexpr int kBins = 12;

float area(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector3f d = (hi - lo).cwiseMax(0.0f);
  return 2.0f * (d.x() * d.y() + d.y() * d.z() + d.z() * d.x());
}

// Slab test; returns the entry distance or +inf.
inline float hitBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3f& o,
                    const Eigen::Vector3f& inv, float t_min, float t_max) {
  float t0 = t_min, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    float n = (lo[a] - o[a]) * inv[a], f = (hi[a] - o[a]) * inv[a];
    if (n > f) std::swap(n, f);
    t0 = n > t0 ? n : t0;
    t1 = f < t1 ? f : t1;
    if (t0 > t1) return std::numeric_limits<float>::infinity();
  }
  return t0;
}

}  // namespace

MeshBvh::MeshBvh(const Mesh& mesh) : mesh_(mesh) {
  const int n = static_cast<int>(mesh_.triangles.size());
  if (n == 0) throw Error("MeshBvh: the mesh has no triangles; load a mesh with faces (PLY/OBJ)");
  const int nv = static_cast<int>(mesh_.vertices.size());
  std::vector<Eigen::Vector3f> centroids(n), lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= nv) {
        throw Error("MeshBvh: triangle " + std::to_string(i) + " has vertex index " +
                    std::to_string(t[k]) + " outside [0, " + std::to_string(nv) + ")");
      }
    }
    const auto &a = mesh_.vertices[t[0]], &b = mesh_.vertices[t[1]], &c = mesh_.vertices[t[2]];
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) {
      throw Error("MeshBvh: triangle " + std::to_string(i) + " has a non-finite vertex");
    }
    lo[i] = a.cwiseMin(b).cwiseMin(c);
    hi[i] = a.cwiseMax(b).cwiseMax(c);
    centroids[i] = (a + b + c) / 3.0f;
  }
  ids_.resize(n);
  std::iota(ids_.begin(), ids_.end(), 0);
  nodes_.reserve(2 * n / kLeafSize + 2);
  build(0, n, centroids, lo, hi);
  tris_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[ids_[i]];
    tris_[i] = {mesh_.vertices[t[0]], mesh_.vertices[t[1]] - mesh_.vertices[t[0]],
                mesh_.vertices[t[2]] - mesh_.vertices[t[0]]};
  }
}

int MeshBvh::build(int first, int count, std::vector<Eigen::Vector3f>& centroids,
                   std::vector<Eigen::Vector3f>& lo, std::vector<Eigen::Vector3f>& hi) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Node node;
  node.min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  node.max = -node.min;
  Eigen::Vector3f cmin = node.min, cmax = node.max;
  for (int i = first; i < first + count; ++i) {
    const int id = ids_[i];
    node.min = node.min.cwiseMin(lo[id]);
    node.max = node.max.cwiseMax(hi[id]);
    cmin = cmin.cwiseMin(centroids[id]);
    cmax = cmax.cwiseMax(centroids[id]);
  }
  int axis = 0, split_bin = -1;
  float best = std::numeric_limits<float>::max();
  if (count > kLeafSize) {
    // Binned surface area heuristic over the three axes.
    for (int a = 0; a < 3; ++a) {
      const float extent = cmax[a] - cmin[a];
      if (extent <= 0) continue;
      std::array<int, kBins> n{};
      std::array<Eigen::Vector3f, kBins> blo, bhi;
      blo.fill(Eigen::Vector3f::Constant(std::numeric_limits<float>::max()));
      bhi.fill(Eigen::Vector3f::Constant(-std::numeric_limits<float>::max()));
      for (int i = first; i < first + count; ++i) {
        const int id = ids_[i];
        const int b =
            std::min(kBins - 1, static_cast<int>(kBins * (centroids[id][a] - cmin[a]) / extent));
        ++n[b];
        blo[b] = blo[b].cwiseMin(lo[id]);
        bhi[b] = bhi[b].cwiseMax(hi[id]);
      }
      for (int s = 0; s < kBins - 1; ++s) {
        Eigen::Vector3f l0 = blo[0], l1 = bhi[0], r0 = blo[kBins - 1], r1 = bhi[kBins - 1];
        int nl = 0, nr = 0;
        for (int b = 0; b <= s; ++b) {
          nl += n[b];
          l0 = l0.cwiseMin(blo[b]);
          l1 = l1.cwiseMax(bhi[b]);
        }
        for (int b = s + 1; b < kBins; ++b) {
          nr += n[b];
          r0 = r0.cwiseMin(blo[b]);
          r1 = r1.cwiseMax(bhi[b]);
        }
        if (nl == 0 || nr == 0) continue;
        const float cost = nl * area(l0, l1) + nr * area(r0, r1);
        if (cost < best) {
          best = cost;
          axis = a;
          split_bin = s;
        }
      }
    }
  }
  if (split_bin < 0) {
    node.first = first;
    node.count = count;
    nodes_[index] = node;
    return index;
  }
  const float extent = cmax[axis] - cmin[axis];
  auto mid_it =
      std::stable_partition(ids_.begin() + first, ids_.begin() + first + count, [&](int id) {
        const int b = std::min(
            kBins - 1, static_cast<int>(kBins * (centroids[id][axis] - cmin[axis]) / extent));
        return b <= split_bin;
      });
  const int left_count = static_cast<int>(mid_it - (ids_.begin() + first));
  build(first, left_count, centroids, lo, hi);
  node.first = build(first + left_count, count - left_count, centroids, lo, hi);
  node.count = 0;
  nodes_[index] = node;
  return index;
}

bool MeshBvh::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                        float t_max, Hit& hit) const {
  const Eigen::Vector3f inv(1.0f / d.x(), 1.0f / d.y(), 1.0f / d.z());
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  bool found = false;
  float closest = t_max;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (hitBox(node.min, node.max, o, inv, t_min, closest) ==
        std::numeric_limits<float>::infinity())
      continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        // Moller-Trumbore.
        const Tri& t = tris_[i];
        const Eigen::Vector3f p = d.cross(t.e2);
        const float det = t.e1.dot(p);
        if (std::abs(det) < 1e-12f) continue;
        const float inv_det = 1.0f / det;
        const Eigen::Vector3f s = o - t.v0;
        const float u = s.dot(p) * inv_det;
        if (u < 0 || u > 1) continue;
        const Eigen::Vector3f q = s.cross(t.e1);
        const float v = d.dot(q) * inv_det;
        if (v < 0 || u + v > 1) continue;
        const float tt = t.e2.dot(q) * inv_det;
        if (tt > t_min && tt < closest) {
          closest = tt;
          hit.t = tt;
          hit.triangle = ids_[i];
          hit.u = u;
          hit.v = v;
          found = true;
        }
      }
      continue;
    }
    // Inner node: push the far child first so the near one is popped next.
    const int left = static_cast<int>(&node - nodes_.data()) + 1, right = node.first;
    const float tl = hitBox(nodes_[left].min, nodes_[left].max, o, inv, t_min, closest);
    const float tr = hitBox(nodes_[right].min, nodes_[right].max, o, inv, t_min, closest);
    const float inf = std::numeric_limits<float>::infinity();
    if (tl != inf && tr != inf) {
      if (tl < tr) {
        stack[top++] = right;
        stack[top++] = left;
      } else {
        stack[top++] = left;
        stack[top++] = right;
      }
    } else if (tl != inf) {
      stack[top++] = left;
    } else if (tr != inf) {
      stack[top++] = right;
    }
    PALPATE_CHECK(top < 126, "MeshBvh: traversal stack overflow (tree too deep)");
  }
  return found;
}

Eigen::Vector3f MeshBvh::point(const Hit& h) const {
  const Eigen::Vector3i& t = mesh_.triangles[h.triangle];
  return (1 - h.u - h.v) * mesh_.vertices[t[0]] + h.u * mesh_.vertices[t[1]] +
         h.v * mesh_.vertices[t[2]];
}

Eigen::Vector3f MeshBvh::geometricNormal(int triangle) const {
  const Eigen::Vector3i& t = mesh_.triangles[triangle];
  const Eigen::Vector3f n = (mesh_.vertices[t[1]] - mesh_.vertices[t[0]])
                                .cross(mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
  const float len = n.norm();
  return len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
}

Eigen::Vector3f MeshBvh::normal(const Hit& h) const {
  if (mesh_.normals.size() != mesh_.vertices.size()) return geometricNormal(h.triangle);
  const Eigen::Vector3i& t = mesh_.triangles[h.triangle];
  const Eigen::Vector3f n =
      (1 - h.u - h.v) * mesh_.normals[t[0]] + h.u * mesh_.normals[t[1]] + h.v * mesh_.normals[t[2]];
  const float len = n.norm();
  return len > 1e-6f && n.allFinite() ? Eigen::Vector3f(n / len) : geometricNormal(h.triangle);
}

Eigen::Vector3f MeshBvh::color(const Hit& h, const Eigen::Vector3f& fallback) const {
  if (mesh_.colors.size() != mesh_.vertices.size()) return fallback;
  const Eigen::Vector3i& t = mesh_.triangles[h.triangle];
  return (1 - h.u - h.v) * mesh_.colors[t[0]].cast<float>() +
         h.u * mesh_.colors[t[1]].cast<float>() + h.v * mesh_.colors[t[2]].cast<float>();
}

}  // namespace palpate::hw

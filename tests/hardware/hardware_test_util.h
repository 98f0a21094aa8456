#pragma once

#include <memory>

#include "palpate/core/types.h"
#include "palpate/hardware/sim/mesh_bvh.h"

namespace palpate::hw::test {

// A closed box mesh with outward triangles, centred on (0, 0) in x-y, standing on z = 0.
inline Mesh boxMesh(double sx, double sy, double sz) {
  Mesh m;
  const float x = static_cast<float>(sx / 2), y = static_cast<float>(sy / 2);
  const float z = static_cast<float>(sz);
  m.vertices = {{-x, -y, 0}, {x, -y, 0}, {x, y, 0}, {-x, y, 0},
                {-x, -y, z}, {x, -y, z}, {x, y, z}, {-x, y, z}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

inline std::shared_ptr<const MeshBvh> boxBvh(double sx, double sy, double sz) {
  return std::make_shared<const MeshBvh>(boxMesh(sx, sy, sz));
}

}  // namespace palpate::hw::test

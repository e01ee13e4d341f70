#pragma once

#include <utility>

#include "assets/mesh.h"

namespace gd::testing {

// The axis-aligned box [lo, hi] as 12 triangles wound outward.
inline assets::TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  assets::TriangleMesh mesh;
  mesh.name = "box";
  mesh.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.col(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()),
        (i & 4 ? hi.z() : lo.z());
  }
  mesh.faces.resize(3, 12);
  mesh.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 3, 7, 4, 6, 3, 7,            //
      3, 1, 7, 6, 5, 4, 7, 6, 6, 2, 7, 5;
  const Eigen::Vector3d centre = (lo + hi) / 2;
  for (int f = 0; f < 12; ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)),
                          b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    if ((b - a).cross(c - a).dot(a - centre) < 0) std::swap(mesh.faces(1, f), mesh.faces(2, f));
  }
  return mesh;
}

}  // namespace gd::testing

#include "retarget/object_geometry.h"

#include <limits>

namespace gd::retarget {

using Eigen::Vector3d;

ConvexObject::ConvexObject(const std::vector<assets::TriangleMesh>& pieces_O,
                           const std::vector<std::string>& labels)
    : labels_(labels) {
  if (labels_.size() != pieces_O.size()) labels_.assign(pieces_O.size(), "object");
  for (const assets::TriangleMesh& mesh : pieces_O) {
    Piece piece;
    piece.mesh = mesh;
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vector3d a = mesh.vertices.col(mesh.faces(0, f)),
                     b = mesh.vertices.col(mesh.faces(1, f)),
                     c = mesh.vertices.col(mesh.faces(2, f));
      const Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-14) continue;
      piece.normals.push_back(n.normalized());
      piece.offsets.push_back(piece.normals.back().dot(a));
    }
    pieces_.push_back(std::move(piece));
  }
}

namespace {
// Ericson, Real-Time Collision Detection, §5.1.5: the closest point of a triangle.
Vector3d ClosestOnTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                           const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}
}  // namespace

Vector3d ConvexObject::ClosestOnPart(const Vector3d& p, const std::string& part,
                                     double* distance) const {
  double best = std::numeric_limits<double>::infinity();
  Vector3d closest = p;
  for (size_t i = 0; i < pieces_.size(); ++i) {
    if (!part.empty() && labels_[i] != part) continue;
    const assets::TriangleMesh& m = pieces_[i].mesh;
    for (int f = 0; f < m.num_faces(); ++f) {
      const Vector3d q =
          ClosestOnTriangle(p, m.vertices.col(m.faces(0, f)), m.vertices.col(m.faces(1, f)),
                            m.vertices.col(m.faces(2, f)));
      const double d = (q - p).squaredNorm();
      if (d < best) {
        best = d;
        closest = q;
      }
    }
  }
  if (distance) *distance = std::sqrt(best);
  return closest;
}

std::vector<ConvexObject::Crossing> ConvexObject::Cross(const Vector3d& p,
                                                        const Vector3d& a) const {
  std::vector<Crossing> out;
  for (size_t i = 0; i < pieces_.size(); ++i) {
    const Piece& piece = pieces_[i];
    Crossing c;
    c.piece = static_cast<int>(i);
    c.enter = -std::numeric_limits<double>::infinity();
    c.exit = std::numeric_limits<double>::infinity();
    bool misses = piece.normals.empty();
    for (size_t f = 0; f < piece.normals.size() && !misses; ++f) {
      const double na = piece.normals[f].dot(a);
      const double s = piece.offsets[f] - piece.normals[f].dot(p);  // inside where λ na <= s
      if (std::abs(na) < 1e-12) {
        if (s < 0) misses = true;
        continue;
      }
      const double lambda = s / na;
      if (na < 0 && lambda > c.enter) {
        c.enter = lambda;
        c.enter_normal = piece.normals[f];
      } else if (na > 0 && lambda < c.exit) {
        c.exit = lambda;
        c.exit_normal = piece.normals[f];
      }
    }
    if (!misses && c.enter < c.exit && std::isfinite(c.enter) && std::isfinite(c.exit))
      out.push_back(c);
  }
  return out;
}

}  // namespace gd::retarget

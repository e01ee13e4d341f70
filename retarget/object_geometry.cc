#include "retarget/object_geometry.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "assets/error.h"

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

ObservedPieces ObservePieces(const ObservedGeometryOptions& options,
                             const assets::Observation& observation,
                             const std::vector<std::vector<uint8_t>>& part_masks) {
  const std::vector<const assets::Observation*> views = observation.Views();
  if (!part_masks.empty() && part_masks.size() != views.size())
    throw InputError(fmt::format("part masks: expected one per view ({}), found {}", views.size(),
                                 part_masks.size()));
  ObservedPieces out;
  const int n = std::max(1, options.cell_px);
  for (size_t view_index = 0; view_index < views.size(); ++view_index) {
    const assets::Observation& view = *views[view_index];
    const assets::CameraIntrinsics& k = view.camera;
    const std::vector<uint8_t>* part_mask = part_masks.empty() ? nullptr : &part_masks[view_index];
    if (part_mask && part_mask->size() != static_cast<size_t>(k.width) * k.height)
      throw InputError(fmt::format("part mask of view {}: expected {}×{} pixels, found {}",
                                   view_index, k.width, k.height, part_mask->size()));
    for (int v0 = 0; v0 < k.height; v0 += n) {
      for (int u0 = 0; u0 < k.width; u0 += n) {
        const int u1 = std::min(u0 + n, k.width), v1 = std::min(v0 + n, k.height);
        double near = std::numeric_limits<double>::infinity(), far = 0;
        int count = 0, on_part = 0;
        for (int v = v0; v < v1; ++v)
          for (int u = u0; u < u1; ++u) {
            const double z = view.DepthAt(u, v);
            if (z <= 0 || !view.MaskAt(u, v)) continue;
            near = std::min(near, z);
            far = std::max(far, z);
            ++count;
            if (part_mask && (*part_mask)[static_cast<size_t>(v) * k.width + u]) ++on_part;
          }
        if (count < options.min_pixels) continue;
        far = std::min(far, near + options.max_span) + options.thickness;
        // The cell's corners: pixel (u, v) covers [u − ½, u + ½] (BackProject's centres).
        const double cu[] = {u0 - 0.5, u1 - 0.5, u1 - 0.5, u0 - 0.5};
        const double cv[] = {v0 - 0.5, v0 - 0.5, v1 - 0.5, v1 - 0.5};
        assets::TriangleMesh piece;
        piece.name = fmt::format("observed_{}_{}_{}", view_index, u0 / n, v0 / n);
        piece.vertices.resize(3, 8);
        for (int c = 0; c < 4; ++c) {
          for (int layer = 0; layer < 2; ++layer) {
            const double z = layer == 0 ? near : far;
            const Vector3d p_C((cu[c] - k.cx) / k.fx * z, (cv[c] - k.cy) / k.fy * z, z);
            piece.vertices.col(4 * layer + c) = view.X_WC * p_C;
          }
        }
        // Front, back and four sides, wound outward (checked against the centre).
        const int quads[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                                 {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};
        const Vector3d centre = piece.vertices.rowwise().mean();
        piece.faces.resize(3, 12);
        for (int q = 0; q < 6; ++q) {
          for (int t = 0; t < 2; ++t) {
            Eigen::Vector3i f(quads[q][0], quads[q][1 + t], quads[q][2 + t]);
            const Vector3d a = piece.vertices.col(f[0]), b = piece.vertices.col(f[1]),
                           c = piece.vertices.col(f[2]);
            if ((b - a).cross(c - a).dot((a + b + c) / 3 - centre) < 0) std::swap(f[1], f[2]);
            piece.faces.col(2 * q + t) = f;
          }
        }
        out.pieces_W.push_back(std::move(piece));
        out.on_part_mask.push_back(2 * on_part > count);
      }
    }
  }
  return out;
}

std::vector<std::string> LabelByTouch(const std::vector<assets::TriangleMesh>& pieces,
                                      const std::vector<Eigen::Vector3d>& points,
                                      const std::string& part, double distance) {
  std::vector<std::string> labels(pieces.size(), "");
  for (size_t i = 0; i < pieces.size(); ++i) {
    const ConvexObject one({pieces[i]}, {""});
    for (const Vector3d& p : points) {
      double d = 0;
      one.ClosestOnPart(p, "", &d);
      if (d <= distance) labels[i] = part;
    }
  }
  return labels;
}

}  // namespace gd::retarget

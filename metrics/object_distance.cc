#include "metrics/object_distance.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gd::metrics {
namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

struct Piece {
  Eigen::AlignedBox3d box;
  std::vector<Eigen::Vector4d> planes;  // n·p + c <= 0 inside, n unit and outward
};

Piece MakePiece(const assets::TriangleMesh& mesh) {
  Piece piece;
  piece.box = mesh.Bounds();
  const Eigen::Vector3d centroid = mesh.vertices.rowwise().mean();
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)),
                          b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-15) continue;  // degenerate sliver
    n.normalize();
    // Orient outward from the centroid: windings in the wild are not reliable.
    if (n.dot(centroid - a) > 0) n = -n;
    piece.planes.emplace_back(n.x(), n.y(), n.z(), -n.dot(a));
  }
  return piece;
}

std::shared_ptr<Bvh> MakeBvh(const std::vector<Eigen::Vector3d>& points,
                             const std::vector<fcl::Triangle>& triangles) {
  auto bvh = std::make_shared<Bvh>();
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  bvh->addSubModel(points, triangles);
  bvh->endModel();
  return bvh;
}

Eigen::Isometry3d GeomPose(const mjData* d, int g) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2];
  X.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g);
  return X;
}

// Points on the unit sphere, evenly spread (Fibonacci lattice).
std::vector<Eigen::Vector3d> SpherePoints(int n) {
  std::vector<Eigen::Vector3d> points;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    points.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return points;
}

int Count(double area, double spacing) {
  return std::clamp(static_cast<int>(area / (spacing * spacing)), 8, 4000);
}

}  // namespace

struct ObjectDistance::Impl {
  std::vector<Piece> pieces;
  std::shared_ptr<Bvh> bvh;
  fcl::CollisionObjectd object{nullptr};
};

ObjectDistance::ObjectDistance(const std::vector<assets::TriangleMesh>& pieces_O)
    : impl_(std::make_unique<Impl>()) {
  std::vector<Eigen::Vector3d> points;
  std::vector<fcl::Triangle> triangles;
  for (const assets::TriangleMesh& mesh : pieces_O) {
    impl_->pieces.push_back(MakePiece(mesh));
    const int offset = static_cast<int>(points.size());
    for (int i = 0; i < mesh.num_vertices(); ++i) points.push_back(mesh.vertices.col(i));
    for (int f = 0; f < mesh.num_faces(); ++f) {
      triangles.emplace_back(offset + mesh.faces(0, f), offset + mesh.faces(1, f),
                             offset + mesh.faces(2, f));
    }
  }
  impl_->bvh = MakeBvh(points, triangles);
  impl_->object = fcl::CollisionObjectd(impl_->bvh, fcl::Transform3d::Identity());
  impl_->object.computeAABB();
}

ObjectDistance::~ObjectDistance() = default;
ObjectDistance::ObjectDistance(ObjectDistance&&) noexcept = default;
ObjectDistance& ObjectDistance::operator=(ObjectDistance&&) noexcept = default;

double ObjectDistance::Depth(const Eigen::Vector3d& p) const {
  double depth = 0;
  for (const Piece& piece : impl_->pieces) {
    if (!piece.box.contains(p)) continue;
    double max_plane = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector4d& plane : piece.planes) {
      max_plane = std::max(max_plane, plane.head<3>().dot(p) + plane[3]);
      if (max_plane > 0) break;
    }
    if (max_plane < 0) depth = std::max(depth, -max_plane);
  }
  return depth;
}

double ObjectDistance::SignedDistance(const Eigen::Vector3d& p) const {
  if (const double depth = Depth(p); depth > 0) return -depth;
  auto point = std::make_shared<fcl::Sphered>(1e-9);
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = p;
  fcl::CollisionObjectd probe(point, X);
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&impl_->object, &probe, request, result);
  return std::max(result.min_distance, 0.0);
}

namespace {

// The geom's shape in its own frame, for FCL; null for planes and height fields.
std::shared_ptr<fcl::CollisionGeometryd> FclShape(const mjModel* m, int g) {
  const double* s = m->geom_size + 3 * g;
  std::shared_ptr<fcl::CollisionGeometryd> shape;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      shape = std::make_shared<fcl::Sphered>(s[0]);
      break;
    case mjGEOM_CAPSULE:
      shape = std::make_shared<fcl::Capsuled>(s[0], 2 * s[1]);
      break;
    case mjGEOM_CYLINDER:
      shape = std::make_shared<fcl::Cylinderd>(s[0], 2 * s[1]);
      break;
    case mjGEOM_BOX:
      shape = std::make_shared<fcl::Boxd>(2 * s[0], 2 * s[1], 2 * s[2]);
      break;
    case mjGEOM_ELLIPSOID:
      shape = std::make_shared<fcl::Ellipsoidd>(s[0], s[1], s[2]);
      break;
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      std::vector<Eigen::Vector3d> points;
      std::vector<fcl::Triangle> triangles;
      for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
        const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
        points.emplace_back(p[0], p[1], p[2]);
      }
      for (int f = 0; f < m->mesh_facenum[id]; ++f) {
        const int* t = m->mesh_face + 3 * (m->mesh_faceadr[id] + f);
        triangles.emplace_back(t[0], t[1], t[2]);
      }
      shape = MakeBvh(points, triangles);
      break;
    }
    default:
      break;
  }
  return shape;
}

}  // namespace

double ObjectDistance::GapLowerBound(const mjModel* m, const Eigen::Isometry3d& X_OG, int g) const {
  if (m->geom_type[g] == mjGEOM_PLANE) return -std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  for (const Piece& piece : impl_->pieces)
    nearest = std::min(nearest, piece.box.exteriorDistance(X_OG.translation()));
  return nearest - m->geom_rbound[g];
}

ObjectDistance::Gap ObjectDistance::GeomGap(const mjModel* m, const mjData* d, int g,
                                            const Eigen::Isometry3d& X_OW, double beyond) const {
  const Eigen::Isometry3d X_OG = X_OW * GeomPose(d, g);
  if (const double bound = GapLowerBound(m, X_OG, g); bound > beyond) return {bound, {}, {}, -1};
  const std::shared_ptr<fcl::CollisionGeometryd> shape = FclShape(m, g);
  if (!shape) return {std::numeric_limits<double>::infinity(), {}, {}, -1};
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = X_OG.linear();
  X.translation() = X_OG.translation();
  fcl::CollisionObjectd probe(shape, X);
  fcl::DistanceRequestd request(true);
  fcl::DistanceResultd result;
  fcl::distance(&impl_->object, &probe, request, result);
  // The object is o1 of the query, so b1 is its triangle: FCL numbers a
  // BVH's primitives in the order they were added, which is pieces in order.
  // FCL 0.7.0 gives a BVH–primitive pair's nearest points each in its own
  // object's frame (measured: tests/metrics/object_distance_test.cc); the
  // object's is O. The probe's point is whichever reading lies the gap away.
  const Eigen::Vector3d p_object = result.nearest_points[0];
  const Eigen::Vector3d raw = result.nearest_points[1], mapped = X_OG * raw;
  const double gap_m = result.min_distance;
  const bool local =
      std::abs((mapped - p_object).norm() - gap_m) < std::abs((raw - p_object).norm() - gap_m);
  Gap gap{gap_m, local ? mapped : raw, p_object, static_cast<int>(result.b1)};
  if (gap.distance > 0 && Depth(X_OG.translation()) > 0) gap.distance = 0;  // wholly inside
  return gap;
}

int ObjectDistance::num_faces() const { return impl_->bvh->num_tris; }

std::vector<int> ObjectDistance::ContactsPerFace(const mjModel* m, const mjData* d,
                                                 const std::vector<int>& geoms,
                                                 const Eigen::Isometry3d& X_OW,
                                                 double max_distance) const {
  std::vector<int> counts(num_faces(), 0);
  for (int g : geoms) {
    const Gap gap = GeomGap(m, d, g, X_OW, max_distance);
    if (gap.face >= 0 && gap.distance <= max_distance) ++counts[gap.face];
  }
  return counts;
}

double ObjectDistance::GeomSignedDistance(const mjModel* m, const mjData* d, int g,
                                          const Eigen::Isometry3d& X_OW, double beyond) const {
  const Eigen::Isometry3d X_OG = X_OW * GeomPose(d, g);
  if (const double bound = GapLowerBound(m, X_OG, g); bound > beyond) return bound;
  const std::shared_ptr<fcl::CollisionGeometryd> shape = FclShape(m, g);
  if (!shape) return std::numeric_limits<double>::infinity();
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = X_OG.linear();
  X.translation() = X_OG.translation();
  fcl::CollisionObjectd probe(shape, X);
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&impl_->object, &probe, request, result);

  // Clear of every triangle, the geom is wholly outside or wholly inside; its
  // centre tells which. Otherwise it crosses the surface: find its depth.
  if (result.min_distance > 0 && Depth(X_OG.translation()) == 0) return result.min_distance;
  double depth = 0;
  for (const Eigen::Vector3d& p_W : SampleGeomSurface(m, d, g, 0.002))
    depth = std::max(depth, Depth(X_OW * p_W));
  return -depth;
}

double GeomPairDistance(const mjModel* m, const mjData* d, int g1, int g2) {
  const std::shared_ptr<fcl::CollisionGeometryd> a = FclShape(m, g1), b = FclShape(m, g2);
  if (!a || !b) return std::numeric_limits<double>::infinity();
  auto transform = [&](int g) {
    const Eigen::Isometry3d X = GeomPose(d, g);
    fcl::Transform3d T = fcl::Transform3d::Identity();
    T.linear() = X.linear();
    T.translation() = X.translation();
    return T;
  };
  fcl::CollisionObjectd oa(a, transform(g1)), ob(b, transform(g2));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&oa, &ob, request, result);
  return result.min_distance;
}

std::vector<Eigen::Vector3d> SampleGeomSurface(const mjModel* m, const mjData* d, int g,
                                               double spacing) {
  const Eigen::Isometry3d X_WG = GeomPose(d, g);
  const double* s = m->geom_size + 3 * g;
  std::vector<Eigen::Vector3d> local;
  const double pi = std::numbers::pi;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      for (const Eigen::Vector3d& u : SpherePoints(Count(4 * pi * s[0] * s[0], spacing)))
        local.push_back(s[0] * u);
      break;
    case mjGEOM_ELLIPSOID:
      for (const Eigen::Vector3d& u : SpherePoints(Count(4 * pi * s[0] * s[1], spacing)))
        local.push_back(u.cwiseProduct(Eigen::Vector3d(s[0], s[1], s[2])));
      break;
    case mjGEOM_CAPSULE: {
      // Two hemispheres (a sphere split at the equator, shifted) and the side.
      for (const Eigen::Vector3d& u : SpherePoints(Count(4 * pi * s[0] * s[0], spacing)))
        local.push_back(s[0] * u + Eigen::Vector3d(0, 0, u.z() >= 0 ? s[1] : -s[1]));
      [[fallthrough]];
    }
    case mjGEOM_CYLINDER: {
      const int around = std::max(8, static_cast<int>(2 * pi * s[0] / spacing));
      const int along = std::max(2, static_cast<int>(2 * s[1] / spacing) + 1);
      for (int i = 0; i < around; ++i)
        for (int k = 0; k < along; ++k) {
          const double a = 2 * pi * i / around, z = -s[1] + 2 * s[1] * k / (along - 1);
          local.emplace_back(s[0] * std::cos(a), s[0] * std::sin(a), z);
        }
      if (m->geom_type[g] == mjGEOM_CYLINDER) {
        for (const Eigen::Vector3d& u : SpherePoints(Count(pi * s[0] * s[0], spacing))) {
          const double r = s[0] * std::sqrt(std::max(0.0, 1 - u.z() * u.z()));
          local.emplace_back(r * u.x() / std::max(1e-12, std::hypot(u.x(), u.y())),
                             r * u.y() / std::max(1e-12, std::hypot(u.x(), u.y())),
                             u.z() >= 0 ? s[1] : -s[1]);
        }
      }
      break;
    }
    case mjGEOM_BOX: {
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int nu = std::max(2, static_cast<int>(2 * s[u] / spacing) + 1);
        const int nv = std::max(2, static_cast<int>(2 * s[v] / spacing) + 1);
        for (int side = -1; side <= 1; side += 2)
          for (int i = 0; i < nu; ++i)
            for (int k = 0; k < nv; ++k) {
              Eigen::Vector3d p;
              p[axis] = side * s[axis];
              p[u] = -s[u] + 2 * s[u] * i / (nu - 1);
              p[v] = -s[v] + 2 * s[v] * k / (nv - 1);
              local.push_back(p);
            }
      }
      break;
    }
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
        const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
        local.emplace_back(p[0], p[1], p[2]);
      }
      break;
    }
    default:
      break;
  }
  std::vector<Eigen::Vector3d> world;
  world.reserve(local.size());
  for (const Eigen::Vector3d& p : local) world.push_back(X_WG * p);
  return world;
}

}  // namespace gd::metrics

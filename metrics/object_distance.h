#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <vector>

#include "assets/mesh.h"

namespace gd::metrics {

// Signed distance to an object given as convex pieces (CoACD's decomposition,
// or the mini suite's), measured against the pieces' triangles with FCL: the
// distance outside, minus the penetration depth inside. Frame O, metres.
//
// Inside a piece the depth is exact for that piece (its nearest face plane);
// inside several overlapping pieces it is the largest of their depths, a lower
// bound of the depth below the union's surface.
class ObjectDistance {
 public:
  explicit ObjectDistance(const std::vector<assets::TriangleMesh>& pieces_O);
  ~ObjectDistance();
  ObjectDistance(ObjectDistance&&) noexcept;
  ObjectDistance& operator=(ObjectDistance&&) noexcept;

  // > 0 outside (distance to the nearest triangle), < 0 inside (-depth).
  double SignedDistance(const Eigen::Vector3d& p_O) const;

  // Penetration depth of a point (0 outside).
  double Depth(const Eigen::Vector3d& p_O) const;

  // Signed distance of a MuJoCo geom's surface (sphere, capsule, box,
  // cylinder, ellipsoid, mesh) at its pose in `d`: > 0 is the gap, < 0 the
  // deepest penetration. X_OW maps world to object coordinates. A geom whose
  // bounding sphere is farther than `beyond` (m) from every piece's bounding
  // box gets that lower bound of its gap (> beyond) instead of the exact
  // distance: callers that only ask "nearer than beyond?" skip FCL's query.
  double GeomSignedDistance(const mjModel* m, const mjData* d, int geom,
                            const Eigen::Isometry3d& X_OW,
                            double beyond = std::numeric_limits<double>::infinity()) const;

  // For a geom clear of the object: the gap and the nearest points, in O.
  struct Gap {
    double distance = 0;  // m, <= 0 when the geom touches or penetrates (points then undefined)
    Eigen::Vector3d p_geom = Eigen::Vector3d::Zero(), p_object = Eigen::Vector3d::Zero();
    // The object's triangle nearest the geom, indexed over the pieces in
    // order (piece 0's faces first: the order of per-face part labels); for a
    // geom crossing the surface, one of the triangles it crosses. -1 for
    // geom types FCL does not take.
    int face = -1;
  };
  // `beyond` as for GeomSignedDistance: past it, distance is a lower bound and face -1.
  Gap GeomGap(const mjModel* m, const mjData* d, int geom, const Eigen::Isometry3d& X_OW,
              double beyond = std::numeric_limits<double>::infinity()) const;

  // Triangles over all pieces, the length of ContactsPerFace's result.
  int num_faces() const;

  // The per-face counterpart of SuccessResult::contacts_per_piece: for each
  // triangle, how many of `geoms` (a scene's hand geoms) lie within
  // `max_distance` (m) of the object with that triangle nearest; each such
  // geom counts once. Feeds PartIdentification with per-face labels.
  std::vector<int> ContactsPerFace(const mjModel* m, const mjData* d, const std::vector<int>& geoms,
                                   const Eigen::Isometry3d& X_OW, double max_distance) const;

 private:
  // A lower bound of the gap of geom g at X_OG (its bounding sphere against
  // the pieces' boxes); -inf for a plane, which has no bounding sphere.
  double GapLowerBound(const mjModel* m, const Eigen::Isometry3d& X_OG, int g) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The distance (m) between two geoms at their poses in `d` (<= 0 when they
// touch or overlap), with FCL; +inf for geom types FCL does not take.
double GeomPairDistance(const mjModel* m, const mjData* d, int geom1, int geom2);

// Points on a geom's surface in the world frame, about `spacing` metres apart.
std::vector<Eigen::Vector3d> SampleGeomSurface(const mjModel* m, const mjData* d, int geom,
                                               double spacing);

}  // namespace gd::metrics

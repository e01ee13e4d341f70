#include "metrics/cloud_grasp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "assets/error.h"

namespace gd::metrics {
namespace {

using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

std::string GeomName(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  return name ? std::string(name) : fmt::format("geom{}", geom);
}

// A geom's pose in the world, from `d`.
struct GeomFrame {
  Eigen::Vector3d p_W;
  Eigen::Matrix3d R_W;
  GeomFrame(const mjData* d, int geom)
      : p_W(d->geom_xpos[3 * geom], d->geom_xpos[3 * geom + 1], d->geom_xpos[3 * geom + 2]),
        R_W(Eigen::Map<const RowMajor3d>(d->geom_xmat + 9 * geom)) {}
  Eigen::Vector3d ToGeom(const Eigen::Vector3d& p) const { return R_W.transpose() * (p - p_W); }
};

void RequireSolid(const mjModel* m, int geom) {
  const int type = m->geom_type[geom];
  if (type == mjGEOM_PLANE || type == mjGEOM_HFIELD) {
    throw InputError(fmt::format(
        "cloud grasp: hand geom '{}' is a plane or height field, which has no solid to measure",
        GeomName(m, geom)));
  }
}

// The box documented in the header, in the geom frame.
struct GeomBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

GeomBox BoxOf(const mjModel* m, int geom) {
  RequireSolid(m, geom);
  const mjtNum* s = m->geom_size + 3 * geom;
  GeomBox box;
  switch (m->geom_type[geom]) {
    case mjGEOM_SPHERE:
      box.half.setConstant(s[0]);
      break;
    case mjGEOM_CAPSULE:
      box.half << s[0], s[0], s[1] + s[0];
      break;
    case mjGEOM_CYLINDER:
      box.half << s[0], s[0], s[1];
      break;
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[geom];
      const Eigen::Map<const Eigen::Matrix3Xf> vertices(m->mesh_vert + 3 * m->mesh_vertadr[mesh], 3,
                                                        m->mesh_vertnum[mesh]);
      const Eigen::Vector3d lo = vertices.rowwise().minCoeff().cast<double>();
      const Eigen::Vector3d hi = vertices.rowwise().maxCoeff().cast<double>();
      box.centre = (lo + hi) / 2;
      box.half = (hi - lo) / 2;
      break;
    }
    default:  // box, ellipsoid: their sizes are the half sizes
      box.half << s[0], s[1], s[2];
  }
  return box;
}

double BoxDistance(const GeomBox& box, const Eigen::Vector3d& q) {
  return ((q - box.centre).cwiseAbs() - box.half).cwiseMax(0).norm();
}

// A hand geom as a solid with a signed distance in its own frame.
class Solid {
 public:
  Solid(const mjModel* m, int geom) : geom_(geom), type_(m->geom_type[geom]) {
    RequireSolid(m, geom);
    size_ << m->geom_size[3 * geom], m->geom_size[3 * geom + 1], m->geom_size[3 * geom + 2];
    if (type_ == mjGEOM_MESH) MakeHullPlanes(m);
  }

  int geom() const { return geom_; }

  // < 0 inside (minus the depth), > 0 outside; q in the geom frame.
  double SignedDistance(const Eigen::Vector3d& q) const {
    switch (type_) {
      case mjGEOM_SPHERE:
        return q.norm() - size_[0];
      case mjGEOM_CAPSULE: {
        const Eigen::Vector3d axis_point(0, 0, std::clamp(q.z(), -size_[1], size_[1]));
        return (q - axis_point).norm() - size_[0];
      }
      case mjGEOM_CYLINDER: {
        const double radial = std::hypot(q.x(), q.y()) - size_[0];
        const double axial = std::abs(q.z()) - size_[1];
        return std::min(std::max(radial, axial), 0.0) +
               std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
      }
      case mjGEOM_ELLIPSOID: {
        // The level set k0 - 1 over its gradient's length: exact sign, and
        // exact depth on a sphere and along the shortest semi-axis.
        const double k0 = q.cwiseQuotient(size_).norm();
        const double k1 = q.cwiseQuotient(size_.cwiseProduct(size_)).norm();
        return k1 > 0 ? k0 * (k0 - 1) / k1 : -size_.minCoeff();
      }
      case mjGEOM_MESH: {
        // Inside a convex polytope the nearest surface point lies on the
        // nearest face plane; outside, this is a lower bound of the gap.
        double distance = -std::numeric_limits<double>::infinity();
        for (const Eigen::Vector4d& plane : planes_)
          distance = std::max(distance, plane.head<3>().dot(q) + plane[3]);
        return distance;
      }
      default: {  // box
        const Eigen::Vector3d excess = q.cwiseAbs() - size_;
        return std::min(excess.maxCoeff(), 0.0) + excess.cwiseMax(0).norm();
      }
    }
  }

 private:
  // MuJoCo collides a mesh through its convex hull, kept in mesh_graph as
  // (numvert, numface, vert_edgeadr[numvert], vert_globalid[numvert],
  // edge_localid[numvert + 3 numface], face_globalid[3 numface]); without a
  // graph the mesh's own faces stand in, which is the same for a convex mesh.
  void MakeHullPlanes(const mjModel* m) {
    const int mesh = m->geom_dataid[geom_];
    const float* vertices = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
    const int* faces = m->mesh_face + 3 * m->mesh_faceadr[mesh];
    int num_faces = m->mesh_facenum[mesh];
    if (m->mesh_graphadr[mesh] >= 0) {
      const int* graph = m->mesh_graph + m->mesh_graphadr[mesh];
      const int num_hull_vertices = graph[0];
      num_faces = graph[1];
      faces = graph + 2 + 3 * num_hull_vertices + 3 * num_faces;
    }
    auto vertex = [&](int i) {
      return Eigen::Vector3d(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]);
    };
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3 * num_faces; ++k) centroid += vertex(faces[k]);
    centroid /= 3.0 * num_faces;
    for (int f = 0; f < num_faces; ++f) {
      const Eigen::Vector3d a = vertex(faces[3 * f]), b = vertex(faces[3 * f + 1]),
                            c = vertex(faces[3 * f + 2]);
      Eigen::Vector3d normal = (b - a).cross(c - a);
      if (normal.norm() == 0) continue;  // a sliver: its neighbours carry the plane
      normal.normalize();
      // Hull faces need not be wound consistently; the centroid is inside.
      if (normal.dot(a - centroid) < 0) normal = -normal;
      planes_.emplace_back(normal.x(), normal.y(), normal.z(), -normal.dot(a));
    }
  }

  int geom_;
  int type_;
  Eigen::Vector3d size_;
  std::vector<Eigen::Vector4d> planes_;  // mesh: outward unit normal n and offset, n·q + offset
};

Eigen::Vector3d FingertipPoint(const mjData* d, int body, const assets::Fingertip& tip) {
  const Eigen::Vector3d p_WB(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  return p_WB + Eigen::Map<const RowMajor3d>(d->xmat + 9 * body) * tip.p_BT;
}

// The pad rule of the header: the fingertip body's colliding geom nearest to the tip point.
int PadOf(const mjModel* m, const mjData* d, const assets::CompiledScene& scene,
          const assets::HandModel& hand, size_t finger) {
  const int body = scene.layout.fingertip_body[finger];
  const Eigen::Vector3d p_WT = FingertipPoint(d, body, hand.fingertips[finger]);
  int pad = -1;
  double best_box = 0, best_centre = 0;
  for (int g : scene.layout.hand_geoms) {
    if (m->geom_bodyid[g] != body) continue;
    const GeomBox box = BoxOf(m, g);
    const Eigen::Vector3d q = GeomFrame(d, g).ToGeom(p_WT);
    const double to_box = BoxDistance(box, q), to_centre = (q - box.centre).norm();
    if (pad < 0 || to_box < best_box || (to_box == best_box && to_centre < best_centre)) {
      pad = g;
      best_box = to_box;
      best_centre = to_centre;
    }
  }
  if (pad < 0) {
    throw InputError(
        fmt::format("cloud grasp: fingertip '{}' is on body '{}', which has no "
                    "colliding geom to serve as its pad",
                    hand.fingertips[finger].finger, hand.fingertips[finger].body));
  }
  return pad;
}

Eigen::Vector3d BoxCentre(const mjModel* m, const mjData* d, int geom) {
  const GeomFrame frame(d, geom);
  return frame.p_W + frame.R_W * BoxOf(m, geom).centre;
}

// A pad's lateral extent across the closing axis u: two of its box axes (in
// the world) with their half sizes grown by the margin.
struct PadExtent {
  Eigen::Vector3d axes_W[2];
  double half[2];
};

PadExtent ExtentOf(const mjModel* m, const mjData* d, int pad, const Eigen::Vector3d& u,
                   double margin) {
  const GeomBox box = BoxOf(m, pad);
  const GeomFrame frame(d, pad);
  int closing = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(frame.R_W.col(i).dot(u)) > std::abs(frame.R_W.col(closing).dot(u))) closing = i;
  }
  PadExtent extent;
  for (int k = 0; k < 2; ++k) {
    const int axis = (closing + 1 + k) % 3;
    extent.axes_W[k] = frame.R_W.col(axis);
    extent.half[k] = box.half[axis] + margin;
  }
  return extent;
}

void BetweenPads(const CloudGraspOptions& options, const assets::CompiledScene& scene,
                 const assets::HandModel& hand, const mjData* d, const Eigen::Matrix3Xd& points_W,
                 CloudGraspResult& result) {
  const mjModel* m = scene.model.get();
  if (hand.fingertips.size() != 2) {
    throw InputError(fmt::format(
        "cloud grasp: the between-pads rule needs a hand with exactly two fingertips; '{}' has {}",
        hand.name, hand.fingertips.size()));
  }
  result.pad_geoms = {PadOf(m, d, scene, hand, 0), PadOf(m, d, scene, hand, 1)};
  const Eigen::Vector3d a = BoxCentre(m, d, result.pad_geoms[0]),
                        b = BoxCentre(m, d, result.pad_geoms[1]);
  const double gap = (b - a).norm();
  if (gap < 1e-9) {
    throw InputError(fmt::format(
        "cloud grasp: fingertips '{}' and '{}' have no distinct pads (geoms '{}' and '{}', {} m "
        "apart)",
        hand.fingertips[0].finger, hand.fingertips[1].finger, GeomName(m, result.pad_geoms[0]),
        GeomName(m, result.pad_geoms[1]), gap));
  }
  const Eigen::Vector3d u = (b - a) / gap;
  const PadExtent pads[2] = {ExtentOf(m, d, result.pad_geoms[0], u, options.pad_margin),
                             ExtentOf(m, d, result.pad_geoms[1], u, options.pad_margin)};
  for (Eigen::Index i = 0; i < points_W.cols(); ++i) {
    const Eigen::Vector3d offset = points_W.col(i) - a;
    const double along = offset.dot(u);
    if (along <= 0 || along >= gap) continue;
    const Eigen::Vector3d across = offset - along * u;
    bool inside = true;
    for (const PadExtent& pad : pads) {
      for (int k = 0; k < 2; ++k) inside &= std::abs(across.dot(pad.axes_W[k])) <= pad.half[k];
    }
    result.contacts_per_point[i] = inside ? 1 : 0;
  }
}

void NearFingertips(const CloudGraspOptions& options, const assets::CompiledScene& scene,
                    const assets::HandModel& hand, const mjData* d,
                    const Eigen::Matrix3Xd& points_W, CloudGraspResult& result) {
  for (size_t f = 0; f < hand.fingertips.size(); ++f) {
    const Eigen::Vector3d p_WT =
        FingertipPoint(d, scene.layout.fingertip_body[f], hand.fingertips[f]);
    for (Eigen::Index i = 0; i < points_W.cols(); ++i) {
      if ((points_W.col(i) - p_WT).norm() <= options.fingertip_distance)
        ++result.contacts_per_point[i];
    }
  }
}

void Collisions(const CloudGraspOptions& options, const assets::CompiledScene& scene,
                const mjData* d, const Eigen::Matrix3Xd& points_W, CloudGraspResult& result) {
  const mjModel* m = scene.model.get();
  std::vector<bool> colliding(points_W.cols(), false);
  for (int g : scene.layout.hand_geoms) {
    const Solid solid(m, g);
    const GeomFrame frame(d, g);
    // The bounding sphere rejects most points before the exact test.
    const double reach = m->geom_rbound[g] + std::max(options.collision_margin, 0.0);
    int count = 0;
    for (Eigen::Index i = 0; i < points_W.cols(); ++i) {
      if ((points_W.col(i) - frame.p_W).squaredNorm() > reach * reach) continue;
      const double distance = solid.SignedDistance(frame.ToGeom(points_W.col(i)));
      if (distance >= options.collision_margin) continue;
      ++count;
      colliding[i] = true;
      result.depth_per_point[i] = std::max(result.depth_per_point[i], -distance);
    }
    if (count > 0) result.colliding_per_geom[GeomName(m, g)] += count;
  }
  result.n_colliding = static_cast<int>(std::count(colliding.begin(), colliding.end(), true));
  for (double depth : result.depth_per_point)
    result.penetration_max = std::max(result.penetration_max, depth);
}

}  // namespace

CloudGraspResult EvaluateCloudGrasp(const CloudGraspOptions& options,
                                    const assets::CompiledScene& scene,
                                    const assets::HandModel& hand, const mjData* d,
                                    const Eigen::Matrix3Xd& points_O,
                                    const Eigen::Isometry3d& X_WO) {
  if (scene.layout.fingertip_body.size() != hand.fingertips.size()) {
    throw InputError(
        fmt::format("cloud grasp: the scene was compiled for {} fingertips, hand '{}' has {}",
                    scene.layout.fingertip_body.size(), hand.name, hand.fingertips.size()));
  }
  const Eigen::Matrix3Xd points_W = X_WO * points_O;
  const Eigen::Index n = points_W.cols();
  CloudGraspResult result;
  result.contacts_per_point.assign(n, 0);
  result.depth_per_point.assign(n, 0.0);

  result.rule = options.rule;
  if (options.rule == CloudContactRule::kAuto) {
    const bool jaw = hand.fingertips.size() == 2;
    result.rule = jaw ? CloudContactRule::kBetweenPads : CloudContactRule::kNearFingertips;
    if (!jaw) {
      result.reason = fmt::format(
          "hand '{}' has {} fingertips, not two pads: contacts are fingertips within {} m",
          hand.name, hand.fingertips.size(), options.fingertip_distance);
    }
  }
  if (result.rule == CloudContactRule::kBetweenPads) {
    BetweenPads(options, scene, hand, d, points_W, result);
  } else {
    NearFingertips(options, scene, hand, d, points_W, result);
  }
  result.n_contact_points =
      static_cast<int>(std::count_if(result.contacts_per_point.begin(),
                                     result.contacts_per_point.end(), [](int c) { return c > 0; }));
  if (result.n_contact_points == 0) {
    if (!result.reason.empty()) result.reason += "; ";
    result.reason += result.rule == CloudContactRule::kBetweenPads
                         ? "no point lies between the pads"
                         : "no point lies near a fingertip";
  }
  Collisions(options, scene, d, points_W, result);
  return result;
}

}  // namespace gd::metrics

#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "assets/hand_model.h"
#include "assets/scene.h"

namespace gd::metrics {

// A hand posed against a point cloud (TaskGrasp objects have no meshes): which
// points the hand would grip, for Part Identification, and which it sits in.
//
// Where the hand grips, by rule:
//  - between the pads (two-fingered hands): the pad of each finger is the
//    colliding geom of its fingertip body nearest to the fingertip point
//    (distance to the geom's box below, ties to the nearer box centre). With
//    u the unit vector from the first pad's centre to the second's, a point is
//    between the pads when its coordinate along u lies strictly between the
//    two centres and its offset across u lies inside both pads' lateral
//    extents (grown by pad_margin): a pad's lateral extent is its box's half
//    sizes along the two box axes most perpendicular to u. Points inside a
//    pad's inner half count too (they show up as collisions as well).
//  - near the fingertips (any hand, without simulation): a point counts the
//    fingertip points (HandModel::fingertips) within fingertip_distance of it.
//
// A geom's box, in its own frame: a box is itself; a sphere of radius r the
// cube of half size r; a capsule or cylinder the box around it; an ellipsoid
// its semi-axes; a mesh the axis-aligned bounds of its vertices (which need
// not be centred on the geom's origin).
enum class CloudContactRule {
  kAuto,            // between the pads for two fingertips, near the fingertips otherwise
  kBetweenPads,     // gd::InputError unless the hand has exactly two fingertips
  kNearFingertips,  // any hand
};

struct CloudGraspOptions {
  CloudContactRule rule = CloudContactRule::kAuto;
  double pad_margin = 0;              // m, added to each side of the pads' lateral extent
  double fingertip_distance = 0.005;  // m, kNearFingertips: a tip this near a point touches it
  // m: a point counts as colliding with a geom when its signed distance to the
  // geom is below this (0: strictly inside). A mesh's hull grows face by face,
  // so its corners reach a little past the margin.
  double collision_margin = 0;
};

struct CloudGraspResult {
  CloudContactRule rule = CloudContactRule::kBetweenPads;  // the rule applied (never kAuto)
  // One entry per point: between the pads 1 or 0; near the fingertips the
  // number of fingertips within fingertip_distance. Feeds PartIdentification
  // (success_protocol.h) with the cloud's per-point labels.
  std::vector<int> contacts_per_point;
  int n_contact_points = 0;    // points with a nonzero entry
  std::vector<int> pad_geoms;  // between the pads: the two pads, in HandModel::fingertips order

  // Collision diagnostic against SceneLayout::hand_geoms. Depths are measured
  // against the geoms' solids: exact for spheres, capsules, boxes, cylinders
  // and meshes (MuJoCo's convex hull: the smallest distance to a hull face
  // plane); for an ellipsoid the inside test is exact, the depth approximate.
  int n_colliding = 0;                  // points inside (within collision_margin of) some hand geom
  double penetration_max = 0;           // m, the deepest point's depth below a geom surface
  std::vector<double> depth_per_point;  // m, per point its deepest depth, 0 when not inside
  std::map<std::string, int> colliding_per_geom;  // geom name -> its colliding points
  std::string reason;  // why the rule was chosen, or why nothing is in contact
};

// Measures a posed hand against points_O (3 × N, metres, object frame O), the
// object at X_WO in the world. `d` holds the hand's pose: SetHandState (or
// mj_kinematics after setting qpos) has run. Throws gd::InputError for
// inconsistent inputs: kBetweenPads on a hand without exactly two fingertips,
// fingertip bodies without a colliding geom or sharing one pad, a hand geom of
// a type with no solid (plane, height field).
CloudGraspResult EvaluateCloudGrasp(const CloudGraspOptions& options,
                                    const assets::CompiledScene& scene,
                                    const assets::HandModel& hand, const mjData* d,
                                    const Eigen::Matrix3Xd& points_O,
                                    const Eigen::Isometry3d& X_WO);

}  // namespace gd::metrics

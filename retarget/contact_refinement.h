#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "retarget/hand_kinematics.h"
#include "retarget/object_geometry.h"

namespace gd::retarget {

struct ContactRefinementOptions {
  int rounds = 4;                   // joint step, then wrist step, this many times
  double joint_deviation = 1e-4;    // μ_q of μ_q ‖x − x_retargeted‖² (per rad²)
  double wrist_deviation = 1e-2;    // μ_X of μ_X (‖v‖² + (r ω)²), r = 5 cm
  double penetration_weight = 1e3;  // κ of κ Σ_contacts depth² (m⁻² per m²)
  int joint_evaluations = 150, wrist_evaluations = 200;
};

// The hand and the object's convex pieces in one MuJoCo scene (the object
// fixed at O), for exact penetration depths: MuJoCo collides every hand geom
// with every piece's hull, as the simulation will, and with the table (the
// plane z = support_z of O) when there is one.
class PenetrationQuery {
 public:
  PenetrationQuery(const assets::HandModel& hand, const std::vector<assets::TriangleMesh>& pieces_O,
                   std::optional<double> support_z = std::nullopt);
  ~PenetrationQuery();

  // Σ over hand-object (and hand-table) contacts of depth² (m²) at (X_OR, q), the deepest
  // (m, ≥ 0) and, when asked, the gradient of the sum w.r.t. the joints
  // (full q, HandModel::joints order).
  double SumSquares(const Eigen::Isometry3d& X_OR, const std::vector<double>& q, double* deepest,
                    Eigen::RowVectorXd* gradient = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A hand point (a fingertip, or the palm: G's origin) to put on a point in O.
struct ContactTarget {
  HandPoint point;
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();
};

struct ContactRefinementResult {
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();
  std::vector<double> q;
  std::vector<double> distance_before, distance_after;   // per target, m
  double penetration_before = 0, penetration_after = 0;  // deepest contact, m
  // The whole objective (targets, both deviations, penetration), to compare solvers by.
  double objective_before = 0, objective_after = 0;
  int evaluations = 0;
  double seconds = 0;
};

// Stage 5 for dexterous hands: the chosen fingertips (and the palm) are pulled onto their
// targets (the human contact points in the task region), alternating an
// SLSQP step over the joints (analytic gradients) with a BOBYQA step over a
// rigid wrist correction about the targets' centroid, each minimising
//   mean_i ‖p_i − c_i‖² + deviation from the retargeted (q, X_OR)
//   + κ · Σ over hand-object contacts of their depth².
ContactRefinementResult RefineContacts(const ContactRefinementOptions& options,
                                       HandKinematics& kinematics, PenetrationQuery& penetration,
                                       const Eigen::Isometry3d& X_OR, const std::vector<double>& q,
                                       const std::vector<ContactTarget>& targets);

struct AntipodalOptions {
  double max_opening = 0.080;             // m between the pads (2F-85: 85 mm, less a margin)
  double max_rotation = 45 * M_PI / 180;  // rad, of the closing axis about the approach
  int rotation_steps = 13;
  double max_tilt = 20 * M_PI / 180;  // rad, of the approach
  int tilt_steps = 5;
  double centre_search = 0.02;  // m, the pinch point moved this far along the axis' normals
  int centre_steps = 5;
  double distance_weight = 10;  // rad per m of the pinch point's move
};

struct AntipodalResult {
  bool found = false;
  std::string reason;
  Eigen::Isometry3d X_OG =
      Eigen::Isometry3d::Identity();  // +y closing, +z approach, origin at the pinch point
  double width = 0;                   // m between the two contacts
  double antipodal_angle = 0;         // rad: the worse contact normal's angle from the closing axis
  int candidates = 0;
};

// Stage 5 for parallel jaws: from the retargeted pinch frame X_OG (origin
// between the human thumb and index tips, +y from thumb to index, +z the
// palm normal), closing axes turned about and tilted from it and pinch
// points moved near it; each axis is clipped against the object's pieces,
// and the pair of crossings of a `part` piece nearest the pinch point is
// scored by how antipodal it is (both face normals along the axis) plus
// distance_weight × the move. Axes whose span between the pads crosses
// another part's piece, or whose width exceeds max_opening, are dropped.
AntipodalResult RefineAntipodal(const AntipodalOptions& options, const ConvexObject& object,
                                const std::string& part, const Eigen::Isometry3d& X_OG);

}  // namespace gd::retarget

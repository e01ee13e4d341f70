#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "assets/hand_model.h"
#include "assets/joint_coupling.h"
#include "assets/mujoco_util.h"

namespace gd::retarget {

// A point fixed to a hand body: `body` a MuJoCo body id of the hand compiled
// alone (HandKinematics::model()), p_B in that body's frame (m). body −1
// means the grasp frame's origin (fixed to the root).
struct HandPoint {
  int body = -1;
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
};

// Forward kinematics and point Jacobians of a hand, with the root R at the
// identity (so MuJoCo's world frame is R). Joint values are in
// HandModel::joints order (rad, m for slides). Joints that follow another
// through a joint equality (URDF mimics, a jaw's linkage) are not free: the
// solver works on the independent joints and this class fills in the rest
// with their polynomials and chain-rule derivatives.
//
// Model (the compiled hand, couplings) and data (one mjData) live together:
// one instance per thread.
class HandKinematics {
 public:
  explicit HandKinematics(const assets::HandModel& hand);

  const assets::HandModel& hand() const { return hand_; }
  const mjModel* model() const { return model_.get(); }
  int num_joints() const { return static_cast<int>(hand_.joints.size()); }
  // Indices (HandModel::joints) of the independent joints, in order.
  const std::vector<int>& independent() const { return independent_; }

  // The full joint vector from independent values, and ∂q/∂x (joints × independent).
  std::vector<double> Expand(const double* x) const;
  Eigen::MatrixXd ExpandJacobian(const std::vector<double>& q) const;
  std::vector<double> Independent(const std::vector<double>& q) const;

  // Sets the joints (a full vector) and runs the kinematics.
  void SetJoints(const std::vector<double>& q);
  // After SetJoints: a point in R, and its 3×joints Jacobian (∂p_R/∂q, full q).
  Eigen::Vector3d Position(const HandPoint& point) const;
  void Jacobian(const HandPoint& point, Eigen::Matrix<double, 3, Eigen::Dynamic>& J_q) const;

  // Each fingertip (HandModel::fingertips) as a HandPoint.
  HandPoint Fingertip(int index) const;
  // The fingertip's chain: the bodies from the root's child to the
  // fingertip body (root excluded), proximal first.
  std::vector<int> Chain(int fingertip) const;

  double lower(int joint) const {
    return hand_.joints[joint].limited ? hand_.joints[joint].lower : -1e4;
  }
  double upper(int joint) const {
    return hand_.joints[joint].limited ? hand_.joints[joint].upper : 1e4;
  }

 private:
  assets::HandModel hand_;
  assets::ModelPtr model_;
  assets::DataPtr data_;
  std::vector<int> qpos_adr_;
  std::vector<assets::JointCoupling> couplings_;
  std::vector<int> independent_;
  std::vector<int> mj_joint_;  // per hand joint, its MuJoCo id
  // Per MuJoCo body, the hand joints that move it (its own and its ancestors').
  std::vector<std::vector<int>> joints_moving_body_;
};

}  // namespace gd::retarget

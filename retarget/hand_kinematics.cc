#include "retarget/hand_kinematics.h"

#include <fmt/format.h>

#include "assets/error.h"

namespace gd::retarget {

HandKinematics::HandKinematics(const assets::HandModel& hand)
    : hand_(hand), model_(assets::CompileHandAlone(hand)) {
  const mjModel* m = model_.get();
  data_.reset(mj_makeData(m));
  for (const assets::HandJoint& joint : hand_.joints) {
    const int id = assets::JointId(m, joint.name);
    if (id < 0)
      throw InputError(
          fmt::format("{}: joint '{}' not in the compiled hand", hand.source, joint.name));
    qpos_adr_.push_back(m->jnt_qposadr[id]);
    mj_joint_.push_back(id);
  }
  joints_moving_body_.resize(m->nbody);
  for (int b = 1; b < m->nbody; ++b) {
    for (int a = b; a > 0; a = m->body_parentid[a])
      for (size_t j = 0; j < mj_joint_.size(); ++j)
        if (m->jnt_bodyid[mj_joint_[j]] == a) joints_moving_body_[b].push_back(static_cast<int>(j));
  }
  couplings_ = assets::FindJointCouplings(m, mj_joint_);
  std::vector<bool> follower(hand_.joints.size(), false);
  for (const assets::JointCoupling& c : couplings_) follower[c.follower] = true;
  for (size_t j = 0; j < hand_.joints.size(); ++j)
    if (!follower[j]) independent_.push_back(static_cast<int>(j));
}

std::vector<double> HandKinematics::Expand(const double* x) const {
  std::vector<double> q(hand_.joints.size(), 0.0);
  for (size_t k = 0; k < independent_.size(); ++k) q[independent_[k]] = x[k];
  return assets::ApplyJointCouplings(couplings_, std::move(q));
}

Eigen::MatrixXd HandKinematics::ExpandJacobian(const std::vector<double>& q) const {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(num_joints(), independent_.size());
  for (size_t k = 0; k < independent_.size(); ++k) D(independent_[k], k) = 1;
  for (size_t pass = 0; pass < couplings_.size(); ++pass) {
    for (const assets::JointCoupling& c : couplings_) {
      if (c.leader < 0) {
        D.row(c.follower).setZero();
        continue;
      }
      D.row(c.follower) = assets::CouplingSlope(c, q) * D.row(c.leader);
    }
  }
  return D;
}

std::vector<double> HandKinematics::Independent(const std::vector<double>& q) const {
  std::vector<double> x;
  for (int j : independent_) x.push_back(q[j]);
  return x;
}

void HandKinematics::SetJoints(const std::vector<double>& q) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (size_t j = 0; j < q.size(); ++j) d->qpos[qpos_adr_[j]] = q[j];
  mj_kinematics(m, d);
}

Eigen::Vector3d HandKinematics::Position(const HandPoint& point) const {
  if (point.body < 0) return hand_.X_RG.translation();
  const mjData* d = data_.get();
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * point.body);
  const Eigen::Map<const Eigen::Vector3d> x(d->xpos + 3 * point.body);
  return x + R * point.p_B;
}

void HandKinematics::Jacobian(const HandPoint& point,
                              Eigen::Matrix<double, 3, Eigen::Dynamic>& J_q) const {
  // From the joint axes and anchors mj_kinematics leaves (world = R): a
  // hinge's column is axis × (p − anchor), a slide's its axis. Cheaper than
  // mj_comPos + mj_jac, and only over the joints that move the body.
  J_q.setZero(3, num_joints());
  if (point.body < 0) return;
  const mjData* d = data_.get();
  const Eigen::Vector3d p = Position(point);
  for (int j : joints_moving_body_[point.body]) {
    const int id = mj_joint_[j];
    const Eigen::Map<const Eigen::Vector3d> axis(d->xaxis + 3 * id), anchor(d->xanchor + 3 * id);
    J_q.col(j) =
        hand_.joints[j].is_slide ? Eigen::Vector3d(axis) : Eigen::Vector3d(axis.cross(p - anchor));
  }
}

HandPoint HandKinematics::Fingertip(int index) const {
  const assets::Fingertip& tip = hand_.fingertips.at(index);
  const int body = assets::BodyId(model_.get(), tip.body);
  if (body < 0)
    throw InputError(
        fmt::format("{}: fingertip body '{}' not in the hand", hand_.source, tip.body));
  return {body, tip.p_BT};
}

std::vector<int> HandKinematics::Chain(int fingertip) const {
  const mjModel* m = model_.get();
  const int root = assets::BodyId(m, hand_.root_body);
  std::vector<int> chain;
  for (int b = Fingertip(fingertip).body; b > 0 && b != root; b = m->body_parentid[b])
    chain.insert(chain.begin(), b);
  return chain;
}

}  // namespace gd::retarget

#pragma once

#include <mujoco/mujoco.h>

#include <vector>

namespace gd::assets {

// A hand joint that follows another through an active MuJoCo joint equality
// (a URDF mimic, a jaw's linkage):
//   q_follower − q0_follower = Σ_k coef_k (q_leader − q0_leader)^k.
// Indices are HandModel::joints indices; leader −1 means a constant.
struct JointCoupling {
  int follower = -1, leader = -1;
  double follower_ref = 0, leader_ref = 0;  // the joints' qpos0
  double coef[5] = {0, 0, 0, 0, 0};
};

// The couplings among a hand's joints in a compiled model: joint_ids[j] is
// the MuJoCo id of HandModel::joints[j]. Equalities on other joints are left out.
std::vector<JointCoupling> FindJointCouplings(const mjModel* m, const std::vector<int>& joint_ids);

// Sets every follower from its leader, in order, as often as there are
// couplings, so chains (a leader that itself follows) settle.
std::vector<double> ApplyJointCouplings(const std::vector<JointCoupling>& couplings,
                                        std::vector<double> q);

// ∂q_follower/∂q_leader at q (0 for a constant).
double CouplingSlope(const JointCoupling& c, const std::vector<double>& q);

}  // namespace gd::assets

#include "assets/joint_coupling.h"

#include <algorithm>

namespace gd::assets {

std::vector<JointCoupling> FindJointCouplings(const mjModel* m, const std::vector<int>& joint_ids) {
  auto hand_joint = [&](int id) {
    const auto it = std::find(joint_ids.begin(), joint_ids.end(), id);
    return it == joint_ids.end() ? -1 : static_cast<int>(it - joint_ids.begin());
  };
  std::vector<JointCoupling> couplings;
  for (int e = 0; e < m->neq; ++e) {
    if (m->eq_type[e] != mjEQ_JOINT || !m->eq_active[e]) continue;
    JointCoupling c;
    c.follower = hand_joint(m->eq_obj1id[e]);
    if (c.follower < 0) continue;
    c.leader = m->eq_obj2id[e] >= 0 ? hand_joint(m->eq_obj2id[e]) : -1;
    c.follower_ref = m->qpos0[m->jnt_qposadr[m->eq_obj1id[e]]];
    if (c.leader >= 0) c.leader_ref = m->qpos0[m->jnt_qposadr[m->eq_obj2id[e]]];
    std::copy(m->eq_data + mjNEQDATA * e, m->eq_data + mjNEQDATA * e + 5, c.coef);
    couplings.push_back(c);
  }
  return couplings;
}

std::vector<double> ApplyJointCouplings(const std::vector<JointCoupling>& couplings,
                                        std::vector<double> q) {
  for (size_t pass = 0; pass < couplings.size(); ++pass) {
    for (const JointCoupling& c : couplings) {
      const double u = c.leader >= 0 ? q[c.leader] - c.leader_ref : 0;
      double y = 0, power = 1;
      for (double k : c.coef) {
        y += k * power;
        power *= u;
      }
      q[c.follower] = c.follower_ref + y;
    }
  }
  return q;
}

double CouplingSlope(const JointCoupling& c, const std::vector<double>& q) {
  if (c.leader < 0) return 0;
  const double u = q[c.leader] - c.leader_ref;
  double slope = 0, power = 1;
  for (int k = 1; k < 5; ++k) {
    slope += k * c.coef[k] * power;
    power *= u;
  }
  return slope;
}

}  // namespace gd::assets

#include "retarget/contact_refinement.h"

#include <chrono>
#include <limits>
#include <nlopt.hpp>

namespace gd::retarget {
namespace {

using Eigen::Vector3d;

// Points on the hand's collision geoms (mesh vertices, or the box/sphere/
// capsule surface), at most `per_geom` each, as HandPoints.
std::vector<HandPoint> SurfaceSamples(const mjModel* m, int per_geom) {
  std::vector<HandPoint> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;
    const int body = m->geom_bodyid[g];
    if (body == 0) continue;
    const Eigen::Map<const Eigen::Vector3d> pos(m->geom_pos + 3 * g);
    const Eigen::Quaterniond quat(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2],
                                  m->geom_quat[4 * g + 3]);
    std::vector<Vector3d> local;
    const double* size = m->geom_size + 3 * g;
    if (m->geom_type[g] == mjGEOM_MESH && m->geom_dataid[g] >= 0) {
      const int mesh = m->geom_dataid[g];
      const int n = m->mesh_vertnum[mesh];
      const int step = std::max(1, n / per_geom);
      for (int v = 0; v < n; v += step) {
        const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
        local.emplace_back(p[0], p[1], p[2]);
      }
    } else {
      // Box corners and face centres, or a sphere/capsule's axis ends pushed out by the radius.
      for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy)
          for (int sz = -1; sz <= 1; ++sz) {
            if (m->geom_type[g] == mjGEOM_BOX) {
              local.emplace_back(sx * size[0], sy * size[1], sz * size[2]);
            } else if (std::abs(sx) + std::abs(sy) + std::abs(sz) == 1) {
              const double half = m->geom_type[g] == mjGEOM_SPHERE ? 0 : size[1];
              local.emplace_back(sx * size[0], sy * size[0], sz * (size[0] + half));
            }
          }
    }
    for (const Vector3d& p : local) out.push_back({body, pos + quat * p});
  }
  return out;
}

Eigen::Isometry3d WristCorrection(const double* z, const Vector3d& centre) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Vector3d omega(z[3], z[4], z[5]);
  if (omega.norm() > 0) T.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  T.translation() = centre - T.linear() * centre + Vector3d(z[0], z[1], z[2]);
  return T;
}

struct Refinement {
  const ContactRefinementOptions* options;
  HandKinematics* kinematics;
  const ConvexObject* object;
  const std::vector<ContactTarget>* targets;
  std::vector<HandPoint> tips, samples;
  std::vector<double> x_retargeted;
  Eigen::Isometry3d X_OR_retargeted, X_OR;
  Vector3d centre;
  std::vector<Vector3d> tips_R, samples_R;  // at the current joints, for the wrist step
  int evaluations = 0;

  double JointObjective(const double* x, double* gradient) {
    ++evaluations;
    const size_t nx = x_retargeted.size();
    const std::vector<double> q = kinematics->Expand(x);
    kinematics->SetJoints(q);
    Eigen::RowVectorXd d_dq = Eigen::RowVectorXd::Zero(kinematics->num_joints());
    Eigen::Matrix<double, 3, Eigen::Dynamic> J;
    const Eigen::Matrix3d R = X_OR.linear();
    double value = 0;
    const double nt = static_cast<double>(tips.size());
    for (size_t i = 0; i < tips.size(); ++i) {
      const Vector3d e = X_OR * kinematics->Position(tips[i]) - (*targets)[i].p_O;
      value += e.squaredNorm() / nt;
      if (gradient) {
        kinematics->Jacobian(tips[i], J);
        d_dq += (2 / nt) * e.transpose() * R * J;
      }
    }
    const double ns = static_cast<double>(samples.size());
    for (const HandPoint& s : samples) {
      Vector3d n;
      const double depth = object->Depth(X_OR * kinematics->Position(s), &n);
      if (depth <= 0) continue;
      value += options->penetration_weight * depth * depth / ns;
      if (gradient) {
        kinematics->Jacobian(s, J);
        d_dq += (2 * options->penetration_weight * depth / ns) * (-n.transpose()) * R * J;
      }
    }
    for (size_t k = 0; k < nx; ++k) {
      const double d = x[k] - x_retargeted[k];
      value += options->joint_deviation * d * d;
    }
    if (gradient) {
      const Eigen::RowVectorXd d_dx = d_dq * kinematics->ExpandJacobian(q);
      for (size_t k = 0; k < nx; ++k) gradient[k] = d_dx[k] + 2 * options->joint_deviation * (x[k] - x_retargeted[k]);
    }
    return value;
  }

  double WristObjective(const double* z, Eigen::Isometry3d* X_out = nullptr) {
    ++evaluations;
    const Eigen::Isometry3d X = WristCorrection(z, centre) * X_OR;
    if (X_out) *X_out = X;
    double value = 0;
    for (size_t i = 0; i < tips_R.size(); ++i)
      value += (X * tips_R[i] - (*targets)[i].p_O).squaredNorm() / static_cast<double>(tips_R.size());
    for (const Vector3d& p : samples_R) {
      const double depth = object->Depth(X * p);
      if (depth > 0) value += options->penetration_weight * depth * depth / static_cast<double>(samples_R.size());
    }
    // Deviation from the retargeted wrist: its move at the targets' centre and its turn.
    const Eigen::Isometry3d D = X * X_OR_retargeted.inverse();
    const double turn = Eigen::AngleAxisd(D.linear()).angle();
    const Vector3d move = D * centre - centre;
    value += options->wrist_deviation * (move.squaredNorm() + 0.05 * 0.05 * turn * turn);
    return value;
  }

  double Deepest(const std::vector<double>& q, const Eigen::Isometry3d& X) {
    kinematics->SetJoints(q);
    double deepest = 0;
    for (const HandPoint& s : samples) deepest = std::max(deepest, object->Depth(X * kinematics->Position(s)));
    return deepest;
  }
};

}  // namespace

ContactRefinementResult RefineContacts(const ContactRefinementOptions& options, HandKinematics& kinematics,
                                       const ConvexObject& object, const Eigen::Isometry3d& X_OR,
                                       const std::vector<double>& q, const std::vector<ContactTarget>& targets) {
  const auto start = std::chrono::steady_clock::now();
  ContactRefinementResult result;
  result.X_OR = X_OR;
  result.q = q;
  Refinement r{&options, &kinematics, &object, &targets, {}, SurfaceSamples(kinematics.model(), options.samples_per_geom),
               kinematics.Independent(q), X_OR, X_OR, Vector3d::Zero(), {}, {}, 0};
  for (const ContactTarget& t : targets) {
    r.tips.push_back(t.point);
    r.centre += t.p_O / static_cast<double>(targets.size());
  }
  auto distances = [&](const std::vector<double>& qq, const Eigen::Isometry3d& X) {
    kinematics.SetJoints(qq);
    std::vector<double> d;
    for (size_t i = 0; i < targets.size(); ++i) d.push_back((X * kinematics.Position(r.tips[i]) - targets[i].p_O).norm());
    return d;
  };
  result.distance_before = distances(q, X_OR);
  result.penetration_before = r.Deepest(q, X_OR);
  if (targets.empty()) {
    result.distance_after = result.distance_before;
    result.penetration_after = result.penetration_before;
    return result;
  }
  const std::vector<int>& independent = kinematics.independent();
  std::vector<double> lower, upper, x = r.x_retargeted;
  for (int j : independent) {
    lower.push_back(kinematics.lower(j));
    upper.push_back(kinematics.upper(j));
  }
  for (int round = 0; round < options.rounds; ++round) {
    nlopt::opt joints(nlopt::LD_SLSQP, static_cast<unsigned>(x.size()));
    joints.set_lower_bounds(lower);
    joints.set_upper_bounds(upper);
    joints.set_maxeval(options.joint_evaluations);
    joints.set_ftol_abs(1e-10);
    joints.set_min_objective(
        [](unsigned, const double* xx, double* g, void* data) {
          return static_cast<Refinement*>(data)->JointObjective(xx, g);
        },
        &r);
    double value = 0;
    try {
      joints.optimize(x, value);
    } catch (const std::exception&) {
      // A round-off stop keeps x at the best point so far.
    }
    for (size_t k = 0; k < x.size(); ++k) x[k] = std::clamp(x[k], lower[k], upper[k]);

    const std::vector<double> qq = kinematics.Expand(x.data());
    kinematics.SetJoints(qq);
    r.tips_R.clear();
    r.samples_R.clear();
    for (const HandPoint& t : r.tips) r.tips_R.push_back(kinematics.Position(t));
    for (const HandPoint& s : r.samples) r.samples_R.push_back(kinematics.Position(s));
    std::vector<double> z(6, 0.0);
    nlopt::opt wrist(nlopt::LN_BOBYQA, 6);
    wrist.set_lower_bounds(std::vector<double>{-0.05, -0.05, -0.05, -0.5, -0.5, -0.5});
    wrist.set_upper_bounds(std::vector<double>{0.05, 0.05, 0.05, 0.5, 0.5, 0.5});
    wrist.set_initial_step(std::vector<double>{0.005, 0.005, 0.005, 0.05, 0.05, 0.05});
    wrist.set_maxeval(options.wrist_evaluations);
    wrist.set_xtol_abs(1e-7);
    wrist.set_min_objective(
        [](unsigned, const double* zz, double*, void* data) {
          return static_cast<Refinement*>(data)->WristObjective(zz);
        },
        &r);
    try {
      wrist.optimize(z, value);
    } catch (const std::exception&) {
      // As above.
    }
    r.WristObjective(z.data(), &r.X_OR);
  }
  result.q = kinematics.Expand(x.data());
  result.X_OR = r.X_OR;
  result.distance_after = distances(result.q, result.X_OR);
  result.penetration_after = r.Deepest(result.q, result.X_OR);
  result.evaluations = r.evaluations;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

AntipodalResult RefineAntipodal(const AntipodalOptions& options, const ConvexObject& object,
                                const std::string& part, const Eigen::Isometry3d& X_OG) {
  AntipodalResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  const Vector3d origin = X_OG.translation();
  for (int ti = 0; ti < options.tilt_steps; ++ti) {
    for (int tj = 0; tj < options.tilt_steps; ++tj) {
      const double tilt_x = options.tilt_steps > 1 ? -options.max_tilt + 2 * options.max_tilt * ti / (options.tilt_steps - 1) : 0;
      const double tilt_y = options.tilt_steps > 1 ? -options.max_tilt + 2 * options.max_tilt * tj / (options.tilt_steps - 1) : 0;
      for (int ri = 0; ri < options.rotation_steps; ++ri) {
        const double turn = options.rotation_steps > 1
                                ? -options.max_rotation + 2 * options.max_rotation * ri / (options.rotation_steps - 1)
                                : 0;
        const Eigen::Matrix3d R = X_OG.linear() * Eigen::AngleAxisd(tilt_x, Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(tilt_y, Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(turn, Vector3d::UnitZ());
        const Vector3d axis = R.col(1), approach = R.col(2), side = R.col(0);
        for (int ci = 0; ci < options.centre_steps; ++ci) {
          for (int cj = 0; cj < options.centre_steps; ++cj) {
            const double da = options.centre_steps > 1 ? -options.centre_search + 2 * options.centre_search * ci / (options.centre_steps - 1) : 0;
            const double db = options.centre_steps > 1 ? -options.centre_search + 2 * options.centre_search * cj / (options.centre_steps - 1) : 0;
            const Vector3d p = origin + da * side + db * approach;
            ++best.candidates;
            // The part's span along the axis: the union of its pieces' crossings nearest p.
            const std::vector<ConvexObject::Crossing> crossings = object.Cross(p, axis);
            const ConvexObject::Crossing* enter = nullptr;
            const ConvexObject::Crossing* exit = nullptr;
            for (const auto& c : crossings) {
              if (object.labels()[c.piece] != part) continue;
              if (!enter || c.enter < enter->enter) enter = &c;
              if (!exit || c.exit > exit->exit) exit = &c;
            }
            if (!enter) continue;
            const double width = exit->exit - enter->enter;
            if (width > options.max_opening || width <= 0) continue;
            bool blocked = false;
            for (const auto& c : crossings) {
              if (object.labels()[c.piece] == part) continue;
              if (c.exit > enter->enter - 0.005 && c.enter < exit->exit + 0.005) blocked = true;
            }
            if (blocked) continue;
            const double angle = std::max(std::acos(std::clamp(-enter->enter_normal.dot(axis), -1.0, 1.0)),
                                          std::acos(std::clamp(exit->exit_normal.dot(axis), -1.0, 1.0)));
            const Vector3d centre = p + 0.5 * (enter->enter + exit->exit) * axis;
            const double cost = angle + options.distance_weight * (centre - origin).norm();
            if (cost >= best_cost) continue;
            best_cost = cost;
            best.found = true;
            best.width = width;
            best.antipodal_angle = angle;
            best.X_OG.linear() = R;
            best.X_OG.translation() = centre;
          }
        }
      }
    }
  }
  if (!best.found) best.reason = "no closing axis near the demonstrated pinch crosses the task part within the jaw's opening";
  return best;
}

}  // namespace gd::retarget

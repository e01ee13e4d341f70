#include "retarget/contact_refinement.h"

#include <chrono>
#include <limits>
#include <nlopt.hpp>

#include "assets/scene.h"

namespace gd::retarget {
namespace {

using Eigen::Vector3d;

Eigen::Isometry3d WristCorrection(const double* z, const Vector3d& centre) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Vector3d omega(z[3], z[4], z[5]);
  if (omega.norm() > 0)
    T.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  T.translation() = centre - T.linear() * centre + Vector3d(z[0], z[1], z[2]);
  return T;
}

struct Refinement {
  const ContactRefinementOptions* options;
  HandKinematics* kinematics;
  PenetrationQuery* penetration;
  const std::vector<ContactTarget>* targets;
  std::vector<HandPoint> tips;
  std::vector<double> x_retargeted;
  Eigen::Isometry3d X_OR_retargeted, X_OR;
  Vector3d centre;
  std::vector<Vector3d> tips_R;  // at the current joints, for the wrist step
  std::vector<double> q_current;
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
    Eigen::RowVectorXd d_penetration;
    double deepest = 0;
    value += options->penetration_weight *
             penetration->SumSquares(X_OR, q, &deepest, gradient ? &d_penetration : nullptr);
    if (gradient) d_dq += options->penetration_weight * d_penetration;
    for (size_t k = 0; k < nx; ++k) {
      const double d = x[k] - x_retargeted[k];
      value += options->joint_deviation * d * d;
    }
    if (gradient) {
      const Eigen::RowVectorXd d_dx = d_dq * kinematics->ExpandJacobian(q);
      for (size_t k = 0; k < nx; ++k)
        gradient[k] = d_dx[k] + 2 * options->joint_deviation * (x[k] - x_retargeted[k]);
    }
    return value;
  }

  // Deviation from the retargeted wrist: its move at the targets' centre and its turn.
  double WristDeviation(const Eigen::Isometry3d& X) const {
    const Eigen::Isometry3d D = X * X_OR_retargeted.inverse();
    const double turn = Eigen::AngleAxisd(D.linear()).angle();
    const Vector3d move = D * centre - centre;
    return options->wrist_deviation * (move.squaredNorm() + 0.05 * 0.05 * turn * turn);
  }

  double WristObjective(const double* z, Eigen::Isometry3d* X_out = nullptr) {
    ++evaluations;
    const Eigen::Isometry3d X = WristCorrection(z, centre) * X_OR;
    if (X_out) *X_out = X;
    double value = 0;
    for (size_t i = 0; i < tips_R.size(); ++i)
      value +=
          (X * tips_R[i] - (*targets)[i].p_O).squaredNorm() / static_cast<double>(tips_R.size());
    double deepest = 0;
    value += options->penetration_weight * penetration->SumSquares(X, q_current, &deepest);
    return value + WristDeviation(X);
  }

  // Both steps' terms at once, at the joints x and the wrist X_OR; not counted.
  double Total(const std::vector<double>& x) {
    const int counted = evaluations;
    const double value = JointObjective(x.data(), nullptr) + WristDeviation(X_OR);
    evaluations = counted;
    return value;
  }

  double Deepest(const std::vector<double>& q, const Eigen::Isometry3d& X) {
    double deepest = 0;
    penetration->SumSquares(X, q, &deepest);
    return deepest;
  }
};

}  // namespace

ContactRefinementResult RefineContacts(const ContactRefinementOptions& options,
                                       HandKinematics& kinematics, PenetrationQuery& penetration,
                                       const Eigen::Isometry3d& X_OR, const std::vector<double>& q,
                                       const std::vector<ContactTarget>& targets) {
  const auto start = std::chrono::steady_clock::now();
  ContactRefinementResult result;
  result.X_OR = X_OR;
  result.q = q;
  Refinement r{&options, &kinematics, &penetration,     &targets, {}, kinematics.Independent(q),
               X_OR,     X_OR,        Vector3d::Zero(), {},       q,  0};
  for (const ContactTarget& t : targets) {
    r.tips.push_back(t.point);
    r.centre += t.p_O / static_cast<double>(targets.size());
  }
  auto distances = [&](const std::vector<double>& qq, const Eigen::Isometry3d& X) {
    kinematics.SetJoints(qq);
    std::vector<double> d;
    for (size_t i = 0; i < targets.size(); ++i)
      d.push_back((X * kinematics.Position(r.tips[i]) - targets[i].p_O).norm());
    return d;
  };
  result.distance_before = distances(q, X_OR);
  result.penetration_before = r.Deepest(q, X_OR);
  if (!targets.empty()) result.objective_before = r.Total(r.x_retargeted);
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
    for (const HandPoint& t : r.tips) r.tips_R.push_back(kinematics.Position(t));
    r.q_current = qq;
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
  result.objective_after = r.Total(x);
  result.evaluations = r.evaluations;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

struct PenetrationQuery::Impl {
  std::shared_ptr<const assets::CompiledScene> scene;
  assets::DataPtr data;
  std::vector<bool> is_hand_geom;
  std::vector<double> jac;
};

PenetrationQuery::PenetrationQuery(const assets::HandModel& hand,
                                   const std::vector<assets::TriangleMesh>& pieces_O,
                                   std::optional<double> support_z)
    : impl_(std::make_unique<Impl>()) {
  assets::SceneObject object;
  object.name = "target";
  object.pieces = pieces_O;
  assets::SceneOptions options;
  options.mount = assets::HandMount::kFree;
  options.position_actuators = false;
  options.object_free = false;
  options.nconmax = 1000;
  options.support_z = support_z;
  impl_->scene = assets::CompileScene(hand, object, options);
  const mjModel* m = impl_->scene->model.get();
  impl_->data.reset(mj_makeData(m));
  impl_->is_hand_geom.assign(m->ngeom, false);
  for (int g : impl_->scene->layout.hand_geoms) impl_->is_hand_geom[g] = true;
  impl_->jac.resize(3 * m->nv);
}

PenetrationQuery::~PenetrationQuery() = default;

double PenetrationQuery::SumSquares(const Eigen::Isometry3d& X_OR, const std::vector<double>& q,
                                    double* deepest, Eigen::RowVectorXd* gradient) {
  const mjModel* m = impl_->scene->model.get();
  mjData* d = impl_->data.get();
  assets::SetHandState(*impl_->scene, {X_OR, q}, d);
  mj_collision(m, d);
  const assets::SceneLayout& layout = impl_->scene->layout;
  if (gradient) {
    gradient->setZero(q.size());
    mj_comPos(m, d);  // mj_jac reads cdof
  }
  double sum = 0;
  *deepest = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist >= 0 || impl_->is_hand_geom[c.geom1] == impl_->is_hand_geom[c.geom2]) continue;
    const double depth = -c.dist;
    sum += depth * depth;
    *deepest = std::max(*deepest, depth);
    if (!gradient) continue;
    // The normal points from geom1 to geom2: into the object when the hand is geom1.
    const bool hand_first = impl_->is_hand_geom[c.geom1];
    const Eigen::Vector3d n =
        (hand_first ? 1.0 : -1.0) * Eigen::Vector3d(c.frame[0], c.frame[1], c.frame[2]);
    const int body = m->geom_bodyid[hand_first ? c.geom1 : c.geom2];
    mj_jac(m, d, impl_->jac.data(), nullptr, c.pos, body);
    for (size_t j = 0; j < q.size(); ++j) {
      const int dof = layout.hand_joint_dof[j];
      const double along = n.x() * impl_->jac[dof] + n.y() * impl_->jac[m->nv + dof] +
                           n.z() * impl_->jac[2 * m->nv + dof];
      (*gradient)[j] += 2 * depth * along;
    }
  }
  return sum;
}

AntipodalResult RefineAntipodal(const AntipodalOptions& options, const ConvexObject& object,
                                const std::string& part, const Eigen::Isometry3d& X_OG) {
  AntipodalResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  const Vector3d origin = X_OG.translation();
  for (int ti = 0; ti < options.tilt_steps; ++ti) {
    for (int tj = 0; tj < options.tilt_steps; ++tj) {
      const double tilt_x =
          options.tilt_steps > 1
              ? -options.max_tilt + 2 * options.max_tilt * ti / (options.tilt_steps - 1)
              : 0;
      const double tilt_y =
          options.tilt_steps > 1
              ? -options.max_tilt + 2 * options.max_tilt * tj / (options.tilt_steps - 1)
              : 0;
      for (int ri = 0; ri < options.rotation_steps; ++ri) {
        const double turn = options.rotation_steps > 1
                                ? -options.max_rotation +
                                      2 * options.max_rotation * ri / (options.rotation_steps - 1)
                                : 0;
        const Eigen::Matrix3d R = X_OG.linear() * Eigen::AngleAxisd(tilt_x, Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(tilt_y, Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(turn, Vector3d::UnitZ());
        const Vector3d axis = R.col(1), approach = R.col(2), side = R.col(0);
        for (int ci = 0; ci < options.centre_steps; ++ci) {
          for (int cj = 0; cj < options.centre_steps; ++cj) {
            const double da = options.centre_steps > 1
                                  ? -options.centre_search +
                                        2 * options.centre_search * ci / (options.centre_steps - 1)
                                  : 0;
            const double db = options.centre_steps > 1
                                  ? -options.centre_search +
                                        2 * options.centre_search * cj / (options.centre_steps - 1)
                                  : 0;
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
            const double angle =
                std::max(std::acos(std::clamp(-enter->enter_normal.dot(axis), -1.0, 1.0)),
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
  if (!best.found)
    best.reason =
        "no closing axis near the demonstrated pinch crosses the task part within the jaw's "
        "opening";
  return best;
}

}  // namespace gd::retarget

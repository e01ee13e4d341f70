#include "retarget/kinematic_retarget.h"

#include <chrono>
#include <cmath>
#include <nlopt.hpp>

namespace gd::retarget {

KinematicRetargeter::KinematicRetargeter(HandKinematics kinematics, std::vector<HandPoint> points,
                                         std::vector<RetargetVector> vectors)
    : kinematics_(std::move(kinematics)),
      points_(std::move(points)),
      vectors_(std::move(vectors)),
      R_GR_(kinematics_.hand().X_RG.linear().transpose()) {
  jacobians_.resize(points_.size());
  positions_.resize(points_.size());
}

std::vector<Eigen::Vector3d> KinematicRetargeter::RobotVectors(const std::vector<double>& q) {
  kinematics_.SetJoints(q);
  std::vector<Eigen::Vector3d> out;
  for (const RetargetVector& v : vectors_)
    out.push_back(
        R_GR_ * (kinematics_.Position(points_[v.task]) - kinematics_.Position(points_[v.origin])));
  return out;
}

double KinematicRetargeter::Objective(const std::vector<double>& x, double scale,
                                      std::vector<double>* gradient) {
  ++evaluations_;
  const std::vector<double> q = kinematics_.Expand(x.data());
  kinematics_.SetJoints(q);
  const bool want_gradient = gradient != nullptr;
  for (size_t p = 0; p < points_.size(); ++p) {
    positions_[p] = kinematics_.Position(points_[p]);
    if (want_gradient) kinematics_.Jacobian(points_[p], jacobians_[p]);
  }
  const double delta = options_.huber_delta;
  const double n = static_cast<double>(vectors_.size());
  double value = 0;
  Eigen::RowVectorXd d_dq = Eigen::RowVectorXd::Zero(kinematics_.num_joints());
  double d_ds = 0;
  for (size_t i = 0; i < vectors_.size(); ++i) {
    const RetargetVector& v = vectors_[i];
    const double w = (*weights_)[i] / n;
    if (w == 0) continue;
    const Eigen::Vector3d e =
        R_GR_ * (positions_[v.task] - positions_[v.origin]) - scale * (*human_)[i];
    const double r = e.norm();
    value += w * (r < delta ? 0.5 * r * r / delta : r - 0.5 * delta);
    if (!want_gradient || r == 0) continue;
    // d SmoothL1/dr · dr/de = (r/δ or 1) · e/r.
    const Eigen::Vector3d g = w * (r < delta ? e / delta : e / r);
    const Eigen::RowVector3d gR = g.transpose() * R_GR_;
    d_dq.noalias() += gR * jacobians_[v.task];
    if (points_[v.origin].body >= 0) d_dq.noalias() -= gR * jacobians_[v.origin];
    d_ds -= g.dot((*human_)[i]);
  }
  for (size_t k = 0; k < x.size(); ++k) {
    const double dx = x[k] - x_prev_[k];
    value += options_.smoothness * dx * dx;
  }
  if (want_gradient) {
    // Without mimic joints x is q and ∂q/∂x the identity.
    const bool coupled = x.size() != q.size();
    const Eigen::RowVectorXd d_dx =
        coupled ? Eigen::RowVectorXd(d_dq * kinematics_.ExpandJacobian(q)) : d_dq;
    for (size_t k = 0; k < x.size(); ++k)
      (*gradient)[k] = d_dx[k] + 2 * options_.smoothness * (x[k] - x_prev_[k]);
    if (gradient->size() > x.size()) (*gradient)[x.size()] = d_ds;
  }
  return value;
}

void KinematicRetargeter::Prepare(const std::vector<Eigen::Vector3d>& human_G,
                                  const std::vector<double>& weights,
                                  const std::vector<double>& q_prev,
                                  const RetargetOptions& options) {
  human_ = &human_G;
  weights_ = &weights;
  options_ = options;
  evaluations_ = 0;
  x_prev_.clear();
  for (int j : kinematics_.independent())
    x_prev_.push_back(
        std::clamp(q_prev[j], kinematics_.lower(j) - 1e-3, kinematics_.upper(j) + 1e-3));
}

RetargetFrameResult KinematicRetargeter::Solve(const std::vector<Eigen::Vector3d>& human_G,
                                               const std::vector<double>& weights,
                                               const std::vector<double>& q_prev, double scale,
                                               const RetargetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Prepare(human_G, weights, q_prev, options);
  const std::vector<int>& independent = kinematics_.independent();
  const size_t nx = independent.size();
  const size_t n = nx + (options.optimise_scale ? 1 : 0);
  std::vector<double> lower(n), upper(n), z(n);
  for (size_t k = 0; k < nx; ++k) {
    const int j = independent[k];
    // dex-retargeting's ±1e-3 slack, so a start on a limit is not stuck there.
    lower[k] = kinematics_.lower(j) - 1e-3;
    upper[k] = kinematics_.upper(j) + 1e-3;
    z[k] = x_prev_[k];
  }
  if (options.optimise_scale) {
    lower[nx] = options.scale_lower;
    upper[nx] = options.scale_upper;
    z[nx] = std::clamp(scale, lower[nx], upper[nx]);
  }
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_ftol_abs(options.ftol_abs);
  opt.set_maxeval(options.max_evaluations);
  struct Context {
    KinematicRetargeter* self;
    size_t nx;
    double fixed_scale;
    bool optimise_scale;
  } context{this, nx, scale, options.optimise_scale};
  opt.set_min_objective(
      [](unsigned, const double* z_ptr, double* grad, void* data) {
        auto* c = static_cast<Context*>(data);
        const std::vector<double> x(z_ptr, z_ptr + c->nx);
        const double s = c->optimise_scale ? z_ptr[c->nx] : c->fixed_scale;
        std::vector<double> g;
        if (grad) g.assign(c->nx + (c->optimise_scale ? 1 : 0), 0.0);
        const double value = c->self->Objective(x, s, grad ? &g : nullptr);
        if (grad) std::copy(g.begin(), g.end(), grad);
        return value;
      },
      &context);
  RetargetFrameResult result;
  double best = 0;
  try {
    result.nlopt_code = static_cast<int>(opt.optimize(z, best));
  } catch (const std::exception&) {
    // NLopt gives up on round-off (nlopt::roundoff_limited) with z at its
    // best point so far, which is still a usable answer.
    result.nlopt_code = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
  }
  std::vector<double> x(z.begin(), z.begin() + nx);
  for (size_t k = 0; k < nx; ++k) {
    const int j = independent[k];
    x[k] = std::clamp(x[k], kinematics_.lower(j), kinematics_.upper(j));
  }
  result.scale = options.optimise_scale ? z[nx] : scale;
  result.evaluations = evaluations_;
  result.loss = Objective(x, result.scale, nullptr);
  result.q = kinematics_.Expand(x.data());
  const std::vector<Eigen::Vector3d> robot = RobotVectors(result.q);
  double huber = 0;
  for (size_t i = 0; i < robot.size(); ++i) {
    const double r = (robot[i] - result.scale * human_G[i]).norm();
    result.errors.push_back(r);
    huber += weights[i] * (r < options.huber_delta ? 0.5 * r * r / options.huber_delta
                                                   : r - 0.5 * options.huber_delta);
  }
  result.vector_loss = huber / static_cast<double>(robot.size());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace gd::retarget

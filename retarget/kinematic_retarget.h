#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "retarget/hand_kinematics.h"

namespace gd::retarget {

// One vector the robot must reproduce: from `origin` to `task`, both fixed
// to hand bodies, expressed in the grasp frame G (HandModel::X_RG).
struct RetargetVector {
  int origin = 0, task = 0;  // indices into KinematicRetargeter's points
  std::string label;         // "palm→index tip", for diagnostics
};

struct RetargetOptions {
  // SmoothL1 (Huber divided by δ): 0.5 r²/δ below δ, r − 0.5 δ above (m),
  // as dex-retargeting's vector optimiser.
  double huber_delta = 0.02;
  // λ of λ‖x − x_prev‖², in the value AND the gradient (dex-retargeting adds
  // it to the gradient only, which misleads SLSQP's line search).
  double smoothness = 4e-3;
  double ftol_abs = 1e-6;  // NLopt stopping tolerance on the loss (dex-retargeting's for vectors)
  int max_evaluations = 200;
  // The global scale s of the human vectors: solved with the joints when
  // optimise_scale, else held at the value passed in.
  bool optimise_scale = false;
  double scale_lower = 0.5, scale_upper = 3.0;
};

struct RetargetFrameResult {
  std::vector<double> q;  // full joint vector, HandModel::joints order, within limits
  double scale = 1;
  double loss = 0;             // the objective at q (regulariser included)
  double vector_loss = 0;      // the Huber term alone
  std::vector<double> errors;  // per vector, ‖f_i(q) − s v_i‖ (m)
  int evaluations = 0;
  int nlopt_code = 0;  // nlopt::result
  double seconds = 0;
};

// Taxonomy-weighted vector retargeting (the seed paper's stage 4, after
// dex-retargeting's vector optimiser):
//   min_{x, s} (1/N) Σ_i w_i SmoothL1_δ(‖f_i(q(x)) − s v_i‖) + λ ‖x − x_prev‖²
// subject to joint limits, where x are the independent joints, q(x) fills in
// mimic joints, f_i is vector i of the robot in G, v_i the human's. Solved
// with NLopt's LD_SLSQP with analytic gradients, from x_prev (warm start).
class KinematicRetargeter {
 public:
  // `points` refer to `kinematics`' bodies (the kinematics the points were
  // found with, so the hand is compiled once).
  KinematicRetargeter(HandKinematics kinematics, std::vector<HandPoint> points,
                      std::vector<RetargetVector> vectors);

  HandKinematics& kinematics() { return kinematics_; }
  const std::vector<HandPoint>& points() const { return points_; }
  const std::vector<RetargetVector>& vectors() const { return vectors_; }

  // The robot's vectors f_i(q) in G.
  std::vector<Eigen::Vector3d> RobotVectors(const std::vector<double>& q);

  // One frame. human_G: v_i per vector, in G's axes (m); weights: w_i ≥ 0;
  // q_prev: the previous frame's solution (or a start), full vector.
  RetargetFrameResult Solve(const std::vector<Eigen::Vector3d>& human_G,
                            const std::vector<double>& weights, const std::vector<double>& q_prev,
                            double scale, const RetargetOptions& options = {});

  // Sets up the problem Solve solves (the arguments must outlive the calls
  // to Objective), for tests of the objective.
  void Prepare(const std::vector<Eigen::Vector3d>& human_G, const std::vector<double>& weights,
               const std::vector<double>& q_prev, const RetargetOptions& options);
  // The objective and its gradient (independent joints, then s when the
  // options optimise it) at (x, s), after Prepare.
  double Objective(const std::vector<double>& x, double scale, std::vector<double>* gradient);

 private:
  HandKinematics kinematics_;
  std::vector<HandPoint> points_;
  std::vector<RetargetVector> vectors_;
  Eigen::Matrix3d R_GR_;
  // The problem Solve set up.
  const std::vector<Eigen::Vector3d>* human_ = nullptr;
  const std::vector<double>* weights_ = nullptr;
  std::vector<double> x_prev_;
  RetargetOptions options_;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobians_;
  std::vector<Eigen::Vector3d> positions_;
  int evaluations_ = 0;
};

}  // namespace gd::retarget

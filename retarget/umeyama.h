#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gd::retarget {

// y ≈ scale · R · x + t: a similarity transform (Umeyama's c, R, t).
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
};

// The weighted least-squares similarity (Umeyama, TPAMI 1991) taking points
// x_i onto y_i: minimises Σ w_i ‖y_i − (c R x_i + t)‖² / Σ w_i, with R a
// proper rotation. `with_scale` false fixes c = 1 and then t = μ_y − R μ_x
// (not c R μ_x, which some ports get wrong). x, y: 3×N in any common frame;
// w: N non-negative weights, at least three of them positive on points that
// are not collinear (a degenerate input returns the identity rotation).
Similarity FitSimilarity(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                         const Eigen::VectorXd& w, bool with_scale = true);

struct RobustFitOptions {
  bool with_scale = true;
  int iterations = 20;  // reweighting rounds at most
  // Residuals are judged against k · σ̂, σ̂ = 1.4826 · the median residual
  // (a robust spread), with Tukey's biweight: w = (1 − (r / kσ̂)²)² inside, 0
  // beyond. 4.685 is the biweight's usual tuning constant.
  double tukey_k = 4.685;
  double min_sigma = 1e-6;   // m: a floor on σ̂, so exact fits stay finite
  double tolerance = 1e-12;  // stop when no weight changes by more than this
};

struct RobustFitResult {
  Similarity transform;
  Eigen::VectorXd weights;  // the final weights, 0 for rejected points
  double rms_inliers = 0;   // m, over points with weight > 0.5
  int num_inliers = 0;
  int iterations = 0;
};

// FitSimilarity with outliers down-weighted: iteratively reweighted least
// squares from uniform weights. A fraction of wrong correspondences (the
// hand in front of the object, depth edges) then moves the fit little.
RobustFitResult FitSimilarityRobust(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                                    const RobustFitOptions& options = {});

}  // namespace gd::retarget

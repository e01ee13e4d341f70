#include "retarget/umeyama.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

namespace gd::retarget {

Similarity FitSimilarity(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                         const Eigen::VectorXd& w, bool with_scale) {
  Similarity out;
  const double total = w.sum();
  if (x.cols() == 0 || total <= 0) return out;
  const Eigen::Vector3d mu_x = x * w / total;
  const Eigen::Vector3d mu_y = y * w / total;
  const Eigen::Matrix3Xd xc = x.colwise() - mu_x;
  const Eigen::Matrix3Xd yc = y.colwise() - mu_y;
  const double var_x = (xc.colwise().squaredNorm().transpose().cwiseProduct(w)).sum() / total;
  const Eigen::Matrix3d sigma_xy = yc * w.asDiagonal() * xc.transpose() / total;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s(1, 1, 1);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2) = -1;
  out.R = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  out.scale = with_scale && var_x > 0 ? svd.singularValues().dot(s) / var_x : 1.0;
  out.t = mu_y - out.scale * out.R * mu_x;
  return out;
}

RobustFitResult FitSimilarityRobust(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                                    const RobustFitOptions& options) {
  RobustFitResult result;
  const Eigen::Index n = x.cols();
  result.weights = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd residual(n);
  std::vector<double> sorted(n);
  for (int it = 0; it < options.iterations; ++it) {
    result.transform = FitSimilarity(x, y, result.weights, options.with_scale);
    result.iterations = it + 1;
    for (Eigen::Index i = 0; i < n; ++i)
      residual(i) = (y.col(i) - result.transform(x.col(i))).norm();
    std::copy(residual.data(), residual.data() + n, sorted.begin());
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double sigma = std::max(options.min_sigma, 1.4826 * sorted[n / 2]);
    const double c = options.tukey_k * sigma;
    double change = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = residual(i) / c;
      const double w = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
      change = std::max(change, std::abs(w - result.weights(i)));
      result.weights(i) = w;
    }
    if (change <= options.tolerance) break;
  }
  result.transform = FitSimilarity(x, y, result.weights, options.with_scale);
  double sum = 0;
  result.num_inliers = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (result.weights(i) <= 0.5) continue;
    sum += (y.col(i) - result.transform(x.col(i))).squaredNorm();
    ++result.num_inliers;
  }
  result.rms_inliers = result.num_inliers > 0 ? std::sqrt(sum / result.num_inliers) : 0;
  return result;
}

}  // namespace gd::retarget

#include "retarget/umeyama.h"

#include <gtest/gtest.h>

#include <random>

#include "retarget/depth_calibration.h"

namespace gd::retarget {
namespace {

Similarity Known() {
  Similarity s;
  s.scale = 1.37;
  s.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  s.t = Eigen::Vector3d(0.12, -0.4, 0.9);
  return s;
}

Eigen::Matrix3Xd RandomPoints(int n, std::mt19937& random) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = Eigen::Vector3d(u(random), u(random), u(random));
  return x;
}

void ExpectNear(const Similarity& a, const Similarity& b, double tolerance) {
  EXPECT_NEAR(a.scale, b.scale, tolerance);
  EXPECT_LT((a.R - b.R).norm(), tolerance);
  EXPECT_LT((a.t - b.t).norm(), tolerance);
}

TEST(UmeyamaTest, RecoversAKnownSimilarityExactly) {
  std::mt19937 random(1);
  const Similarity truth = Known();
  const Eigen::Matrix3Xd x = RandomPoints(50, random);
  Eigen::Matrix3Xd y(3, x.cols());
  for (int i = 0; i < x.cols(); ++i) y.col(i) = truth(x.col(i));
  ExpectNear(FitSimilarity(x, y, Eigen::VectorXd::Ones(x.cols())), truth, 1e-9);
  // Weights that are not uniform change nothing on exact data.
  Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(x.cols(), 0.1, 3.0);
  ExpectNear(FitSimilarity(x, y, w), truth, 1e-9);
}

TEST(UmeyamaTest, RigidModeKeepsTheScaleOutOfTheTranslation) {
  std::mt19937 random(2);
  Similarity truth = Known();
  truth.scale = 1;
  const Eigen::Matrix3Xd x = RandomPoints(20, random);
  Eigen::Matrix3Xd y(3, x.cols());
  for (int i = 0; i < x.cols(); ++i) y.col(i) = truth(x.col(i));
  ExpectNear(FitSimilarity(x, y, Eigen::VectorXd::Ones(x.cols()), false), truth, 1e-9);
}

TEST(UmeyamaTest, ReflectionsAreNotRotations) {
  std::mt19937 random(3);
  const Eigen::Matrix3Xd x = RandomPoints(30, random);
  Eigen::Matrix3Xd y = x;
  y.row(0) *= -1;  // a mirror image: the best proper rotation has det +1
  const Similarity fit = FitSimilarity(x, y, Eigen::VectorXd::Ones(x.cols()));
  EXPECT_NEAR(fit.R.determinant(), 1.0, 1e-12);
}

TEST(UmeyamaTest, RobustWeightsRejectThirtyPercentOutliers) {
  std::mt19937 random(4);
  const Similarity truth = Known();
  const int n = 200;
  const Eigen::Matrix3Xd x = RandomPoints(n, random);
  Eigen::Matrix3Xd y(3, n);
  std::uniform_real_distribution<double> gross(0.05, 0.3);
  std::normal_distribution<double> noise(0, 0.001);
  std::bernoulli_distribution outlier(0.3);
  int outliers = 0;
  for (int i = 0; i < n; ++i) {
    y.col(i) = truth(x.col(i)) + Eigen::Vector3d(noise(random), noise(random), noise(random));
    if (outlier(random)) {
      y.col(i) += gross(random) * Eigen::Vector3d::Random().normalized();
      ++outliers;
    }
  }
  ASSERT_GT(outliers, 45);
  const Similarity plain = FitSimilarity(x, y, Eigen::VectorXd::Ones(n));
  const RobustFitResult robust = FitSimilarityRobust(x, y);
  // The plain fit is pulled off by the outliers; the robust one is not,
  // to within what 1 mm of noise on 140 points allows.
  EXPECT_GT(std::abs(plain.scale - truth.scale) + (plain.t - truth.t).norm(), 0.01);
  EXPECT_NEAR(robust.transform.scale, truth.scale, 2e-3);
  EXPECT_LT(Eigen::AngleAxisd(robust.transform.R.transpose() * truth.R).angle(), 0.2 * M_PI / 180);
  EXPECT_LT((robust.transform.t - truth.t).norm(), 2e-3);
  EXPECT_NEAR(robust.num_inliers, n - outliers, 5);
  EXPECT_LT(robust.rms_inliers, 0.003);
}

TEST(DepthCalibrationTest, UndoesAnAffineDepthError) {
  // A tilted plane 0.6-0.7 m away, seen whole; the prediction is 1.2 d + 0.05.
  assets::CameraIntrinsics camera{64, 48, 60, 60, 32, 24};
  DepthImage observed{64, 48, std::vector<float>(64 * 48)};
  DepthImage predicted = observed;
  MaskImage mask{64, 48, std::vector<uint8_t>(64 * 48, 1)};
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const double d = 0.6 + 0.1 * u / 63.0;
      observed.depth[v * 64 + u] = static_cast<float>(d);
      predicted.depth[v * 64 + u] = static_cast<float>(1.2 * d + 0.05);
    }
  // A hand in front of a corner of the object: wrong depth there.
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 12; ++u) predicted.depth[v * 64 + u] = 0.3f;
  DepthCalibrationOptions options;
  options.stride = 1;
  const DepthCalibrationResult fit = CalibrateDepth(options, camera, predicted, mask, observed);
  ASSERT_TRUE(fit.calibrated) << fit.reason;
  EXPECT_GT(fit.rms_before, 0.1);
  // An affine depth error is not a similarity, but over this depth range the
  // best similarity brings it within a few millimetres.
  EXPECT_LT(fit.rms_after, 0.004);
  const DepthImage corrected = ApplyDepthCalibration(fit.predicted_to_observed, camera, predicted);
  double worst = 0;
  for (int v = 12; v < 48; ++v)
    for (int u = 12; u < 64; ++u)
      worst = std::max(worst, std::abs(double(corrected.At(u, v)) - observed.At(u, v)));
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(fit.num_inliers, fit.num_points - 100);  // the hand's pixels are down-weighted
}

}  // namespace
}  // namespace gd::retarget

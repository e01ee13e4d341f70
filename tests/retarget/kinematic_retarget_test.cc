#include "retarget/kinematic_retarget.h"

#include <gtest/gtest.h>

#include <random>

#include "retarget/affordance.h"

namespace gd::retarget {
namespace {

// Every fingertip and its chain's jointed bodies, as vectors from the palm:
// enough to pin down every joint of the fingers.
KinematicRetargeter AllPointsRetargeter(const assets::HandModel& hand) {
  HandKinematics kinematics(hand);
  std::vector<HandPoint> points = {{-1, Eigen::Vector3d::Zero()}};
  std::vector<RetargetVector> vectors;
  for (size_t f = 0; f < hand.fingertips.size(); ++f) {
    points.push_back(kinematics.Fingertip(static_cast<int>(f)));
    vectors.push_back({0, static_cast<int>(points.size()) - 1, "tip"});
    for (int b : kinematics.Chain(static_cast<int>(f))) {
      if (kinematics.model()->body_jntnum[b] == 0) continue;
      // A point off the body's origin, so its own joint's turn shows too.
      points.push_back({b, Eigen::Vector3d(0.01, 0.01, 0.01)});
      vectors.push_back({0, static_cast<int>(points.size()) - 1, "link"});
    }
  }
  return KinematicRetargeter(std::move(kinematics), points, vectors);
}

std::vector<double> RandomJoints(const assets::HandModel& hand, std::mt19937& random) {
  std::vector<double> q;
  for (const assets::HandJoint& j : hand.joints) {
    std::uniform_real_distribution<double> u(j.lower + 0.1 * (j.upper - j.lower),
                                             j.upper - 0.1 * (j.upper - j.lower));
    q.push_back(u(random));
  }
  return q;
}

class RetargetKnownAnswer : public ::testing::TestWithParam<std::string> {};

TEST_P(RetargetKnownAnswer, RecoversTheRobotsOwnJointAngles) {
  const assets::HandModel hand = assets::LoadHand(GetParam());
  KinematicRetargeter retargeter = AllPointsRetargeter(hand);
  std::mt19937 random(7);
  RetargetOptions options;
  options.smoothness = 0;
  options.ftol_abs = 1e-16;
  options.max_evaluations = 3000;
  for (int trial = 0; trial < 3; ++trial) {
    const std::vector<double> truth = RandomJoints(hand, random);
    const std::vector<Eigen::Vector3d> targets = retargeter.RobotVectors(truth);
    std::vector<double> start = truth;
    std::uniform_real_distribution<double> offset(-0.15, 0.15);
    for (double& q : start) q += offset(random);
    const RetargetFrameResult r =
        retargeter.Solve(targets, std::vector<double>(targets.size(), 1.0), start, 1.0, options);
    for (size_t j = 0; j < truth.size(); ++j)
      EXPECT_NEAR(r.q[j], truth[j], 1e-3) << hand.joints[j].name << " trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(Hands, RetargetKnownAnswer, ::testing::Values("allegro", "shadow"));

TEST(KinematicRetargetTest, GradientMatchesFiniteDifferences) {
  const assets::HandModel hand = assets::LoadHand("shadow");
  KinematicRetargeter retargeter = AllPointsRetargeter(hand);
  std::mt19937 random(3);
  const std::vector<double> q_prev = RandomJoints(hand, random);
  const std::vector<Eigen::Vector3d> targets = retargeter.RobotVectors(RandomJoints(hand, random));
  std::vector<double> weights;
  for (size_t i = 0; i < targets.size(); ++i) weights.push_back(0.5 + 0.1 * i);
  RetargetOptions options;
  options.optimise_scale = true;
  options.smoothness = 0.01;  // the regulariser must be in the value and the gradient
  retargeter.Prepare(targets, weights, q_prev, options);
  std::vector<double> x = retargeter.kinematics().Independent(RandomJoints(hand, random));
  const double scale = 1.1;
  std::vector<double> gradient(x.size() + 1);
  const double f0 = retargeter.Objective(x, scale, &gradient);
  const double h = 1e-7;
  for (size_t k = 0; k < x.size(); ++k) {
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double numeric =
        (retargeter.Objective(xp, scale, nullptr) - retargeter.Objective(xm, scale, nullptr)) /
        (2 * h);
    EXPECT_NEAR(gradient[k], numeric, 1e-5 + 1e-4 * std::abs(numeric)) << hand.joints[k].name;
  }
  const double numeric_s =
      (retargeter.Objective(x, scale + h, nullptr) - retargeter.Objective(x, scale - h, nullptr)) /
      (2 * h);
  EXPECT_NEAR(gradient.back(), numeric_s, 1e-5 + 1e-4 * std::abs(numeric_s));
  EXPECT_GT(f0, 0);
}

TEST(KinematicRetargetTest, MimicJointsFollowTheirLeaders) {
  const assets::HandModel hand = assets::LoadHand("robotiq-2f85");
  HandKinematics kinematics(hand);
  ASSERT_LT(kinematics.independent().size(), hand.joints.size());
  std::vector<double> x(kinematics.independent().size(), 0.4);
  const std::vector<double> q = kinematics.Expand(x.data());
  const Eigen::MatrixXd D = kinematics.ExpandJacobian(q);
  for (size_t k = 0; k < x.size(); ++k) {
    std::vector<double> xp = x;
    xp[k] += 1e-6;
    const std::vector<double> qp = kinematics.Expand(xp.data());
    for (size_t j = 0; j < q.size(); ++j) EXPECT_NEAR((qp[j] - q[j]) / 1e-6, D(j, k), 1e-4);
  }
}

}  // namespace
}  // namespace gd::retarget

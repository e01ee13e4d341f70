#include "benchmarks/synthetic/synthetic_hand.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_grasp.h"
#include "metrics/object_distance.h"

namespace gd::benchmarks::synthetic {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Isometry3d SomePose() {
  Isometry3d X_OW = Isometry3d::Identity();
  X_OW.linear() = Eigen::AngleAxisd(0.7, Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X_OW.translation() = Vector3d(0.1, -0.2, 0.3);
  return X_OW;
}

HandJoints SomeJoints(const SyntheticHand& hand) {
  HandJoints q;
  for (int i = 0; i < kNumJoints; ++i) {
    const double t = 0.5 + 0.45 * std::sin(1.3 * i + 0.2);
    q[i] = hand.lower_limits()[i] + t * (hand.upper_limits()[i] - hand.lower_limits()[i]);
  }
  return q;
}

TEST(SyntheticHandTest, BoneLengthsOfTheKeypointsAreTheConfiguredOnes) {
  for (double scale : {1.0, 0.85, 1.2}) {
    const SyntheticHand hand(scale);
    const Keypoints keypoints = hand.ForwardKinematics(SomePose(), SomeJoints(hand));
    for (int k = 1; k < kNumKeypoints; ++k) {
      EXPECT_NEAR((keypoints[k] - keypoints[ParentKeypoint(k)]).norm(), hand.BoneLength(k), 1e-12)
          << "bone " << k << " at scale " << scale;
    }
    EXPECT_NEAR(hand.BoneLength(10), scale * SyntheticHand().BoneLength(10), 1e-15);
  }
  // About 19 cm from the wrist to the middle fingertip, along the flat hand.
  const SyntheticHand hand;
  const double length =
      hand.BoneLength(9) + hand.BoneLength(10) + hand.BoneLength(11) + hand.BoneLength(12);
  EXPECT_NEAR(length, 0.19, 0.005);
}

TEST(SyntheticHandTest, JointLimitsClamp) {
  const SyntheticHand hand;
  HandJoints q = HandJoints::Constant(3.0);
  q[JointIndex(Digit::kIndex, 0)] = -3.0;
  const HandJoints clamped = hand.Clamp(q);
  EXPECT_TRUE((clamped.array() <= hand.upper_limits().array()).all());
  EXPECT_TRUE((clamped.array() >= hand.lower_limits().array()).all());
  EXPECT_EQ(clamped[JointIndex(Digit::kIndex, 1)],
            hand.upper_limits()[JointIndex(Digit::kIndex, 1)]);
  EXPECT_EQ(clamped[JointIndex(Digit::kIndex, 0)],
            hand.lower_limits()[JointIndex(Digit::kIndex, 0)]);
  // Anatomical: PIP flexes to 100 degrees at most, and never backwards.
  EXPECT_NEAR(hand.upper_limits()[JointIndex(Digit::kMiddle, 2)], 100 * std::numbers::pi / 180,
              1e-12);
  EXPECT_EQ(hand.lower_limits()[JointIndex(Digit::kMiddle, 2)], 0.0);
  const Keypoints raw = hand.ForwardKinematics(SomePose(), q);
  const Keypoints limited = hand.ForwardKinematics(SomePose(), clamped);
  for (int k = 0; k < kNumKeypoints; ++k) EXPECT_EQ(raw[k], limited[k]) << k;
  const HandJoints inside = SomeJoints(hand);
  EXPECT_EQ(hand.Clamp(inside), inside);
}

TEST(SyntheticHandTest, FlatHandPointsFingersAlongXAndThumbToPlusY) {
  const SyntheticHand hand;
  const Keypoints p = hand.ForwardKinematics(Isometry3d::Identity(), HandJoints::Zero());
  EXPECT_EQ(p[0], Vector3d::Zero());
  EXPECT_NEAR(p[9].y(), 0.0, 1e-15);  // x runs from the wrist to the middle MCP
  for (Digit digit : {Digit::kIndex, Digit::kMiddle, Digit::kRing, Digit::kPinky}) {
    const int mcp = TipKeypoint(digit) - 3;
    for (int k = mcp + 1; k <= mcp + 3; ++k) {
      const Vector3d along = (p[k] - p[k - 1]).normalized();
      EXPECT_NEAR(along.x(), 1.0, 1e-12) << k;
      EXPECT_NEAR(p[k].z(), 0.0, 1e-12) << k;
    }
  }
  for (int k = 1; k <= 4; ++k) EXPECT_GT(p[k].y(), 0.0) << k;
  EXPECT_GT(p[4].y(), p[5].y() + 0.03);  // thumb tip well out on the +y side
  EXPECT_LT(p[17].y(), p[13].y());       // pinky beyond the ring finger, -y
  // Flexion curls toward the palm, -z.
  HandJoints q = HandJoints::Zero();
  q[JointIndex(Digit::kIndex, 1)] = 0.5;
  EXPECT_LT(hand.ForwardKinematics(Isometry3d::Identity(), q)[8].z(), -0.02);
  const HandShape shape = hand.Pose(Isometry3d::Identity(), HandJoints::Zero());
  EXPECT_LT(shape.pads[1].z(), 0.0);
  EXPECT_EQ(shape.palm_normal, -Vector3d::UnitZ());
}

TEST(SyntheticHandTest, SkinDistanceFollowsTheHand) {
  // A 20 cm slab below z = 0; the flat hand above it, palm down.
  assets::TriangleMesh slab;
  slab.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    slab.vertices.col(i) << (i & 1 ? 0.2 : -0.2), (i & 2 ? 0.2 : -0.2), (i & 4 ? 0.0 : -0.05);
  }
  const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                            {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  slab.faces.resize(3, 12);
  for (int f = 0; f < 12; ++f) slab.faces.col(f) << faces[f][0], faces[f][1], faces[f][2];
  const metrics::ObjectDistance object({slab});
  const SyntheticHand hand;
  Isometry3d X_OW = Isometry3d::Identity();
  X_OW.translation() = Vector3d(-0.05, 0, 0.05);
  const double high = SkinSignedDistance(hand.Pose(X_OW, HandJoints::Zero()), object);
  X_OW.translation().z() -= 0.01;
  const double low = SkinSignedDistance(hand.Pose(X_OW, HandJoints::Zero()), object);
  EXPECT_NEAR(high - low, 0.01, 1e-9);
  // The lowest skin is the thumb's base: 12 mm below W, radius 13 mm.
  EXPECT_NEAR(low, 0.04 - 0.012 - 0.013, 1e-9);
  X_OW.translation().z() = 0.0;
  EXPECT_LT(SkinSignedDistance(hand.Pose(X_OW, HandJoints::Zero()), object), -0.01);
}

TEST(SyntheticHandTest, ScaleOutsideRangeIsAnInputError) {
  EXPECT_THROW(SyntheticHand(0.1), gd::InputError);
  EXPECT_THROW(SyntheticHand(NAN), gd::InputError);
}

SynthesisTarget TargetOf(const MiniObject& object, const MiniTask& task) {
  return {object.pieces, object.piece_labels, task.task, task.part, {}};
}

TEST(SyntheticGraspTest, GraspTypesFollowTheTaskPart) {
  std::map<std::string, GraspType> expected = {
      {"mini-mug/drink", GraspType::kPrismatic2Finger},
      {"mini-mug/handover", GraspType::kLargeDiameter},
      {"mini-knife/cut", GraspType::kSmallDiameter},
      {"mini-knife/handover", GraspType::kPrismatic2Finger},
      {"mini-hammer/hammer", GraspType::kMediumWrap},
      {"mini-bottle/open", GraspType::kTripod},
      {"mini-bottle/pour", GraspType::kLargeDiameter},
  };
  for (const MiniObject& object : BuildMiniObjects()) {
    for (const MiniTask& task : object.tasks) {
      const auto it = expected.find(object.code + "/" + task.task);
      if (it == expected.end()) continue;
      EXPECT_EQ(ChooseGraspType(TargetOf(object, task)), it->second) << it->first;
    }
  }
}

TEST(SyntheticGraspTest, FingertipsTouchTheTaskPartInNineTenthsOfTheMiniSuite) {
  const SyntheticHand hand;
  int pairs = 0, touching = 0;
  for (const MiniObject& object : BuildMiniObjects()) {
    for (const MiniTask& task : object.tasks) {
      const auto t0 = std::chrono::steady_clock::now();
      const SyntheticGrasp grasp = SynthesizeGrasp(hand, TargetOf(object, task));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++pairs;
      bool all_required = true;
      std::string line = fmt::format("{:17} {:9} {:7} {:19} {:14}", object.code, task.task,
                                     task.part, ToString(grasp.type), ToString(grasp.status));
      for (const DigitReport& digit : grasp.digits) {
        line += fmt::format(" {:6.1f}", 1e3 * digit.distance_to_part);
        if (digit.required && !(digit.distance_to_part < 0.005)) all_required = false;
      }
      line += fmt::format(" | pen {:.1f} mm, pre-grasp {:.0f} mm, {:.0f} ms",
                          1e3 * grasp.penetration, 1e3 * grasp.pregrasp_clearance, ms);
      std::printf("%s\n", line.c_str());
      touching += all_required;
      EXPECT_LT(grasp.penetration, 0.005) << line;
      EXPECT_EQ(grasp.status == GraspStatus::kOk, grasp.reason.empty()) << line;
      EXPECT_TRUE((grasp.q.array() <= hand.upper_limits().array()).all());
      EXPECT_TRUE((grasp.q.array() >= hand.lower_limits().array()).all());
    }
  }
  EXPECT_EQ(pairs, 11);
  EXPECT_GE(touching, 0.9 * pairs) << touching << " of " << pairs;
}

TEST(SyntheticGraspTest, DeterministicForASeed) {
  const MiniObject bottle = BuildMiniObjects()[5];
  const SynthesisTarget target = TargetOf(bottle, bottle.tasks[0]);
  const SyntheticHand hand;
  GraspOptions options;
  options.seed = 7;
  const SyntheticGrasp a = SynthesizeGrasp(hand, target, options);
  const SyntheticGrasp b = SynthesizeGrasp(hand, target, options);
  EXPECT_EQ(a.X_OW.matrix(), b.X_OW.matrix());
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.num_evaluations, b.num_evaluations);
}

TEST(SyntheticGraspTest, UnknownPartIsAnInputError) {
  const MiniObject mug = BuildMiniObjects()[0];
  SynthesisTarget target = TargetOf(mug, mug.tasks[0]);
  target.part = "spout";
  EXPECT_THROW(SynthesizeGrasp(SyntheticHand(), target), gd::InputError);
  target.part = "handle";
  target.piece_labels.pop_back();
  EXPECT_THROW(ChooseGraspType(target), gd::InputError);
}

TEST(SyntheticTrajectoryTest, ApproachesGraspsAndLifts) {
  const MiniObject hammer = BuildMiniObjects()[2];
  const SyntheticHand hand;
  const SyntheticGrasp grasp = SynthesizeGrasp(hand, TargetOf(hammer, hammer.tasks[0]));
  TrajectoryOptions options;
  const SyntheticTrajectory trajectory = MakeTrajectory(hand, grasp, options);
  ASSERT_EQ(static_cast<int>(trajectory.frames.size()), options.num_frames);
  EXPECT_EQ(trajectory.grasp_frame, options.grasp_frame);

  const metrics::ObjectDistance object(hammer.pieces);
  const TrajectoryFrame& first = trajectory.frames.front();
  EXPECT_GE(SkinSignedDistance(hand.Pose(first.X_OW, first.q), object), 0.05);

  const TrajectoryFrame& held = trajectory.frames[trajectory.grasp_frame];
  EXPECT_TRUE(held.X_OW.isApprox(grasp.X_OW, 1e-12));
  EXPECT_EQ(held.q, grasp.q);
  EXPECT_TRUE(held.X_OM.isApprox(Isometry3d::Identity()));
  const Keypoints expected = hand.ForwardKinematics(grasp.X_OW, grasp.q);
  for (int k = 0; k < kNumKeypoints; ++k) EXPECT_TRUE(held.keypoints_O[k].isApprox(expected[k]));

  for (int i = trajectory.grasp_frame + 1; i < options.num_frames; ++i) {
    const TrajectoryFrame& frame = trajectory.frames[i];
    const TrajectoryFrame& before = trajectory.frames[i - 1];
    EXPECT_GT(frame.X_OW.translation().z(), before.X_OW.translation().z()) << i;
    // The object rides with the hand: the grasp holds in the moving frame.
    EXPECT_TRUE((frame.X_OM.inverse() * frame.X_OW).isApprox(grasp.X_OW, 1e-12)) << i;
  }
  EXPECT_NEAR(trajectory.frames.back().X_OW.translation().z() - grasp.X_OW.translation().z(),
              options.lift_height, 1e-12);
  options.grasp_frame = options.num_frames - 1;
  EXPECT_THROW(MakeTrajectory(hand, grasp, options), gd::InputError);
}

}  // namespace
}  // namespace gd::benchmarks::synthetic

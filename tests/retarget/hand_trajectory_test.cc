#include "retarget/hand_trajectory.h"

#include <gtest/gtest.h>

#include "render/raycast.h"

namespace gd::retarget {
namespace {

// A right hand, palm toward the camera, 0.5 m in front of it, fingers up
// the image and slightly curled: 21 keypoints in the camera frame.
HandKeypoints TrueHand() {
  HandKeypoints k;
  const Eigen::Vector3d wrist(0.0, 0.06, 0.5);
  k[0] = wrist;
  const double base_x[5] = {-0.03, -0.025, 0.0, 0.02, 0.038};
  const double base_y[5] = {-0.02, -0.09, -0.095, -0.089, -0.08};
  const double lengths[5][3] = {{0.045, 0.032, 0.026},
                                {0.041, 0.024, 0.021},
                                {0.045, 0.028, 0.023},
                                {0.042, 0.027, 0.023},
                                {0.033, 0.019, 0.020}};
  for (int d = 0; d < 5; ++d) {
    Eigen::Vector3d p = wrist + Eigen::Vector3d(base_x[d], base_y[d], 0);
    k[4 * d + 1] = p;
    Eigen::Vector3d dir =
        d == 0 ? Eigen::Vector3d(-0.6, -0.8, 0) : Eigen::Vector3d(0.05 * (d - 2), -1, 0);
    for (int s = 0; s < 3; ++s) {
      // Each segment curls a little toward the camera (−z: the palm's side).
      dir = (dir + Eigen::Vector3d(0, 0, -0.25)).normalized();
      p += lengths[d][s] * dir;
      k[4 * d + 2 + s] = p;
    }
  }
  return k;
}

TEST(HandTrajectoryTest, RecoversAKnownScaleAndPoseFromARenderedHand) {
  const assets::CameraIntrinsics camera{160, 120, 160, 160, 80, 60};
  const HandKeypoints truth = TrueHand();
  render::RaycastScene scene({{SkinMesh(MakeKeypointSkin(truth), 12), {0.8, 0.6, 0.5}, 1}});
  const render::RaycastImage image = scene.Render(camera, Eigen::Isometry3d::Identity());
  DepthImage depth{camera.width, camera.height, image.depth};
  MaskImage mask{camera.width, camera.height, std::vector<uint8_t>(image.label.size())};
  for (size_t i = 0; i < image.label.size(); ++i) mask.in[i] = image.label[i] == 1;

  // The estimate: 1.6 times too far (and large), turned 4° and shifted 6 mm.
  const double true_scale = 1 / 1.6;
  Eigen::Isometry3d true_T = Eigen::Isometry3d::Identity();
  true_T.linear() = Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d(0.2, 1, 0.3).normalized())
                        .toRotationMatrix();
  true_T.translation() = Eigen::Vector3d(0.006, -0.003, 0.004);
  HandKeypoints estimate;
  for (int i = 0; i < 21; ++i) estimate[i] = true_T.inverse() * truth[i] / true_scale;

  const HandFrameCorrection c = OptimiseHandFrame({}, camera, estimate, depth, mask);
  ASSERT_TRUE(c.optimised) << c.reason;
  EXPECT_NEAR(c.scale, true_scale, 0.01 * true_scale);
  double worst = 0;
  for (int i = 0; i < 21; ++i) worst = std::max(worst, (c.Apply(estimate[i]) - truth[i]).norm());
  EXPECT_LT(worst, 0.004);
  EXPECT_GT(c.icp_rms_before, 0.05);
  EXPECT_LT(c.icp_rms_after, 0.0015);
  EXPECT_LT(c.depth_rms_after, 0.003);
}

TEST(HandTrajectoryTest, SaysWhyWithoutAHandInTheMask) {
  const assets::CameraIntrinsics camera{16, 12, 16, 16, 8, 6};
  DepthImage depth{16, 12, std::vector<float>(16 * 12, 0.5f)};
  MaskImage mask{16, 12, std::vector<uint8_t>(16 * 12, 0)};
  const HandFrameCorrection c = OptimiseHandFrame({}, camera, TrueHand(), depth, mask);
  EXPECT_FALSE(c.optimised);
  EXPECT_NE(c.reason.find("hand pixels"), std::string::npos);
}

}  // namespace
}  // namespace gd::retarget

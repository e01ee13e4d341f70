#include "render/raycast.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

using gd::render::RaycastImage;
using gd::render::RaycastScene;
using gd::render::RaycastSurface;

gd::assets::CameraIntrinsics Camera() {
  gd::assets::CameraIntrinsics camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = camera.fy = 100;
  camera.cx = 32;
  camera.cy = 24;
  return camera;
}

int Hits(const RaycastImage& image, int label) {
  return static_cast<int>(std::count(image.label.begin(), image.label.end(), label));
}

// A box whose near face is the plane z = 1 m, 0.2 × 0.1 m, straight ahead of
// an OpenCV camera at the origin: pixel centres with |u + ½ − cx| ≤ 10 and
// |v + ½ − cy| ≤ 5 see it, 20 × 10 of them, every one at depth 1.
TEST(RaycastTest, DepthIsAlongTheCameraAxisAndCoversTheProjectedFace) {
  RaycastSurface box;
  box.mesh_W = gd::testing::BoxMesh({-0.1, -0.05, 1.0}, {0.1, 0.05, 1.2});
  box.label = 3;
  const RaycastScene scene({box});
  const RaycastImage image = scene.Render(Camera(), Eigen::Isometry3d::Identity());
  ASSERT_EQ(image.depth.size(), 64u * 48u);
  EXPECT_EQ(Hits(image, 3), 200);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const size_t i = static_cast<size_t>(v) * 64 + u;
      const bool inside = u >= 22 && u <= 41 && v >= 19 && v <= 28;
      EXPECT_EQ(image.label[i], inside ? 3 : -1) << u << "," << v;
      EXPECT_NEAR(image.depth[i], inside ? 1.0 : 0.0, 1e-6) << u << "," << v;
    }
  }
  // Lambert under a light at the camera: the centre pixel's ray is 0.5 px off
  // the axis both ways; the background stays white.
  const double cos_theta = 1 / std::sqrt(1 + 2 * 0.005 * 0.005);
  EXPECT_EQ(image.rgb[3 * (24 * 64 + 32)], std::lround(255 * 0.7 * (0.35 + 0.65 * cos_theta)));
  EXPECT_EQ(image.rgb[0], 255);
}

TEST(RaycastTest, TheNearerSurfaceHidesTheFartherAndTheCameraPoseIsHonoured) {
  RaycastSurface far_box, near_box;
  far_box.mesh_W = gd::testing::BoxMesh({-1, -1, 2.0}, {1, 1, 2.1});
  far_box.label = 1;
  near_box.mesh_W = gd::testing::BoxMesh({-0.05, -0.05, 0.9}, {0.05, 0.05, 1.0});
  near_box.label = 2;
  const RaycastScene scene({far_box, near_box});
  const RaycastImage image = scene.Render(Camera(), Eigen::Isometry3d::Identity());
  const size_t centre = 24 * 64 + 32;
  EXPECT_EQ(image.label[centre], 2);
  EXPECT_NEAR(image.depth[centre], 0.9, 1e-6);
  EXPECT_EQ(image.label[0], 1);
  EXPECT_NEAR(image.depth[0], 2.0, 1e-6);

  // The camera moved 0.5 m back and turned half a turn about its y axis,
  // behind the boxes looking at their far side (+z of the world toward it).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_WC.translation() = Eigen::Vector3d(0, 0, 3.0);
  const RaycastImage behind = scene.Render(Camera(), X_WC);
  EXPECT_EQ(behind.label[centre], 1);
  EXPECT_NEAR(behind.depth[centre], 0.9, 1e-6);  // 3.0 − 2.1
}

TEST(RaycastTest, PngsHoldMillimetresColoursAndMasks) {
  RaycastSurface box;
  box.mesh_W = gd::testing::BoxMesh({-0.1, -0.05, 1.0}, {0.1, 0.05, 1.2});
  box.rgb = {1, 0, 0};
  box.label = 7;
  const RaycastImage image = RaycastScene({box}).Render(Camera(), Eigen::Isometry3d::Identity());
  gd::testing::ScratchDir dir("raycast_png");
  gd::render::WriteDepthPng(dir.path() / "depth/00000.png", image);
  gd::render::WriteRgbPng(dir.path() / "rgb/00000.png", image);
  gd::render::WriteMaskPng(dir.path() / "mask.png", image, {7});
  const cv::Mat depth = cv::imread((dir.path() / "depth/00000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.at<uint16_t>(24, 32), 1000);
  EXPECT_EQ(depth.at<uint16_t>(0, 0), 0);
  const cv::Mat rgb = cv::imread((dir.path() / "rgb/00000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(24, 32), cv::Vec3b(0, 0, 255));  // BGR
  const cv::Mat mask = cv::imread((dir.path() / "mask.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(mask), 200);
}

}  // namespace

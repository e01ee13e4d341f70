// TaskGrasp's gripper frame on our 2F-85: a TaskGrasp pose puts the jaw's
// pinch point at the pose's origin, its approach along the pose's +x and its
// closing direction along +y.

#include <gtest/gtest.h>

#include "assets/scene.h"
#include "assets/taskgrasp.h"
#include "tests/support/meshes.h"

namespace {

TEST(TaskGraspFrameTest, TaskGraspPosesPlaceThe2F85) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::assets::SceneObject object;
  object.pieces = {
      gd::testing::BoxMesh(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01))};
  const auto scene = gd::assets::CompileScene(hand, object, {});
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));

  Eigen::Isometry3d X_OT = Eigen::Isometry3d::Identity();
  X_OT.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_OT.translation() << 0.1, -0.05, 0.2;
  const Eigen::Isometry3d X_OR = X_OT * gd::assets::X_TG() * hand.X_RG.inverse();
  gd::assets::SetHandState(*scene, {X_OR, hand.JointsFromNamed({}, "")}, d.get());

  const int site = gd::assets::SiteId(scene->model.get(), "palm");
  ASSERT_GE(site, 0);
  const Eigen::Vector3d pinch(d->site_xpos[3 * site], d->site_xpos[3 * site + 1],
                              d->site_xpos[3 * site + 2]);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->site_xmat + 9 * site);
  EXPECT_TRUE(pinch.isApprox(X_OT.translation(), 1e-9));
  EXPECT_TRUE(R.col(2).isApprox(X_OT.linear().col(0), 1e-9));  // approach
  EXPECT_TRUE(R.col(1).isApprox(X_OT.linear().col(1), 1e-9));  // closing
  EXPECT_NEAR(gd::assets::X_TG().linear().determinant(), 1.0, 1e-12);
}

}  // namespace

#include "assets/scene.h"

#include <gtest/gtest.h>

#include "assets/error.h"
#include "tests/support/meshes.h"

namespace {

gd::assets::TriangleMesh Cube(double half) {
  return gd::testing::BoxMesh(Eigen::Vector3d::Constant(-half), Eigen::Vector3d::Constant(half));
}

TEST(SceneTest, ComposesHandObjectAndMount) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  gd::assets::SceneObject object;
  object.pieces = {Cube(0.03), Cube(0.02)};
  object.pieces[1].vertices.row(0).array() += 0.05;
  object.mass_kg = 0.2;
  const auto scene = gd::assets::CompileScene(hand, object, {});
  const mjModel* m = scene->model.get();
  EXPECT_EQ(scene->layout.object_geoms.size(), 2u);
  EXPECT_NEAR(m->body_mass[scene->layout.object_body], 0.2, 1e-6);  // float32 vertices
  EXPECT_EQ(scene->layout.hand_joint_qpos.size(), 16u);
  EXPECT_GE(scene->layout.hand_mocap, 0);
  for (int a : scene->layout.hand_actuator) EXPECT_GE(a, 0);
  EXPECT_EQ(m->nu, 16);

  // The root lands where the state says, and the fingertips follow the joints.
  gd::assets::DataPtr d(mj_makeData(m));
  gd::assets::HandState state;
  state.X_WR.translation() << 0.1, -0.2, 0.3;
  state.X_WR.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  state.q = hand.JointsFromNamed({}, "dexgraspnet");
  gd::assets::SetHandState(*scene, state, d.get());
  const int root = scene->layout.hand_root_body;
  EXPECT_TRUE(Eigen::Vector3d(d->xpos[3 * root], d->xpos[3 * root + 1], d->xpos[3 * root + 2])
                  .isApprox(state.X_WR.translation(), 1e-12));
  const int tip = scene->layout.fingertip_body[1];
  const Eigen::Vector3d open(d->xpos[3 * tip], d->xpos[3 * tip + 1], d->xpos[3 * tip + 2]);
  state.q[hand.JointIndex("joint_2.0")] = 1.2;
  gd::assets::SetHandState(*scene, state, d.get());
  EXPECT_GT(
      (Eigen::Vector3d(d->xpos[3 * tip], d->xpos[3 * tip + 1], d->xpos[3 * tip + 2]) - open).norm(),
      0.01);

  // The mocap weld holds the hand where it was put while it simulates.
  mj_resetData(m, d.get());
  gd::assets::SetHandState(*scene, state, d.get());
  for (int i = 0; i < 500; ++i) mj_step(m, d.get());
  EXPECT_LT((Eigen::Vector3d(d->xpos[3 * root], d->xpos[3 * root + 1], d->xpos[3 * root + 2]) -
             state.X_WR.translation())
                .norm(),
            1e-3);
}

TEST(SceneTest, MountWeldAndIntegratorReachTheModel) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  gd::assets::SceneObject object;
  object.pieces = {Cube(0.03)};
  gd::assets::SceneOptions options;
  options.integrator = "RK4";
  options.mount_solref_timeconst = 0.02;
  options.mount_solimp_dmin = 0.9;
  options.mount_solimp_dmax = 0.95;
  options.mount_solimp_width = 0.001;
  const auto scene = gd::assets::CompileScene(hand, object, options);
  const mjModel* m = scene->model.get();
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  ASSERT_EQ(m->neq, 1);
  EXPECT_DOUBLE_EQ(m->eq_solref[0], 0.02);
  EXPECT_DOUBLE_EQ(m->eq_solimp[0], 0.9);
  EXPECT_DOUBLE_EQ(m->eq_solimp[1], 0.95);
  EXPECT_DOUBLE_EQ(m->eq_solimp[2], 0.001);

  const auto plain = gd::assets::CompileScene(hand, object, {});
  EXPECT_EQ(plain->model->opt.integrator, mjINT_IMPLICIT);
  EXPECT_DOUBLE_EQ(plain->model->eq_solref[0], 0.01);
}

TEST(SceneTest, ObjectWithoutVolumeIsAnError) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::assets::SceneObject object;
  EXPECT_THROW(gd::assets::CompileScene(hand, object, {}), gd::InputError);
}

TEST(SceneTest, MeshVolumeOfACube) { EXPECT_NEAR(gd::assets::MeshVolume(Cube(0.5)), 1.0, 1e-12); }

}  // namespace

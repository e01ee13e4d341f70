#include "metrics/object_distance.h"

#include <gtest/gtest.h>

#include "assets/mujoco_util.h"
#include "tests/support/meshes.h"

namespace {

using gd::testing::BoxMesh;

TEST(ObjectDistanceTest, PointsAroundAUnitCube) {
  const gd::metrics::ObjectDistance distance({BoxMesh({0, 0, 0}, {1, 1, 1})});
  EXPECT_NEAR(distance.SignedDistance({0.5, 0.5, 0.5}), -0.5, 1e-9);
  EXPECT_NEAR(distance.SignedDistance({0.5, 0.5, 0.9}), -0.1, 1e-9);
  EXPECT_NEAR(distance.SignedDistance({0.5, 0.5, 1.25}), 0.25, 1e-6);
  EXPECT_NEAR(distance.SignedDistance({2, 2, 1}), std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(distance.SignedDistance({-0.3, 0.5, 0.5}), 0.3, 1e-6);
}

TEST(ObjectDistanceTest, OverlappingPiecesTakeTheDeeperDepth) {
  const gd::metrics::ObjectDistance distance(
      {BoxMesh({0, 0, 0}, {1, 1, 1}), BoxMesh({0.5, 0, 0}, {2, 1, 1})});
  // 0.1 deep in the first piece, 0.4 deep in the second.
  EXPECT_NEAR(distance.Depth({0.9, 0.5, 0.4}), 0.4, 1e-9);
  EXPECT_NEAR(distance.SignedDistance({2.5, 0.5, 0.5}), 0.5, 1e-6);
}

TEST(ObjectDistanceTest, GeomDistancesMatchGeometry) {
  gd::assets::InstallMujocoHandlers();
  // A capsule of radius 0.1 along z at x = 1.5 (a 0.4 gap to the cube) and a
  // sphere of radius 0.2 centred 0.1 inside the cube's top face.
  const char* xml = R"(<mujoco><worldbody>
      <geom name="capsule" type="capsule" size="0.1 0.2" pos="1.6 0.5 0.5"/>
      <geom name="sphere" type="sphere" size="0.2" pos="0.5 0.5 0.9"/>
      <geom name="box" type="box" size="0.05 0.05 0.05" pos="0.5 0.5 0.5"/>
    </worldbody></mujoco>)";
  gd::assets::ModelPtr m = gd::assets::CompileMjcf(xml, {}, "inline");
  gd::assets::DataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  const gd::metrics::ObjectDistance distance({BoxMesh({0, 0, 0}, {1, 1, 1})});
  const Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(distance.GeomSignedDistance(m.get(), d.get(), 0, X_OW), 0.5, 1e-6);
  // The sphere's deepest surface point is 0.3 below the top face (0.1 + 0.2).
  EXPECT_NEAR(distance.GeomSignedDistance(m.get(), d.get(), 1, X_OW), -0.3, 2e-3);
  // A small box wholly inside touches no triangle, yet its surface lies 0.45 deep.
  EXPECT_NEAR(distance.GeomSignedDistance(m.get(), d.get(), 2, X_OW), -0.45, 1e-9);
}

}  // namespace

#include "metrics/object_distance.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <numeric>
#include <string>
#include <vector>

#include "assets/mujoco_util.h"
#include "metrics/success_protocol.h"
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

TEST(ObjectDistanceTest, TheCullingBoundNeverHidesAGeomNearerThanAsked) {
  gd::assets::InstallMujocoHandlers();
  // Capsules and boxes in many poses around an L of two boxes: wherever the
  // exact distance is within `beyond`, the culled query gives it exactly;
  // past it, the culled answer is a lower bound, still past `beyond`.
  std::string geoms;
  for (int i = 0; i < 60; ++i) {
    const double x = -0.4 + 0.03 * i, y = 0.5 + 0.2 * std::sin(i),
                 z = 1.0 + 0.3 * std::cos(0.7 * i);
    geoms +=
        i % 2
            ? fmt::format(R"(<geom type="capsule" size="0.05 0.1" pos="{} {} {}" euler="{} 0 0"/>)",
                          x, y, z, 0.3 * i)
            : fmt::format(
                  R"(<geom type="box" size="0.04 0.06 0.02" pos="{} {} {}" euler="0 {} 0"/>)", x, y,
                  z, 0.2 * i);
  }
  gd::assets::ModelPtr m = gd::assets::CompileMjcf(
      "<mujoco><worldbody>" + geoms + "</worldbody></mujoco>", {}, "inline");
  gd::assets::DataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  const gd::metrics::ObjectDistance distance(
      {BoxMesh({0, 0, 0}, {1, 1, 1}), BoxMesh({0, 0, 1}, {0.3, 1, 1.4})});
  const Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();
  int near = 0, culled = 0;
  for (double beyond : {0.0, 0.02, 0.1}) {
    for (int g = 0; g < m->ngeom; ++g) {
      const double exact = distance.GeomSignedDistance(m.get(), d.get(), g, X_OW);
      const double fast = distance.GeomSignedDistance(m.get(), d.get(), g, X_OW, beyond);
      const auto gap = distance.GeomGap(m.get(), d.get(), g, X_OW, beyond);
      if (exact <= beyond) {
        ++near;
        EXPECT_EQ(fast, exact) << g;
        EXPECT_EQ(gap.distance, distance.GeomGap(m.get(), d.get(), g, X_OW).distance) << g;
      } else {
        EXPECT_GT(fast, beyond) << g;
        EXPECT_LE(fast, exact + 1e-12) << g;
        EXPECT_GT(gap.distance, beyond) << g;
        culled += fast != exact;
      }
    }
  }
  // The poses reach both sides of each bound.
  EXPECT_GT(near, 10);
  EXPECT_GT(culled, 10);
}

// Whether face f of `mesh` lies in the plane coordinate[axis] = value and
// holds (u, v), the point's other two coordinates in axis order.
bool FaceHolds(const gd::assets::TriangleMesh& mesh, int f, int axis, double value, double u,
               double v) {
  const int iu = (axis + 1) % 3, iv = (axis + 2) % 3;
  Eigen::Vector3d c[3];
  for (int i = 0; i < 3; ++i) {
    c[i] = mesh.vertices.col(mesh.faces(i, f));
    if (c[i][axis] != value) return false;
  }
  const auto side = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (b[iu] - a[iu]) * (v - a[iv]) - (b[iv] - a[iv]) * (u - a[iu]);
  };
  const double s0 = side(c[0], c[1]), s1 = side(c[1], c[2]), s2 = side(c[2], c[0]);
  return (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
}

// The nearest points are both in O, for geoms placed and turned in W and an
// object frame that is not W: a sphere 2 cm off the cube's +y face, in a body
// turned 180° about x (FCL reports its point in the sphere's own frame), and a
// box 1 cm under the -z face, turned 90° about z.
TEST(ObjectDistanceTest, GapPointsAreInTheObjectFrame) {
  gd::assets::InstallMujocoHandlers();
  const char* xml = R"(<mujoco><worldbody>
      <body pos="1.5 1.57 0.5" quat="0 1 0 0">
        <geom name="sphere" type="sphere" size="0.05"/>
      </body>
      <body pos="1.4 0.6 -0.03" quat="0.7071068 0 0 0.7071068">
        <geom name="box" type="box" size="0.02 0.02 0.02"/>
      </body>
    </worldbody></mujoco>)";
  gd::assets::ModelPtr m = gd::assets::CompileMjcf(xml, {}, "inline");
  gd::assets::DataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  const gd::metrics::ObjectDistance distance({BoxMesh({0, 0, 0}, {1, 1, 1})});
  Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();
  X_OW.translation() << -1, 0, 0;  // the object sits at x = 1 in W
  const auto sphere = distance.GeomGap(m.get(), d.get(), 0, X_OW);
  EXPECT_NEAR(sphere.distance, 0.52, 1e-6);
  EXPECT_NEAR((sphere.p_object - Eigen::Vector3d(0.5, 1, 0.5)).norm(), 0, 1e-6);
  EXPECT_NEAR((sphere.p_geom - Eigen::Vector3d(0.5, 1.52, 0.5)).norm(), 0, 1e-6);
  const auto box = distance.GeomGap(m.get(), d.get(), 1, X_OW);
  EXPECT_NEAR(box.distance, 0.01, 1e-6);
  EXPECT_NEAR(box.p_object.z(), 0, 1e-6);
  EXPECT_NEAR(box.p_geom.z(), -0.01, 1e-6);
  EXPECT_NEAR(box.p_geom.x(), box.p_object.x(), 1e-6);
  EXPECT_NEAR(box.p_geom.y(), box.p_object.y(), 1e-6);
}

TEST(ObjectDistanceTest, ContactsPerFaceNameTheNearestTriangle) {
  gd::assets::InstallMujocoHandlers();
  // The unit cube in two pieces split at x = 0.5. A sphere 2 cm above the
  // top of the second piece at (0.8, 0.3), a box 1 cm off the first piece's
  // x = 0 side at (y, z) = (0.2, 0.7), both clear of the faces' diagonals;
  // a sphere far above.
  const char* xml = R"(<mujoco><worldbody>
      <geom name="near_top" type="sphere" size="0.05" pos="0.8 0.3 1.07"/>
      <geom name="near_side" type="box" size="0.02 0.02 0.02" pos="-0.03 0.2 0.7"/>
      <geom name="far" type="sphere" size="0.05" pos="0.8 0.3 1.5"/>
    </worldbody></mujoco>)";
  gd::assets::ModelPtr m = gd::assets::CompileMjcf(xml, {}, "inline");
  gd::assets::DataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  const std::vector<gd::assets::TriangleMesh> pieces = {BoxMesh({0, 0, 0}, {0.5, 1, 1}),
                                                        BoxMesh({0.5, 0, 0}, {1, 1, 1})};
  const gd::metrics::ObjectDistance distance(pieces);
  ASSERT_EQ(distance.num_faces(), 24);
  const Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();

  const gd::metrics::ObjectDistance::Gap gap = distance.GeomGap(m.get(), d.get(), 0, X_OW);
  EXPECT_NEAR(gap.distance, 0.02, 1e-6);
  ASSERT_GE(gap.face, 12);
  EXPECT_TRUE(FaceHolds(pieces[1], gap.face - 12, 2, 1.0, 0.8, 0.3)) << gap.face;

  const std::vector<int> counts = distance.ContactsPerFace(m.get(), d.get(), {0, 1, 2}, X_OW, 0.03);
  ASSERT_EQ(counts.size(), 24u);
  std::vector<std::string> labels;
  for (int f = 0; f < 24; ++f) {
    const bool top = f >= 12 && FaceHolds(pieces[1], f - 12, 2, 1.0, 0.8, 0.3);
    const bool side = f < 12 && FaceHolds(pieces[0], f, 0, 0.0, 0.2, 0.7);
    EXPECT_EQ(counts[f], top || side ? 1 : 0) << "face " << f;
    labels.push_back(top ? "top" : side ? "side" : "body");
  }
  // Nearer than 2 cm only the box counts.
  const std::vector<int> tight = distance.ContactsPerFace(m.get(), d.get(), {0, 1, 2}, X_OW, 0.015);
  EXPECT_EQ(std::accumulate(tight.begin(), tight.end(), 0), 1);

  // The per-face counts plug into PIA as per-piece counts do: half the
  // contacts on the part is enough.
  EXPECT_EQ(gd::metrics::PartIdentification(counts, labels, "top"), 1.0);
  EXPECT_EQ(gd::metrics::PartIdentification(tight, labels, "top"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification(tight, labels, "side"), 1.0);
}

}  // namespace

#include "retarget/contact_refinement.h"

#include <gtest/gtest.h>

#include "assets/scene.h"

namespace gd::retarget {
namespace {

assets::TriangleMesh Box(const Eigen::Isometry3d& X, const Eigen::Vector3d& half) {
  assets::TriangleMesh box;
  box.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i)
    box.vertices.col(i) =
        X * Eigen::Vector3d((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                            (i & 4 ? 1 : -1) * half.z());
  box.faces.resize(3, 12);
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (int f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) box.faces(k, f) = faces[f][k];
  return box;
}

// The deepest hand-object penetration MuJoCo finds (m, ≥ 0): an independent
// check of the refinement's own sampled depths.
double MujocoPenetration(const assets::HandModel& hand,
                         const std::vector<assets::TriangleMesh>& pieces,
                         const Eigen::Isometry3d& X_OR, const std::vector<double>& q) {
  assets::SceneObject object;
  object.pieces = pieces;
  assets::SceneOptions options;
  options.mount = assets::HandMount::kFree;
  options.object_free = false;
  const auto scene = assets::CompileScene(hand, object, options);
  assets::DataPtr data(mj_makeData(scene->model.get()));
  assets::SetHandState(*scene, {X_OR, q}, data.get());
  mj_collision(scene->model.get(), data.get());
  double deepest = 0;
  for (int i = 0; i < data->ncon; ++i) deepest = std::max(deepest, -data->contact[i].dist);
  return deepest;
}

TEST(ContactRefinementTest, LandsFingertipsOnTargetsWithoutPenetrating) {
  const assets::HandModel hand = assets::LoadHand("allegro");
  HandKinematics kinematics(hand);
  // A pinch: thumb and index flexed toward each other, each tip touching
  // a block whose face is tangent to the fingertip's pad at the tip point.
  std::vector<double> q_true = hand.OpenJoints();
  const auto set = [&](const char* name, double value) { q_true[hand.JointIndex(name)] = value; };
  set("joint_1.0", 0.9);
  set("joint_2.0", 0.6);
  set("joint_3.0", 0.4);
  set("joint_12.0", 1.2);
  set("joint_13.0", 0.3);
  set("joint_14.0", 0.5);
  set("joint_15.0", 0.5);
  kinematics.SetJoints(q_true);
  std::vector<assets::TriangleMesh> blocks;
  std::vector<ContactTarget> targets;
  for (const char* finger : {"thumb", "index"}) {
    int f = 0;
    while (hand.fingertips[f].finger != finger) ++f;
    const HandPoint tip = kinematics.Fingertip(f);
    const Eigen::Vector3d p = kinematics.Position(tip);
    // The pad's outward normal at the tip point: from the tip body's origin through it.
    const Eigen::Vector3d n =
        (p - kinematics.Position({tip.body, Eigen::Vector3d::Zero()})).normalized();
    Eigen::Isometry3d X_OB = Eigen::Isometry3d::Identity();
    X_OB.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), n).toRotationMatrix();
    X_OB.translation() = p + 0.01 * n;
    blocks.push_back(Box(X_OB, {0.01, 0.015, 0.015}));
    targets.push_back({tip, p});
  }
  ASSERT_LT(MujocoPenetration(hand, blocks, Eigen::Isometry3d::Identity(), q_true), 0.0005);

  // Start off the answer: two joints of each finger and the wrist.
  std::vector<double> q_start = q_true;
  for (const char* name : {"joint_1.0", "joint_2.0", "joint_13.0", "joint_14.0"})
    q_start[hand.JointIndex(name)] -= 0.15;
  Eigen::Isometry3d X_start = Eigen::Isometry3d::Identity();
  X_start.translation() = Eigen::Vector3d(0.006, -0.004, 0.005);
  X_start.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();

  PenetrationQuery penetration(hand, blocks);
  const ContactRefinementResult r =
      RefineContacts({}, kinematics, penetration, X_start, q_start, targets);
  ASSERT_EQ(r.distance_after.size(), 2u);
  EXPECT_GT(r.distance_before[0] + r.distance_before[1], 0.01);
  EXPECT_LT(r.distance_after[0], 0.002);
  EXPECT_LT(r.distance_after[1], 0.002);
  EXPECT_LT(r.penetration_after, 0.001);
  EXPECT_LT(MujocoPenetration(hand, blocks, r.X_OR, r.q), 0.001);
}

TEST(AntipodalTest, TurnsTheClosingAxisAcrossAThinPart) {
  // A 3 cm thick slab (the part) beside another piece (not to be pinched).
  const assets::TriangleMesh slab = Box(Eigen::Isometry3d::Identity(), {0.06, 0.015, 0.04});
  Eigen::Isometry3d X_other = Eigen::Isometry3d::Identity();
  X_other.translation() = Eigen::Vector3d(0.12, 0, 0);
  const ConvexObject object({slab, Box(X_other, {0.05, 0.05, 0.05})}, {"handle", "body"});
  // The demonstrated pinch: approaching from above, closing 30° off the slab's normal (+y).
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();
  X_OG.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                  Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_OG.translation() = Eigen::Vector3d(0.01, 0.004, 0.02);
  const AntipodalResult r = RefineAntipodal({}, object, "handle", X_OG);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_NEAR(r.width, 0.03, 1e-9);
  EXPECT_LT(r.antipodal_angle, 1e-6);
  EXPECT_NEAR(std::abs(r.X_OG.linear().col(1).dot(Eigen::Vector3d::UnitY())), 1.0, 1e-9);
  EXPECT_NEAR(r.X_OG.translation().y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace gd::retarget

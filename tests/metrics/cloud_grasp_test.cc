// A hand posed against a point cloud: the points between a jaw's pads (and so
// PIA on a part-labelled cloud), the points near fingertips, and the points
// inside hand geoms.

#include "metrics/cloud_grasp.h"

#include <gtest/gtest.h>

#include <numeric>

#include "assets/error.h"
#include "metrics/success_protocol.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

using gd::metrics::CloudContactRule;
using gd::metrics::CloudGraspOptions;
using gd::metrics::CloudGraspResult;
using gd::metrics::EvaluateCloudGrasp;

// The open 2F-85 (q = 0) in its grasp frame G (the pinch point, +y closing,
// +z approach), worked out by hand from robotiq_2f85.xml: the pads' centres
// lie at y = ±(0.0132 + 0.055 - 0.0215) and z = 0.0609 + 0.0375 + 0.03227 -
// 0.14388 (the palm site); the pads are boxes of half sizes 0.011 across,
// 0.004 thick along y and 0.01875 along z; the fingertip sites sit on the
// pads' inner faces.
constexpr double kPadY = 0.0467;
constexpr double kPadZ = -0.01321;
constexpr double kPadHalfX = 0.011, kPadHalfY = 0.004, kPadHalfZ = 0.01875;
constexpr double kTipY = kPadY - kPadHalfY;

Eigen::Isometry3d Pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = p;
  return X;
}

Eigen::Matrix3Xd Columns(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
  return m;
}

int Sum(const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0); }

// A hand in a scene with a small box. Points are written in a cloud frame C
// (the hand's grasp frame G at its first pose) and handed over in the object
// frame, which sits at a pose of its own (the stage only sees X_WO).
class PosedHand {
 public:
  explicit PosedHand(const std::string& name) : hand_(gd::assets::LoadHand(name)) {
    gd::assets::SceneObject object;
    object.pieces = {
        gd::testing::BoxMesh(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01))};
    scene_ = gd::assets::CompileScene(hand_, object, {});
    d_.reset(mj_makeData(scene_->model.get()));
    MoveTo(Eigen::Isometry3d::Identity());
  }

  // Puts the grasp frame at X_CG.
  void MoveTo(const Eigen::Isometry3d& X_CG) {
    gd::assets::SetHandState(
        *scene_, {X_WC_ * X_CG * hand_.X_RG.inverse(), hand_.JointsFromNamed({}, "")}, d_.get());
  }

  CloudGraspResult Evaluate(const CloudGraspOptions& options,
                            const std::vector<Eigen::Vector3d>& points_C) const {
    const Eigen::Matrix3Xd points_O = X_WO_.inverse() * X_WC_ * Columns(points_C);
    return EvaluateCloudGrasp(options, *scene_, hand_, d_.get(), points_O, X_WO_);
  }

  const gd::assets::CompiledScene& scene() const { return *scene_; }
  const mjData* data() const { return d_.get(); }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }

 private:
  gd::assets::HandModel hand_;
  std::shared_ptr<const gd::assets::CompiledScene> scene_;
  gd::assets::DataPtr d_;
  const Eigen::Isometry3d X_WC_ = Pose(0.6, {1, -2, 0.5}, {0.2, 0.1, -0.3});
  const Eigen::Isometry3d X_WO_ = Pose(-0.4, {0.3, 1, 1}, {-0.05, 0.02, 0.1});
};

CloudGraspOptions Rule(CloudContactRule rule) {
  CloudGraspOptions options;
  options.rule = rule;
  return options;
}

// 11 × 9 × 7 points across the gap, inside the pads' lateral extent.
std::vector<Eigen::Vector3d> Slab() {
  std::vector<Eigen::Vector3d> points;
  for (int i = -5; i <= 5; ++i)
    for (int j = -4; j <= 4; ++j)
      for (int k = -3; k <= 3; ++k) points.emplace_back(0.002 * i, 0.01 * j, kPadZ + 0.006 * k);
  return points;
}

TEST(CloudGraspTest, TheTestsPadGeometryMatchesTheModel) {
  const PosedHand jaw("robotiq-2f85");
  const mjModel* m = jaw.scene().model.get();
  for (const auto& [name, y] : {std::pair{"left_pad", -kPadY}, std::pair{"right_pad", kPadY}}) {
    const int g = mj_name2id(m, mjOBJ_GEOM, name);
    ASSERT_GE(g, 0);
    const Eigen::Vector3d p_W(jaw.data()->geom_xpos[3 * g], jaw.data()->geom_xpos[3 * g + 1],
                              jaw.data()->geom_xpos[3 * g + 2]);
    EXPECT_TRUE((jaw.X_WC().inverse() * p_W).isApprox(Eigen::Vector3d(0, y, kPadZ), 1e-9)) << name;
  }
}

TEST(CloudGraspTest, PointsOfASlabBetweenThePadsAreBetweenAndOthersAreNot) {
  PosedHand jaw("robotiq-2f85");
  std::vector<Eigen::Vector3d> points = Slab();
  const size_t n_slab = points.size();
  ASSERT_EQ(n_slab, 693u);
  // 2 cm beyond the pads' lateral extent, then beyond each pad along the closing axis.
  const std::vector<Eigen::Vector3d> lateral = {{kPadHalfX + 0.02, 0, kPadZ},
                                                {-kPadHalfX - 0.02, 0, kPadZ},
                                                {0, 0, kPadZ + kPadHalfZ + 0.02},
                                                {0, 0, kPadZ - kPadHalfZ - 0.02}};
  points.insert(points.end(), lateral.begin(), lateral.end());
  points.push_back({0, kPadY + 0.002, kPadZ});
  points.push_back({0, -kPadY - 0.002, kPadZ});

  const CloudGraspResult result = jaw.Evaluate(Rule(CloudContactRule::kBetweenPads), points);
  EXPECT_EQ(result.rule, CloudContactRule::kBetweenPads);
  ASSERT_EQ(result.contacts_per_point.size(), points.size());
  EXPECT_EQ(result.n_contact_points, 693);
  EXPECT_EQ(Sum(result.contacts_per_point), 693);
  for (size_t i = 0; i < points.size(); ++i)
    EXPECT_EQ(result.contacts_per_point[i], i < n_slab ? 1 : 0) << "point " << i;
  const mjModel* m = jaw.scene().model.get();
  ASSERT_EQ(result.pad_geoms.size(), 2u);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_GEOM, result.pad_geoms[0]), "left_pad");
  EXPECT_STREQ(mj_id2name(m, mjOBJ_GEOM, result.pad_geoms[1]), "right_pad");
  EXPECT_TRUE(result.reason.empty()) << result.reason;

  // A margin past 2 cm takes in the four lateral points, not those beyond the pads.
  CloudGraspOptions wide = Rule(CloudContactRule::kBetweenPads);
  wide.pad_margin = 0.025;
  EXPECT_EQ(jaw.Evaluate(wide, points).n_contact_points, 693 + 4);

  // The slab moved clear of the jaw leaves nothing between the pads, and says so.
  for (Eigen::Vector3d& p : points) p.z() += 0.1;
  const CloudGraspResult away = jaw.Evaluate(Rule(CloudContactRule::kAuto), points);
  EXPECT_EQ(away.rule, CloudContactRule::kBetweenPads);
  EXPECT_EQ(away.n_contact_points, 0);
  EXPECT_NE(away.reason.find("between the pads"), std::string::npos) << away.reason;
}

TEST(CloudGraspTest, PartIdentificationFollowsTheGripperFromHandleToBody) {
  PosedHand jaw("robotiq-2f85");
  std::vector<Eigen::Vector3d> points = Slab();
  std::vector<std::string> labels(points.size(), "handle");
  // 5 × 5 × 5 body points ahead of the pinch point, beyond the pads' reach.
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = 0; k < 5; ++k) {
        points.emplace_back(0.01 * i, 0.01 * j, 0.03 + 0.01 * k);
        labels.push_back("body");
      }
  const CloudGraspOptions options = Rule(CloudContactRule::kAuto);

  const CloudGraspResult on_handle = jaw.Evaluate(options, points);
  EXPECT_EQ(on_handle.n_contact_points, 693);
  EXPECT_EQ(gd::metrics::PartIdentification(on_handle.contacts_per_point, labels, "handle"), 1.0);
  EXPECT_EQ(gd::metrics::PartIdentification(on_handle.contacts_per_point, labels, "body"), 0.0);

  // 5 cm further along the approach the pads span z in [0.018, 0.056] of the
  // old frame: body points with |x| <= 0.011 and z in {0.03, 0.04, 0.05}.
  jaw.MoveTo(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.05)));
  const CloudGraspResult on_body = jaw.Evaluate(options, points);
  EXPECT_EQ(on_body.n_contact_points, 3 * 5 * 3);
  EXPECT_EQ(gd::metrics::PartIdentification(on_body.contacts_per_point, labels, "handle"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification(on_body.contacts_per_point, labels, "body"), 1.0);
}

TEST(CloudGraspTest, PointsInsideJawGeomsAreCountedWithTheirDepth) {
  const PosedHand jaw("robotiq-2f85");
  // The housing: a box of half sizes (0.02, 0.04, 0.03) centred 0.03 above the
  // base, which is 0.14388 behind G.
  const std::vector<Eigen::Vector3d> points = {
      {0, kPadY, kPadZ},                   // the right pad's centre: depth = half thickness
      {kPadHalfX - 0.0015, kPadY, kPadZ},  // 1.5 mm inside its side face
      {0.005, 0.01, 0.03 - 0.14388},       // in the housing, 15 mm inside along x
      {0, kTipY - 0.001, kPadZ},           // 1 mm short of the pad's inner face
      {kPadHalfX + 0.001, kPadY, kPadZ},   // 1 mm past its side
      {0, 0, 0.05}};                       // in front of the jaw
  const CloudGraspResult result = jaw.Evaluate({}, points);
  EXPECT_EQ(result.n_colliding, 3);
  ASSERT_EQ(result.depth_per_point.size(), points.size());
  EXPECT_NEAR(result.depth_per_point[0], kPadHalfY, 1e-9);
  EXPECT_NEAR(result.depth_per_point[1], 0.0015, 1e-9);
  EXPECT_NEAR(result.depth_per_point[2], 0.015, 1e-9);
  for (size_t i = 3; i < points.size(); ++i) EXPECT_EQ(result.depth_per_point[i], 0) << i;
  EXPECT_NEAR(result.penetration_max, 0.015, 1e-9);
  const std::map<std::string, int> expected = {{"housing", 1}, {"right_pad", 2}};
  EXPECT_EQ(result.colliding_per_geom, expected);

  // A 2 mm margin takes in the two points 1 mm outside the pad, at depth 0.
  CloudGraspOptions margin;
  margin.collision_margin = 0.002;
  const CloudGraspResult near = jaw.Evaluate(margin, points);
  EXPECT_EQ(near.n_colliding, 5);
  EXPECT_EQ(near.colliding_per_geom.at("right_pad"), 4);
  EXPECT_NEAR(near.penetration_max, 0.015, 1e-9);
}

TEST(CloudGraspTest, PrimitiveAndMeshGeomsHaveExactDepths) {
  // A hand of one geom per solid type, laid out along x; the mesh is the box
  // [0.4, 0.42] × [0, 0.03] × [0, 0.04] given by its corners only (MuJoCo
  // builds the hull), off its own centroid.
  const gd::testing::ScratchDir dir("cloud_grasp");
  const auto file = dir.path() / "shapes.xml";
  gd::testing::WriteFile(file, R"(<mujoco model="shapes">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <mesh name="brick" vertex="0 0 0  0.02 0 0  0 0.03 0  0.02 0.03 0
                               0 0 0.04  0.02 0 0.04  0 0.03 0.04  0.02 0.03 0.04"/>
  </asset>
  <worldbody>
    <body name="palm">
      <geom name="sphere" type="sphere" size="0.01"/>
      <geom name="capsule" type="capsule" size="0.01 0.02" pos="0.1 0 0"/>
      <geom name="cylinder" type="cylinder" size="0.01 0.02" pos="0.2 0 0"/>
      <geom name="ellipsoid" type="ellipsoid" size="0.01 0.02 0.03" pos="0.3 0 0"/>
      <geom name="brick" type="mesh" mesh="brick" pos="0.4 0 0"/>
      <body name="finger" pos="0 0.1 0">
        <joint name="slide" type="slide" axis="1 0 0" range="0 0.01"/>
        <geom name="tip" type="sphere" size="0.005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)");
  const gd::assets::HandModel hand = gd::assets::LoadHand(file.string());
  gd::assets::SceneObject object;
  object.pieces = {
      gd::testing::BoxMesh(Eigen::Vector3d::Constant(1), Eigen::Vector3d::Constant(1.01))};
  const auto scene = gd::assets::CompileScene(hand, object, {});
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  const Eigen::Isometry3d X_WR = Pose(1.1, {0.2, 0.7, -1}, {0.3, -0.2, 0.5});
  gd::assets::SetHandState(*scene, {X_WR, {0.0}}, d.get());

  struct Probe {
    Eigen::Vector3d p_R;
    double depth;  // 0: outside
  };
  const std::vector<Probe> probes = {
      {{0.003, 0.004, 0}, 0.005},     // sphere: r - |p|
      {{0.1, 0, 0.025}, 0.005},       // capsule, in its end cap: r - distance to the axis end
      {{0.1, 0.0105, 0}, 0},          // beside the capsule
      {{0.2, 0.003, 0.016}, 0.004},   // cylinder, nearer its flat end
      {{0.2, 0.0, 0.0205}, 0},        // beyond that end
      {{0.3 + 0.007, 0, 0}, 0.003},   // ellipsoid, along its shortest semi-axis
      {{0.3, 0.0, 0.031}, 0},         // beyond its longest
      {{0.417, 0.015, 0.02}, 0.003},  // brick, 3 mm inside its +x face
      {{0.405, 0.029, 0.02}, 0.001},  // 1 mm inside its +y face
      {{0.421, 0.015, 0.02}, 0},      // 1 mm past its +x face
  };
  std::vector<Eigen::Vector3d> points_W;
  for (const Probe& probe : probes) points_W.push_back(X_WR * probe.p_R);
  const CloudGraspResult result = EvaluateCloudGrasp({}, *scene, hand, d.get(), Columns(points_W),
                                                     Eigen::Isometry3d::Identity());
  for (size_t i = 0; i < probes.size(); ++i)
    EXPECT_NEAR(result.depth_per_point[i], probes[i].depth, 1e-9) << "probe " << i;
  EXPECT_EQ(result.n_colliding, 6);
  const std::map<std::string, int> expected = {
      {"brick", 2}, {"capsule", 1}, {"cylinder", 1}, {"ellipsoid", 1}, {"sphere", 1}};
  EXPECT_EQ(result.colliding_per_geom, expected);
}

TEST(CloudGraspTest, FingertipsCountThePointsWithinTheirDistance) {
  const PosedHand jaw("robotiq-2f85");
  const std::vector<Eigen::Vector3d> points = {{0, kTipY, kPadZ},
                                               {0, kTipY - 0.004, kPadZ},
                                               {0, kTipY - 0.006, kPadZ},
                                               {0, -kTipY, kPadZ + 0.0049},
                                               {0, 0, kPadZ}};
  CloudGraspOptions options = Rule(CloudContactRule::kNearFingertips);
  options.fingertip_distance = 0.005;
  const CloudGraspResult result = jaw.Evaluate(options, points);
  EXPECT_EQ(result.rule, CloudContactRule::kNearFingertips);
  EXPECT_EQ(result.contacts_per_point, (std::vector<int>{1, 1, 0, 1, 0}));
  EXPECT_EQ(result.n_contact_points, 3);
  // Both tips are kTipY from the midpoint between them.
  options.fingertip_distance = kTipY + 1e-6;
  EXPECT_EQ(jaw.Evaluate(options, points).contacts_per_point[4], 2);
}

TEST(CloudGraspTest, ADexterousHandFallsBackToFingertipsAndRefusesPads) {
  const PosedHand allegro("allegro");
  const mjModel* m = allegro.scene().model.get();
  // Points at the tip sites, and 1 cm off each along the world x.
  std::vector<Eigen::Vector3d> points_C;
  for (const char* site : {"tip_thumb", "tip_index", "tip_middle", "tip_ring"}) {
    const int s = gd::assets::SiteId(m, site);
    ASSERT_GE(s, 0) << site;
    const Eigen::Vector3d p_W(allegro.data()->site_xpos[3 * s],
                              allegro.data()->site_xpos[3 * s + 1],
                              allegro.data()->site_xpos[3 * s + 2]);
    points_C.push_back(allegro.X_WC().inverse() * p_W);
    points_C.push_back(allegro.X_WC().inverse() * (p_W + Eigen::Vector3d(0.01, 0, 0)));
  }
  const CloudGraspResult result = allegro.Evaluate({}, points_C);
  EXPECT_EQ(result.rule, CloudContactRule::kNearFingertips);
  EXPECT_EQ(result.contacts_per_point, (std::vector<int>{1, 0, 1, 0, 1, 0, 1, 0}));
  EXPECT_TRUE(result.pad_geoms.empty());
  EXPECT_NE(result.reason.find("4 fingertips"), std::string::npos) << result.reason;

  try {
    allegro.Evaluate(Rule(CloudContactRule::kBetweenPads), points_C);
    FAIL() << "expected an InputError";
  } catch (const gd::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("exactly two fingertips"), std::string::npos) << what;
    EXPECT_NE(what.find("has 4"), std::string::npos) << what;
  }
}

}  // namespace

#include "metrics/success_protocol.h"

#include <gtest/gtest.h>

#include <cmath>

#include "assets/error.h"
#include "tests/support/meshes.h"

namespace {

using gd::metrics::GraspVerdict;

struct AllegroAndCube {
  gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  gd::assets::SceneObject object;
  std::shared_ptr<const gd::assets::CompiledScene> scene;
  std::unique_ptr<gd::metrics::ObjectDistance> distance;
  gd::assets::DataPtr d;

  AllegroAndCube() {
    protocol.test_time = 0.2;
    protocol.settle_time = 0;
    object.pieces = {
        gd::testing::BoxMesh(Eigen::Vector3d::Constant(-0.03), Eigen::Vector3d::Constant(0.03))};
    gd::metrics::ApplyToObject(protocol, object);
    scene = gd::assets::CompileScene(hand, object,
                                     gd::metrics::SceneOptionsFor(protocol, hand.control));
    distance = std::make_unique<gd::metrics::ObjectDistance>(object.pieces);
    d.reset(mj_makeData(scene->model.get()));
  }
  gd::metrics::SuccessResult Evaluate(const gd::assets::HandState& state) {
    return gd::metrics::EvaluateSuccess(protocol, *scene, hand, {state, std::nullopt}, *distance,
                                        d.get());
  }
  gd::assets::HandState Far() const {
    gd::assets::HandState state;
    state.X_WR.translation() << 0.5, 0, 0;
    state.q = hand.JointsFromNamed({}, "dexgraspnet");
    return state;
  }
};

TEST(SuccessProtocolTest, PresetsAndUnknownNames) {
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspbench").success_rule, "pose");
  EXPECT_DOUBLE_EQ(gd::metrics::SuccessProtocolPreset("dexgraspbench").max_translation, 0.05);
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet").success_rule, "contact");
  try {
    gd::metrics::SuccessProtocolPreset("isaac");
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dexgraspbench"), std::string::npos);
  }
}

TEST(SuccessProtocolTest, ObjectDensityGivesItsMass) {
  AllegroAndCube s;
  // A 6 cm cube at 500 kg/m³.
  EXPECT_NEAR(s.scene->model->body_mass[s.scene->layout.object_body], 500 * 0.06 * 0.06 * 0.06,
              1e-6);
}

TEST(SuccessProtocolTest, AnUntouchedObjectIsDropped) {
  AllegroAndCube s;
  const auto result = s.Evaluate(s.Far());
  EXPECT_EQ(result.verdict, GraspVerdict::kFailed);
  EXPECT_EQ(result.outcome, "dropped");
  ASSERT_EQ(result.directions.size(), 1u);  // the first failing direction ends the test
  EXPECT_GT(result.directions[0].translation, 0.1);
  EXPECT_EQ(result.n_contacts, 0);
}

TEST(SuccessProtocolTest, DeepPenetrationFailsUpFront) {
  AllegroAndCube s;
  gd::assets::HandState state = s.Far();
  state.X_WR.translation() << 0, 0, 0;  // the palm inside the cube
  const auto result = s.Evaluate(state);
  EXPECT_EQ(result.outcome, "penetrating_start");
  EXPECT_GT(result.penetration_max, s.protocol.max_start_penetration);
  EXPECT_EQ(result.steps, 0);
}

TEST(SuccessProtocolTest, ANonFiniteGraspIsAnError) {
  AllegroAndCube s;
  gd::assets::HandState state = s.Far();
  state.q[1] = std::nan("");
  const auto result = s.Evaluate(state);
  EXPECT_EQ(result.verdict, GraspVerdict::kError);
  EXPECT_EQ(result.outcome, "invalid_input");
}

TEST(SuccessProtocolTest, ADivergedSimulationIsAnErrorNotASuccess) {
  AllegroAndCube s;
  // A pull that sends the object past MuJoCo's velocity bound in one step;
  // MuJoCo then silently resets the state, which must not read as a result.
  s.protocol.pull_acceleration = 1e16;
  const gd::assets::HandState state = s.Far();
  const auto result = s.Evaluate(state);
  EXPECT_EQ(result.verdict, GraspVerdict::kError);
  EXPECT_EQ(result.outcome, "diverged");
  EXPECT_NE(result.reason.find("BADQ"), std::string::npos) << result.reason;
}

TEST(SuccessProtocolTest, RunningOverTheTimeLimitIsAnError) {
  AllegroAndCube s;
  s.protocol.timeout = 0;
  const auto result = s.Evaluate(s.Far());
  EXPECT_EQ(result.verdict, GraspVerdict::kError);
  EXPECT_EQ(result.outcome, "timeout");
}

TEST(PartIdentificationTest, MajorityOfContactsOnThePart) {
  const std::vector<std::string> labels = {"body", "body", "handle", "handle"};
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 3, 1}, labels, "handle"), 1.0);
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 3, 1}, labels, "body"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification({1, 1, 1, 1}, labels, "body"), 1.0);  // half counts
  EXPECT_EQ(gd::metrics::PartIdentification({3, 0, 1, 0}, labels, "handle"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 0, 0}, labels, "handle"), 0.0);  // no contact, no part
  EXPECT_THROW(gd::metrics::PartIdentification({1}, labels, "handle"), gd::InputError);
}

}  // namespace

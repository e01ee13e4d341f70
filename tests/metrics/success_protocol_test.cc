#include "metrics/success_protocol.h"

#include <gtest/gtest.h>

#include <cmath>

#include "assets/error.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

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
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet").success_rule, "contact+pose");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet-isaac").success_rule, "contact");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("jaw-lift-shake").success_rule, "fingers+pose");
  try {
    gd::metrics::SuccessProtocolPreset("isaac");
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dexgraspbench"), std::string::npos);
  }
}

TEST(SuccessProtocolTest, AnUnknownIntegratorIsRefusedByName) {
  gd::metrics::SuccessProtocol protocol;
  protocol.integrator = "implicitfast";  // MuJoCo >= 2.3.3 only
  try {
    gd::metrics::SceneOptionsFor(protocol, {});
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("integrator: expected Euler, RK4 or implicit, found "
                                         "'implicitfast'"),
              std::string::npos);
  }
  protocol.integrator = "Euler";
  protocol.mount_solref_timeconst = 0.02;
  const gd::assets::SceneOptions options = gd::metrics::SceneOptionsFor(protocol, {});
  EXPECT_EQ(options.integrator, "Euler");
  EXPECT_DOUBLE_EQ(options.mount_solref_timeconst, 0.02);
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
  // Stopped as soon as it left the bound.
  EXPECT_GT(result.directions[0].max_translation, s.protocol.max_translation);
  EXPECT_LT(result.directions[0].max_translation, s.protocol.max_translation + 0.005);
  EXPECT_EQ(result.n_contacts, 0);
}

// With nothing touching it, the pulled object's path is known exactly: from
// rest, x_n = a dt² n(n + 1) / 2 after n steps of MuJoCo's semi-implicit
// Euler. The bound judges the largest motion: just past it fails, just
// within it holds, and the recorded motion is that path's.
TEST(SuccessProtocolTest, ThePoseBoundSeparatesJustWithinFromJustPast) {
  for (const double factor : {0.999, 1.001}) {
    AllegroAndCube s;
    s.protocol.success_rule = "pose";
    s.protocol.stop_when_decided = false;
    const double dt = s.protocol.timestep;
    const int n = static_cast<int>(std::lround(s.protocol.test_time / dt));
    const double per_unit = dt * dt * n * (n + 1) / 2;  // x_n for a = 1
    s.protocol.pull_acceleration = factor * s.protocol.max_translation / per_unit;
    const auto result = s.Evaluate(s.Far());
    ASSERT_FALSE(result.directions.empty()) << result.reason;
    const double expected = s.protocol.pull_acceleration * per_unit;
    EXPECT_NEAR(result.directions[0].max_translation, expected, 1e-9 * expected) << factor;
    EXPECT_NEAR(result.directions[0].translation, expected, 1e-9 * expected) << factor;
    if (factor < 1) {
      EXPECT_EQ(result.verdict, GraspVerdict::kHeld) << result.reason;
      EXPECT_EQ(result.directions.size(), 6u);
    } else {
      EXPECT_EQ(result.verdict, GraspVerdict::kFailed);
      EXPECT_EQ(result.outcome, "dropped");  // nothing touches it
      EXPECT_NE(result.reason.find("bound 50 mm"), std::string::npos) << result.reason;
    }
  }
}

// `state` tested under `protocol` on a cube of half-size `half` (m) at the origin.
gd::metrics::SuccessResult EvaluateOnCube(const gd::metrics::SuccessProtocol& protocol,
                                          const gd::assets::HandModel& hand, double half,
                                          const gd::assets::HandState& state) {
  gd::assets::SceneObject object;
  object.pieces = {
      gd::testing::BoxMesh(Eigen::Vector3d::Constant(-half), Eigen::Vector3d::Constant(half))};
  gd::metrics::ApplyToObject(protocol, object);
  const auto scene =
      gd::assets::CompileScene(hand, object, gd::metrics::SceneOptionsFor(protocol, hand.control));
  const gd::metrics::ObjectDistance distance(object.pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  gd::metrics::GraspToTest grasp;
  grasp.grasp = state;
  return gd::metrics::EvaluateSuccess(protocol, *scene, hand, grasp, distance, d.get());
}

// A hand that is a square tube around a 4 cm cube, frictionless: the cube
// slides along the tube while touching all four walls.
class TubeHand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::make_unique<gd::testing::ScratchDir>("tube_hand");
    const auto file = dir_->path() / "tube.xml";
    gd::testing::WriteFile(file, R"(<mujoco model="tube">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="palm">
      <geom name="wall_y+" type="box" size="0.2 0.001 0.03" pos="0 0.0209 0" friction="0 0 0"/>
      <geom name="wall_y-" type="box" size="0.2 0.001 0.03" pos="0 -0.0209 0" friction="0 0 0"/>
      <geom name="wall_z+" type="box" size="0.2 0.03 0.001" pos="0 0 0.0209" friction="0 0 0"/>
      <geom name="wall_z-" type="box" size="0.2 0.03 0.001" pos="0 0 -0.0209" friction="0 0 0"/>
      <body name="finger" pos="0 0.3 0">
        <joint name="slide" type="slide" axis="1 0 0" range="0 0.01"/>
        <geom name="tip" type="sphere" size="0.005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)");
    hand_ = gd::assets::LoadHand(file.string());
  }

  // The cube pulled along ±x at `acceleration` for 0.5 s per direction.
  gd::metrics::SuccessResult Slide(const std::string& preset, double acceleration) {
    gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset(preset);
    protocol.friction = 0;
    protocol.torsional_friction = 0;
    protocol.test_time = 0.5;
    protocol.settle_time = 0;
    protocol.stop_when_decided = false;
    protocol.pull_acceleration = acceleration;
    return EvaluateOnCube(protocol, hand_, 0.02, {{}, {0.0}});
  }

  std::unique_ptr<gd::testing::ScratchDir> dir_;
  gd::assets::HandModel hand_;
};

TEST_F(TubeHand, ASlideWhileTouchingPassesTheContactRuleButNotTheBound) {
  // ½ a t² = 6 cm along the tube.
  const double acceleration = 2 * 0.06 / (0.5 * 0.5);
  const auto isaac = Slide("dexgraspnet-isaac", acceleration);
  EXPECT_EQ(isaac.verdict, GraspVerdict::kHeld) << isaac.reason;
  ASSERT_EQ(isaac.directions.size(), 6u);
  // Along +x and -x the cube slid about 6 cm, touching the walls throughout.
  for (int k : {2, 3}) {
    EXPECT_GT(isaac.directions[k].max_translation, 0.055) << k;
    EXPECT_TRUE(isaac.directions[k].contact_at_end) << k;
    EXPECT_FALSE(isaac.directions[k].links_at_end.empty());
  }
  const auto bounded = Slide("dexgraspnet", acceleration);
  EXPECT_EQ(bounded.verdict, GraspVerdict::kFailed);
  EXPECT_EQ(bounded.outcome, "moved");  // still touching, past the bound
  ASSERT_EQ(bounded.directions.size(), 3u);
  EXPECT_TRUE(bounded.directions[2].contact_at_end);
  EXPECT_GT(bounded.directions[2].max_translation, 0.05);
}

TEST(SuccessProtocolTest, AnObjectLeftOnTheTableMovesAwayFromTheLiftingHand) {
  AllegroAndCube s;
  gd::assets::SceneOptions options = gd::metrics::SceneOptionsFor(s.protocol, s.hand.control);
  options.support_z = -0.03;  // the cube rests on it
  const auto scene = gd::assets::CompileScene(s.hand, s.object, options);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  gd::assets::HandState far = s.Far();
  far.X_WR.translation().z() = 0.3;  // clear of the table too
  auto evaluate = [&](bool stop_when_decided) {
    s.protocol.stop_when_decided = stop_when_decided;
    return gd::metrics::EvaluateSuccess(s.protocol, *scene, s.hand, {far, std::nullopt},
                                        *s.distance, d.get());
  };
  const auto full = evaluate(false);
  EXPECT_EQ(full.verdict, GraspVerdict::kFailed) << full.reason;
  EXPECT_EQ(full.support_penetration, 0);
  // The hand lifted lift_height without it: it stayed on the table, under its weight.
  EXPECT_NEAR(full.squeeze_translation, s.protocol.lift_height, 0.002);
  EXPECT_NEAR(d->xpos[3 * scene->layout.object_body + 2], 0, 0.002);

  // Stopping once decided ends the lift as the object passes the bound
  // (5 cm from the hand): the same verdict, fewer steps.
  const auto early = evaluate(true);
  EXPECT_EQ(early.verdict, GraspVerdict::kFailed);
  EXPECT_EQ(early.outcome, "dropped");
  EXPECT_EQ(early.reason.rfind("closing the hand: the object moved up to 50.", 0), 0)
      << early.reason;
  EXPECT_TRUE(early.directions.empty());
  EXPECT_GT(early.squeeze_max_translation, s.protocol.max_translation);
  EXPECT_LT(early.squeeze_max_translation, s.protocol.max_translation + 0.001);
  // Past 5 cm halfway up the 10 cm lift: about half the lift not simulated.
  EXPECT_LT(early.steps, 0.6 * full.steps) << early.steps << " of " << full.steps;
}

TEST(SuccessProtocolTest, AHandThatStartsInTheTableFailsUpFront) {
  AllegroAndCube s;
  gd::assets::SceneOptions options = gd::metrics::SceneOptionsFor(s.protocol, s.hand.control);
  options.support_z = -0.03;
  const auto scene = gd::assets::CompileScene(s.hand, s.object, options);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  gd::assets::HandState low = s.Far();
  low.X_WR.translation().z() = -0.05;  // the palm 2 cm below the table top
  const auto result = gd::metrics::EvaluateSuccess(s.protocol, *scene, s.hand, {low, std::nullopt},
                                                   *s.distance, d.get());
  EXPECT_EQ(result.outcome, "penetrating_start");
  EXPECT_GT(result.support_penetration, 0.015);
  EXPECT_NE(result.reason.find("the table"), std::string::npos) << result.reason;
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

// Two fingers near a 4 cm cube, each with a known Jacobian row: a slide
// aimed straight at the cube's -y face (n·J = -1 m/m, 2 mm gap) and a hinge
// whose tip, 1 mm above the top face, swings almost along it (n·J = 1 mm per
// rad): a link that cannot move toward the object. The rows are worked out
// here by hand, not by the protocol's own code.
class TwoFingerSqueeze : public ::testing::Test {
 protected:
  void SetUp() override { Load(-0.027); }

  // The slider's tip centre at y = slider_y (the cube's face is at -0.02).
  void Load(double slider_y) {
    dir_ = std::make_unique<gd::testing::ScratchDir>("two_finger_squeeze");
    const auto file = dir_->path() / "two_finger.xml";
    gd::testing::WriteFile(file, R"(<mujoco model="two_finger">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="palm">
      <geom name="palm" type="box" size="0.01 0.01 0.01" pos="0 0 0.3"/>
      <body name="slider" pos="0 )" + std::to_string(slider_y) +
                                     R"( 0">
        <joint name="slide" type="slide" axis="0 1 0" range="-0.05 0.05"/>
        <geom name="slide_tip" type="sphere" size="0.005"/>
      </body>
      <body name="swinger" pos="0.1 0 0.025">
        <joint name="hinge" type="hinge" axis="0 0.01 1" range="-20 20"/>
        <geom name="swing_tip" type="sphere" size="0.004" pos="-0.1 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)");
    hand_ = gd::assets::LoadHand(file.string());
  }

  gd::metrics::SuccessResult Squeeze(const std::string& squeeze, double force = 2.0) {
    gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
    protocol.squeeze = squeeze;
    protocol.squeeze_force = force;
    protocol.test_time = 0.01;
    protocol.settle_time = 0;
    return EvaluateOnCube(protocol, hand_, 0.02, {{}, {0.0, 0.0}});
  }

  std::unique_ptr<gd::testing::ScratchDir> dir_;
  gd::assets::HandModel hand_;
};

TEST_F(TwoFingerSqueeze, TheBoundedSqueezeLeavesOutALinkThatCannotReachAndDampsTheRest) {
  ASSERT_EQ(hand_.joints.size(), 2u);
  const auto bounded = Squeeze("bounded");
  ASSERT_EQ(bounded.squeeze_delta.size(), 2u) << bounded.reason;
  // One row left, |row| = 1: Δq = (gap + depth) / (1 + damping).
  EXPECT_NEAR(bounded.squeeze_delta[0], (0.002 + 0.01) / 1.1, 1e-6);
  EXPECT_EQ(bounded.squeeze_delta[1], 0.0);
  // Today's least-norm solve meets the swinging tip's row too: about 11 mm
  // at 1 mm per rad, the kind of change that flings objects.
  const auto least_norm = Squeeze("least-norm");
  ASSERT_EQ(least_norm.squeeze_delta.size(), 2u);
  EXPECT_NEAR(least_norm.squeeze_delta[0], 0.012, 1e-5);
  EXPECT_GT(std::abs(least_norm.squeeze_delta[1]), 5.0);
  // A force target: close the 2 mm gap, then press with f through kp = 5 N/m.
  const auto force = Squeeze("force", 0.01);
  ASSERT_EQ(force.squeeze_delta.size(), 2u);
  EXPECT_NEAR(force.squeeze_delta[0], 0.002 + 0.01 / 5.0, 1e-6);
  EXPECT_EQ(force.squeeze_delta[1], 0.0);
  // Past the cap every joint's change stops at it (2 N / 5 N/m = 0.4 m).
  EXPECT_DOUBLE_EQ(Squeeze("force", 2.0).squeeze_delta[0], 0.3);
}

// MuJoCo's contact rows (a link already touching) push the same way as
// FCL's gap rows: into the object. The slider 1 mm inside the face.
TEST_F(TwoFingerSqueeze, ALinkAlreadyInsideIsPushedFurtherInNotPulledOut) {
  Load(-0.024);
  const auto bounded = Squeeze("bounded");
  ASSERT_EQ(bounded.squeeze_delta.size(), 2u) << bounded.reason;
  EXPECT_NEAR(bounded.squeeze_delta[0], (-0.001 + 0.01) / 1.1, 1e-5);
  const auto force = Squeeze("force", 0.01);
  EXPECT_NEAR(force.squeeze_delta[0], 0.01 / 5.0, 1e-6);
}

TEST(SuccessProtocolTest, TheSqueezeIsAPresetFieldAndUnknownOnesAreRefused) {
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet").squeeze, "force");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet").version, 4);
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("jaw-lift-shake").squeeze, "least-norm");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("postgrasp").squeeze, "least-norm");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspnet-isaac").squeeze, "least-norm");
  EXPECT_EQ(gd::metrics::SuccessProtocolPreset("dexgraspbench").squeeze, "least-norm");
  gd::metrics::SuccessProtocol protocol;
  protocol.squeeze = "gentle";
  const auto problem = gd::metrics::ProtocolProblem(protocol);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->first, "squeeze");
  EXPECT_NE(problem->second.find("bounded, force or least-norm"), std::string::npos);
}

TEST(SuccessProtocolTest, FailedGraspsNameThePhaseTheyFailedIn) {
  AllegroAndCube s;
  EXPECT_EQ(s.Evaluate(s.Far()).failed_phase, "pull -z");  // the first pull: nothing holds it
  gd::assets::HandState inside = s.Far();
  inside.X_WR.translation() << 0, 0, 0;
  EXPECT_EQ(s.Evaluate(inside).failed_phase, "start");
  // On a table, the hand lifts without the object: it leaves in the lift.
  gd::assets::SceneOptions options = gd::metrics::SceneOptionsFor(s.protocol, s.hand.control);
  options.support_z = -0.03;
  const auto scene = gd::assets::CompileScene(s.hand, s.object, options);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  gd::metrics::GraspToTest far;
  far.grasp = s.Far();
  far.grasp.X_WR.translation().z() = 0.3;
  const auto lifted =
      gd::metrics::EvaluateSuccess(s.protocol, *scene, s.hand, far, *s.distance, d.get());
  EXPECT_EQ(lifted.failed_phase, "lift") << lifted.reason;
}

TEST(PartIdentificationTest, MajorityOfContactsOnThePart) {
  const std::vector<std::string> labels = {"body", "body", "handle", "handle"};
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 3, 1}, labels, "handle"), 1.0);
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 3, 1}, labels, "body"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification({1, 1, 1, 1}, labels, "body"), 1.0);  // half counts
  EXPECT_EQ(gd::metrics::PartIdentification({3, 0, 1, 0}, labels, "handle"), 0.0);
  EXPECT_EQ(gd::metrics::PartIdentification({0, 0, 0, 0}, labels, "handle"),
            0.0);  // no contact, no part
  EXPECT_THROW(gd::metrics::PartIdentification({1}, labels, "handle"), gd::InputError);
}

}  // namespace

// The 2F-85 in simulation: a grasp across the mini mug's handle holds, the
// same grasp 3 cm off the object does not.

#include <gtest/gtest.h>

#include "benchmarks/mini/mini_suite.h"
#include "harness/heuristic_grasp.h"
#include "metrics/success_protocol.h"

namespace {

TEST(JawPhysicsTest, HoldsTheMugHandleAndDropsAGraspOffTheObject) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::benchmarks::MiniObject mug;
  for (const auto& o : gd::benchmarks::BuildMiniObjects())
    if (o.code == "mini-mug") mug = o;
  ASSERT_FALSE(mug.pieces.empty());
  // The jaws close, then the object is pulled with its weight along ±x, ±y,
  // ±z (a shake) and must stay within 5 cm of where the jaws left it.
  gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  protocol.success_rule = "contact+pose";
  gd::assets::SceneObject object;
  object.pieces = mug.pieces;
  gd::metrics::ApplyToObject(protocol, object);
  object.mass_kg = mug.mass_kg;
  const auto scene =
      gd::assets::CompileScene(hand, object, gd::metrics::SceneOptionsFor(protocol, hand.control));
  const gd::metrics::ObjectDistance distance(object.pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));

  const gd::harness::HeuristicGraspResult plan =
      gd::harness::PlanHeuristicGrasp(hand, {mug.pieces, mug.piece_labels, "handle"});
  ASSERT_EQ(plan.status, gd::harness::HeuristicGraspStatus::kOk) << plan.reason;
  const gd::metrics::SuccessResult on = gd::metrics::EvaluateSuccess(
      protocol, *scene, hand, {{plan.X_OR, plan.q}, std::nullopt}, distance, d.get());
  EXPECT_EQ(on.verdict, gd::metrics::GraspVerdict::kHeld) << on.reason;

  gd::assets::HandState off{plan.X_OR, plan.q};
  off.X_WR.translation() -= 0.03 * plan.approach_O;
  const gd::metrics::SuccessResult result =
      gd::metrics::EvaluateSuccess(protocol, *scene, hand, {off, std::nullopt}, distance, d.get());
  EXPECT_EQ(result.verdict, gd::metrics::GraspVerdict::kFailed) << result.reason;
  EXPECT_EQ(result.outcome, "dropped");
}

}  // namespace

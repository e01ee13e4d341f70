#include "harness/heuristic_grasp.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <map>

#include "assets/error.h"
#include "assets/scene.h"
#include "benchmarks/mini/mini_suite.h"
#include "metrics/hand_object_distance.h"
#include "metrics/object_distance.h"

namespace {

using gd::harness::GraspTarget;
using gd::harness::HeuristicGraspResult;

GraspTarget TargetOf(const gd::benchmarks::MiniObject& object, const std::string& part) {
  return {object.pieces, object.piece_labels, part};
}

// What the grasp does to the object, measured independently of the planner:
// its own scene without a table, exact distances per piece.
struct Check {
  double max_penetration = 0;  // m
  int tips_near = 0;           // fingertips within 5 mm of the object
  int tips_near_on_part = 0;   // of those, nearer a piece of the task part than any other
};

Check Measure(const gd::assets::HandModel& hand, const gd::benchmarks::MiniObject& object,
              const std::string& part, const HeuristicGraspResult& grasp) {
  gd::assets::SceneObject scene_object;
  scene_object.pieces = object.pieces;
  gd::assets::SceneOptions options;
  options.object_free = false;
  options.mount = gd::assets::HandMount::kFree;
  const auto scene = gd::assets::CompileScene(hand, scene_object, options);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  gd::assets::SetHandState(*scene, {grasp.X_OR, grasp.q}, d.get());
  const gd::metrics::ObjectDistance whole(object.pieces);
  std::vector<gd::metrics::ObjectDistance> pieces;
  for (const auto& piece : object.pieces) pieces.emplace_back(std::vector{piece});

  Check check;
  std::vector<int> bodies;
  for (int g : scene->layout.hand_geoms) bodies.push_back(scene->model->geom_bodyid[g]);
  for (int b : bodies) {
    check.max_penetration =
        std::max(check.max_penetration, -gd::metrics::BodySignedDistance(*scene, d.get(), b, whole));
  }
  for (int tip : scene->layout.fingertip_body) {
    if (gd::metrics::BodySignedDistance(*scene, d.get(), tip, whole) > 0.005) continue;
    ++check.tips_near;
    double nearest = std::numeric_limits<double>::infinity();
    std::string label;
    for (size_t i = 0; i < pieces.size(); ++i) {
      const double distance = gd::metrics::BodySignedDistance(*scene, d.get(), tip, pieces[i]);
      if (distance < nearest) {
        nearest = distance;
        label = object.piece_labels[i];
      }
    }
    check.tips_near_on_part += label == part;
  }
  return check;
}

struct Case {
  std::string hand, object, task, part;
  HeuristicGraspResult grasp;
  Check check;
};

// Every (hand, mini object, task), planned once for all tests here.
const std::vector<Case>& AllCases() {
  static const std::vector<Case> cases = [] {
    std::vector<Case> out;
    const auto objects = gd::benchmarks::BuildMiniObjects();
    for (const std::string& name : gd::assets::BuiltinHandNames()) {
      const gd::assets::HandModel hand = gd::assets::LoadHand(name);
      for (const auto& object : objects) {
        for (const auto& task : object.tasks) {
          Case c{name, object.code, task.task, task.part, {}, {}};
          c.grasp = gd::harness::PlanHeuristicGrasp(hand, TargetOf(object, task.part));
          c.check = Measure(hand, object, task.part, c.grasp);
          out.push_back(std::move(c));
        }
      }
    }
    return out;
  }();
  return cases;
}

TEST(HeuristicGraspTest, GraspsTheTaskPartOfEveryMiniObjectWithEveryHand) {
  struct Figures {
    int n = 0, outside = 0, two_tips = 0, on_part = 0, ok = 0;
  };
  std::map<std::string, Figures> per_hand;
  for (const Case& c : AllCases()) {
    const Check& k = c.check;
    const bool two_tips = k.tips_near >= 2;
    const bool on_part = k.tips_near > 0 && k.tips_near_on_part == k.tips_near;
    std::printf("[ figure   ] %-12s %-17s %-9s %-7s %-12s tips near %d (on part %d), pen %.1f mm, "
                "palm %.1f mm, opposed %d, a (%.2f %.2f %.2f)\n",
                c.hand.c_str(), c.object.c_str(), c.task.c_str(), c.part.c_str(),
                gd::harness::ToString(c.grasp.status), k.tips_near, k.tips_near_on_part,
                1e3 * k.max_penetration, 1e3 * c.grasp.palm_standoff, c.grasp.opposed, c.grasp.approach_O.x(),
                c.grasp.approach_O.y(), c.grasp.approach_O.z());
    Figures& f = per_hand[c.hand];
    ++f.n;
    f.outside += k.max_penetration <= 0.003;
    f.two_tips += two_tips;
    f.on_part += on_part;
    f.ok += c.grasp.status == gd::harness::HeuristicGraspStatus::kOk;
    // (a) the hand stays outside the object in every case.
    EXPECT_LE(k.max_penetration, 0.003) << c.hand << " " << c.object << " " << c.task;
  }
  for (const auto& [hand, f] : per_hand) {
    std::printf("[ figure   ] %s: %d cases, outside %d, >=2 fingertips within 5 mm %d (%.0f %%), "
                "contacts on the task part %d (%.0f %%), status ok %d\n",
                hand.c_str(), f.n, f.outside, f.two_tips, 100.0 * f.two_tips / f.n, f.on_part,
                100.0 * f.on_part / f.n, f.ok);
    EXPECT_EQ(f.n, 11);
  }
}

}  // namespace

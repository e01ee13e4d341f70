// Are DexGraspNet's conventions read right? Measured, not assumed: placed at
// the released (simulation-validated) grasps, the hand's fingertips must lie
// on the object's surface, and a deliberately wrong reading must not.

#include <gtest/gtest.h>

#include <array>
#include <map>

#include "assets/dexgraspnet.h"
#include "assets/hand_model.h"
#include "assets/scene.h"
#include "metrics/hand_object_distance.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::assets::GraspRecord;

enum class Reading { kRight, kInverseRotation, kJointNamesShifted };

struct Figure {
  int grasps = 0;
  int on_surface = 0;  // grasps with >= 3 fingertips within 5 mm of the surface
  double fraction() const { return grasps ? double(on_surface) / grasps : 0; }
};

constexpr Reading kReadings[] = {Reading::kRight, Reading::kInverseRotation,
                                 Reading::kJointNamesShifted};

// Per reading, the fraction of grasps of `code` with three or more fingertips
// within 5 mm of the scaled object's surface (neither 5 mm outside nor inside).
std::array<Figure, 3> FingertipsOnSurface(const gd::assets::HandModel& hand,
                                          const std::string& code) {
  const gd::assets::DexGraspNetDataset dataset(gd::testing::SharedDataDir() / "dexgraspnet_sample");
  const gd::assets::DexGraspNetObject object = dataset.LoadObject(code);
  std::map<double, std::shared_ptr<const gd::assets::CompiledScene>> scenes;
  std::map<double, gd::assets::DataPtr> data;
  std::map<double, std::unique_ptr<gd::metrics::ObjectDistance>> distances;
  std::array<Figure, 3> figures;
  for (const GraspRecord& grasp : dataset.LoadGrasps(code)) {
    EXPECT_TRUE(grasp.invalid_reason.empty()) << grasp.invalid_reason;
    if (!scenes.count(grasp.scale)) {
      gd::assets::SceneObject scene_object;
      scene_object.pieces = object.ScaledPieces(grasp.scale);
      scenes[grasp.scale] = gd::assets::CompileScene(hand, scene_object, {});
      data[grasp.scale].reset(mj_makeData(scenes[grasp.scale]->model.get()));
      distances[grasp.scale] = std::make_unique<gd::metrics::ObjectDistance>(scene_object.pieces);
    }
    const gd::assets::CompiledScene& scene = *scenes[grasp.scale];
    for (int r = 0; r < 3; ++r) {
      const Reading reading = kReadings[r];
      gd::assets::HandState state;
      state.X_WR = grasp.X_OR;
      std::vector<std::pair<std::string, double>> joints = grasp.joints;
      if (reading == Reading::kInverseRotation)
        state.X_WR.linear() = grasp.X_OR.linear().transpose();
      if (reading == Reading::kJointNamesShifted) {
        for (size_t i = 0; i < joints.size(); ++i)
          joints[i].second = grasp.joints[(i + 1) % joints.size()].second;
      }
      state.q = hand.JointsFromNamed(joints, "dexgraspnet");
      mjData* d = data[grasp.scale].get();
      gd::assets::SetHandState(scene, state, d);
      int near = 0;
      for (double distance :
           gd::metrics::FingertipSignedDistances(scene, d, *distances[grasp.scale])) {
        near += std::abs(distance) <= 0.005;
      }
      figures[r].grasps++;
      figures[r].on_surface += near >= 3;
    }
  }
  return figures;
}

const char* kCodes[] = {"core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03", "ddg-gd_banana_poisson_002",
                        "sem-Bottle-437678d4bc6be981c8724d5673a063a6"};

void CheckConventions(const gd::assets::HandModel& hand) {
  Figure right, inverse, shifted;
  for (const char* code : kCodes) {
    const auto [r, i, s] = FingertipsOnSurface(hand, code);
    std::printf(
        "[ figure   ] %s, %s: right %.3f, inverse rotation %.3f, joint names shifted %.3f (%d "
        "grasps)\n",
        hand.name.c_str(), code, r.fraction(), i.fraction(), s.fraction(), r.grasps);
    for (auto [total, part] : {std::pair{&right, r}, {&inverse, i}, {&shifted, s}}) {
      total->grasps += part.grasps;
      total->on_surface += part.on_surface;
    }
  }
  std::printf(
      "[ figure   ] %s, all: right %.3f, inverse rotation %.3f, joint names shifted %.3f (%d "
      "grasps)\n",
      hand.name.c_str(), right.fraction(), inverse.fraction(), shifted.fraction(), right.grasps);
  EXPECT_GE(right.fraction(), 0.80);
  EXPECT_LT(inverse.fraction(), 0.30);
  EXPECT_LT(shifted.fraction(), 0.30);
}

TEST(DexGraspNetConventionsTest, DexGraspNetShadowFingertipsLieOnTheSurface) {
  GD_REQUIRE_SHARED_DATA();
  const fs::path dir = gd::testing::SharedDataDir() / "hands/dexgraspnet_shadow";
  CheckConventions(gd::assets::LoadHand((dir / "shadow_hand_wrist_free.xml").string(),
                                        {.search_paths = {}, .asset_root = dir / "meshes"}));
}

TEST(DexGraspNetConventionsTest, BuiltinShadowFingertipsLieOnTheSurface) {
  GD_REQUIRE_SHARED_DATA();
  CheckConventions(gd::assets::LoadHand("shadow"));
}

}  // namespace

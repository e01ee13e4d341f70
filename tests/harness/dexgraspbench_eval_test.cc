// DexGraspBench's grasp files evaluated end to end: files written by NumPy
// (tests/assets/dexgraspbench_writer.py) for MuJoCo Menagerie's Allegro on a
// real DexGraspNet object in MeshProcess's layout, read through `gdbench eval
// --benchmark dexgraspbench`, and each trial checked against the protocol
// run directly on the grasp the test built (frames, joints, squeeze and mass
// must all arrive as written for the two to agree).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "assets/dexgraspbench.h"
#include "assets/dexgraspnet.h"
#include "assets/hand_model.h"
#include "assets/scene.h"
#include "harness/planning/heuristic_grasp.h"
#include "metrics/success_protocol.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using gd::testing::kPython;
constexpr double kScale = 0.1;

json Qpos(const Eigen::Isometry3d& X_WF, const std::vector<double>& q) {
  const Eigen::Quaterniond quat(X_WF.linear());
  json out = {X_WF.translation().x(),
              X_WF.translation().y(),
              X_WF.translation().z(),
              quat.w(),
              quat.x(),
              quat.y(),
              quat.z()};
  for (double v : q) out.push_back(v);
  return out;
}

TEST(DexGraspBenchEvalTest, FilesInTheirFormatEvaluateAsTheGraspsTheyHold) {
  GD_REQUIRE_SHARED_DATA();
  GD_REQUIRE_NUMPY();
  gd::testing::ScratchDir dir("dgb_eval");
  const fs::path data = gd::testing::SharedDataDir();
  const std::string code = "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03";
  const auto mug = gd::assets::DexGraspNetDataset(data / "dexgraspnet_sample").LoadObject(code);
  const std::string hand_file = (data / "hands/menagerie/wonik_allegro/right_hand.xml").string();
  const gd::assets::HandModel hand = gd::assets::LoadHand(hand_file);
  const Eigen::Isometry3d X_FR = gd::assets::RootPoseInFile(hand);

  // Two grasps from our planner on the scaled mug, and the same grasps with
  // the palm 3 cm back, in DexGraspBench's terms: the object at the world
  // origin, qpos[0:7] the hand file's world frame F, pre-grasp 0.9 q and
  // squeeze 1.1 q (its DexGraspNet converter's choice).
  std::vector<gd::assets::TriangleMesh> pieces = mug.pieces;
  for (auto& piece : pieces) piece.vertices *= kScale;
  const gd::harness::HeuristicGraspResult planned = gd::harness::PlanHeuristicGrasp(
      hand, {pieces, std::vector<std::string>(pieces.size(), "mug"), "mug"}, [] {
        gd::harness::HeuristicGraspOptions options;
        options.table = false;
        return options;
      }());
  struct Grasp {
    std::string subdir;
    gd::assets::HandState pregrasp, grasp, squeeze;
  };
  std::vector<Grasp> grasps;
  for (const double back : {0.0, 0.03}) {
    Grasp g;
    g.subdir = back == 0 ? "scale010_pose000" : "scale010_pose001";
    Eigen::Isometry3d X_OR = planned.X_OR;
    X_OR.translation() -= back * (X_OR.linear() * hand.X_RG.linear().col(2));
    std::vector<double> pre = planned.q, squeeze = planned.q;
    for (size_t j = 0; j < pre.size(); ++j) {
      pre[j] *= 0.9;
      squeeze[j] = std::clamp(1.1 * squeeze[j], hand.joints[j].lower, hand.joints[j].upper);
    }
    g.pregrasp = {X_OR, pre};
    g.grasp = {X_OR, planned.q};
    g.squeeze = {X_OR, squeeze};
    grasps.push_back(g);
  }
  json spec = {{"grasps", json::array()}, {"objects", json::array()}};
  for (const Grasp& g : grasps) {
    spec["grasps"].push_back(
        {{"obj_id", code},
         {"subdir", g.subdir},
         {"index", 0},
         {"data",
          {{"obj_pose", {0, 0, 0, 1, 0, 0, 0}},
           {"obj_scale", kScale},
           {"obj_path", "assets/DGNObj/" + code},
           {"pregrasp_qpos", Qpos(g.pregrasp.X_WR * X_FR.inverse(), g.pregrasp.q)},
           {"grasp_qpos", Qpos(g.grasp.X_WR * X_FR.inverse(), g.grasp.q)},
           {"squeeze_qpos", Qpos(g.squeeze.X_WR * X_FR.inverse(), g.squeeze.q)}}}});
  }
  // A file for another hand (23 numbers: Allegro's 16 joints would fit; 20 do not).
  spec["grasps"].push_back({{"obj_id", code},
                            {"subdir", "scale010_pose002"},
                            {"index", 0},
                            {"data",
                             {{"obj_pose", {0, 0, 0, 1, 0, 0, 0}},
                              {"obj_scale", kScale},
                              {"obj_path", "assets/DGNObj/" + code},
                              {"pregrasp_qpos", Qpos({}, std::vector<double>(20, 0.0))},
                              {"grasp_qpos", Qpos({}, std::vector<double>(20, 0.0))},
                              {"squeeze_qpos", Qpos({}, std::vector<double>(20, 0.0))}}}});
  json object_pieces = json::array();
  double volume = 0;
  for (const auto& piece : mug.pieces) {
    json v = json::array(), f = json::array();
    for (int i = 0; i < piece.vertices.cols(); ++i)
      v.push_back({piece.vertices(0, i), piece.vertices(1, i), piece.vertices(2, i)});
    for (int i = 0; i < piece.faces.cols(); ++i)
      f.push_back({piece.faces(0, i), piece.faces(1, i), piece.faces(2, i)});
    object_pieces.push_back({{"v", v}, {"f", f}});
    volume += std::abs(gd::assets::MeshVolume(piece));
  }
  spec["objects"].push_back({{"folder", "assets/DGNObj/" + code},
                             {"pieces", object_pieces},
                             {"info",
                              {{"mass", volume},
                               {"density", 1.0},
                               {"scale", 1.0},
                               {"gravity_center", {0, 0, 0}},
                               {"obb", {1, 1, 1}}}}});
  gd::testing::WriteFile(dir.path() / "spec.json", spec.dump());
  const fs::path tree = dir.path() / "bench";
  ASSERT_EQ(
      std::system(
          fmt::format("{} {} {} {}", kPython,
                      (fs::path(GD_SOURCE_DIR) / "tests/assets/dexgraspbench_writer.py").string(),
                      (dir.path() / "spec.json").string(), tree.string())
              .c_str()),
      0);

  const fs::path out = dir.path() / "out";
  const int rc = std::system(fmt::format("{} eval --benchmark dexgraspbench --root {} --hand {} "
                                         "--protocol dexgraspbench --out {} --no-progress",
                                         GD_GDBENCH, tree.string(), hand_file, out.string())
                                 .c_str());
  ASSERT_EQ(WEXITSTATUS(rc), 0);
  const auto records = gd::results::OpenRun(out).LoadAll();
  ASSERT_EQ(records.size(), 3u);

  // The same grasps straight through the protocol, on the object as the
  // files give it (read back, scaled) and as DexGraspBench weighs it.
  const gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspbench");
  const auto written = gd::assets::ReadMeshProcessObject(tree / "assets/DGNObj" / code);
  gd::assets::SceneObject object;
  object.pieces = written.pieces;
  for (auto& piece : object.pieces) piece.vertices *= kScale;
  gd::metrics::ApplyToObject(protocol, object);
  object.mass_kg = gd::assets::DexGraspBenchObjectMass(written, 1.0);
  EXPECT_NEAR(object.mass_kg, 0.1, 1e-5);  // simplified.json's volume is the pieces'
  pieces = object.pieces;
  const auto scene =
      gd::assets::CompileScene(hand, object, gd::metrics::SceneOptionsFor(protocol, hand.control));
  const gd::metrics::ObjectDistance distance(pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  int compared = 0;
  for (const gd::results::TrialRecord& r : records) {
    SCOPED_TRACE(r.reason);
    if (r.grasp_index == 2) {  // the file for another hand
      EXPECT_EQ(r.status, gd::results::TrialStatus::kFailed);
      EXPECT_EQ(r.outcome, "invalid_input");
      EXPECT_NE(r.reason.find("pregrasp_qpos"), std::string::npos);
      EXPECT_NE(r.reason.find("20 joint values"), std::string::npos);
      continue;
    }
    // The file read back: its hand-file frame F times the root's pose in the
    // file is the root pose the test planned (to rounding).
    const Grasp& g = grasps.at(r.grasp_index);
    const gd::assets::DexGraspBenchGrasp file =
        gd::assets::ReadDexGraspBenchGrasp(tree / "graspdata" / code / g.subdir / "0.npy");
    auto root = [&](const gd::assets::DexGraspBenchHandPose& pose) {
      return gd::assets::HandState{file.X_WO.inverse() * pose.X_WR * X_FR, pose.joints};
    };
    EXPECT_LT((root(file.grasp).X_WR.matrix() - g.grasp.X_WR.matrix()).norm(), 1e-12);
    EXPECT_EQ(root(file.squeeze).q, g.squeeze.q);
    gd::metrics::GraspToTest test;
    test.pregrasp = root(file.pregrasp);
    test.grasp = root(file.grasp);
    test.squeeze = root(file.squeeze);
    const auto direct =
        gd::metrics::EvaluateSuccess(protocol, *scene, hand, test, distance, d.get());
    EXPECT_EQ(r.outcome, direct.outcome);
    EXPECT_NEAR(r.metrics.at("penetration_max_mm"), 1e3 * direct.penetration_max, 1e-9);
    const json motion = json::parse(r.details_json)["motion"];
    EXPECT_EQ(motion["frame"], "world");
    ASSERT_EQ(motion["directions"].size(), direct.directions.size());
    for (size_t k = 0; k < direct.directions.size(); ++k) {
      EXPECT_NEAR(motion["directions"][k]["max_translation_mm"].get<double>(),
                  1e3 * direct.directions[k].max_translation, 1e-9);
    }
    std::printf("[ figure   ] %s: %s (%s)\n", g.subdir.c_str(), r.outcome.c_str(),
                r.reason.c_str());
    ++compared;
  }
  EXPECT_EQ(compared, 2);
}

}  // namespace

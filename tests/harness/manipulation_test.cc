// The manipulation benchmark: its scenes' physics (a tissue on a slide
// against dry friction, fixtures that collide), the per-stage scoring of
// graspdreamer on synthetic demonstrations, and Table IV's layout.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "assets/builtin_hands.h"
#include "assets/hand_model.h"
#include "assets/scene.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/policy_export.h"
#include "harness/runner.h"
#include "harness/suite.h"
#include "results/error.h"
#include "results/paper_tables.h"
#include "tests/support/test_support.h"

namespace {

using gd::benchmarks::ManipulationTask;

const ManipulationTask& TaskOf(const std::vector<ManipulationTask>& tasks,
                               const std::string& code) {
  for (const ManipulationTask& t : tasks)
    if (t.object.code == code) return t;
  throw std::runtime_error("no task " + code);
}

// The task's scene under gravity with the 2F-85 held 1 m above it, out of reach.
struct RestingScene {
  explicit RestingScene(const ManipulationTask& task) {
    gd::assets::SceneObject object;
    object.pieces = task.object.pieces;
    object.mass_kg = task.object.mass_kg;
    gd::assets::SceneOptions options;
    options.gravity = {0, 0, -9.81};
    options.support_z = task.support_z;
    options.fixtures = task.fixtures;
    options.object_slide = task.slide;
    scene = gd::assets::CompileScene(hand, object, options);
    d.reset(mj_makeData(scene->model.get()));
    gd::assets::HandState far;
    far.X_WR.translation() = Eigen::Vector3d(0, 0, 1.0);
    far.q = hand.OpenJoints();
    gd::assets::SetHandState(*scene, far, d.get());
  }
  gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  std::shared_ptr<const gd::assets::CompiledScene> scene;
  gd::assets::DataPtr d;
};

// How far a constant upward pull of `force_N` on the tissue for 0.5 s moves
// it along its slide.
double TissueRiseUnderPull(double force_N) {
  const std::vector<ManipulationTask> tasks = gd::benchmarks::BuildManipulationTasks();
  const ManipulationTask& tissue = TaskOf(tasks, "manip-tissue");
  RestingScene resting(tissue);
  const auto& L = resting.scene->layout;
  EXPECT_TRUE(L.object_slides);
  EXPECT_EQ(L.fixture_geoms.size(), tissue.fixtures.size());
  const mjModel* m = resting.scene->model.get();
  for (int i = 0; i < static_cast<int>(0.5 / m->opt.timestep); ++i) {
    resting.d->xfrc_applied[6 * L.object_body + 2] = force_N;
    mj_step(m, resting.d.get());
  }
  return resting.d->qpos[L.object_qpos];
}

// 0.5 N of dry friction and 0.2 N of weight: a 0.5 N pull leaves the tissue
// in its box, 1.5 N pulls it out (1.5 - 0.7 = 0.8 N on 20 g: metres in 0.5 s,
// until the slide's end at 0.3 m).
TEST(ManipulationScene, TheTissueSlidesOutOnlyAgainstItsFriction) {
  EXPECT_LT(TissueRiseUnderPull(0.0), 1e-4);
  EXPECT_LT(TissueRiseUnderPull(0.5), 1e-3);
  EXPECT_GT(TissueRiseUnderPull(1.5), 0.1);
}

TEST(ManipulationScene, FixturesHoldTheObjectsTheyCarry) {
  const std::vector<ManipulationTask> tasks = gd::benchmarks::BuildManipulationTasks();
  for (const char* code : {"manip-pot-lid", "manip-flower"}) {
    RestingScene resting(TaskOf(tasks, code));
    for (int i = 0; i < 500; ++i) mj_step(resting.scene->model.get(), resting.d.get());
    // The lid rests on the pot's rim, the flower on the vase's floor: they
    // stay where they were built (without the fixtures they would fall).
    EXPECT_NEAR(resting.d->qpos[resting.scene->layout.object_qpos + 2], 0, 0.003) << code;
  }
}

gd::harness::Suite ManipulationSuite(const std::string& hands, const std::string& objects) {
  return gd::harness::ParseSuite(
      "suite: manipulation-test\n"
      "benchmarks:\n  - {name: manipulation, split: manipulation, objects: " +
          objects +
          "}\n"
          "hands: " +
          hands +
          "\n"
          "methods:\n"
          "  - {name: graspdreamer, demos: \"synthetic:clean\"}\n"
          "  - {name: graspdreamer, demos: \"synthetic:implausible-motion\"}\n"
          "protocol: postgrasp\n",
      "manipulation-test.yaml", ".");
}

std::map<std::string, gd::results::TrialRecord> RunByDemos(const gd::harness::Suite& suite) {
  std::map<std::string, gd::results::TrialRecord> by_demos;
  for (const gd::harness::TrialSpec& trial : gd::harness::ExpandTrials(suite)) {
    gd::results::TrialRecord record = gd::harness::RunOneTrial(suite, trial);
    by_demos[record.demos] = record;
  }
  return by_demos;
}

// The Shadow hand follows the clean demonstration's lift and holds the
// bottle 8 cm up. The implausible one turns down through the table a third
// of the way: the grasp held (the first 2 cm went up), the bottle could not
// follow the hand below the table, so manipulation fails and grasp does not.
TEST(ManipulationBenchmark, AMotionTheObjectCannotFollowFailsManipulationNotTheGrasp) {
  const auto by_demos = RunByDemos(ManipulationSuite("[shadow]", "[manip-bottle]"));
  ASSERT_EQ(by_demos.size(), 2u);
  const gd::results::TrialRecord& clean = by_demos.at("clean");
  EXPECT_EQ(clean.status, gd::results::TrialStatus::kSuccess) << clean.reason;
  EXPECT_EQ(clean.metrics.at("stage_generation"), 1);
  EXPECT_EQ(clean.metrics.at("stage_grasp"), 1);
  EXPECT_EQ(clean.metrics.at("stage_manipulation"), 1);
  EXPECT_GT(clean.metrics.at("rise_mm"), 80);

  const gd::results::TrialRecord& wrong = by_demos.at("implausible-motion");
  EXPECT_EQ(wrong.status, gd::results::TrialStatus::kFailed);
  EXPECT_EQ(wrong.outcome, "goal_missed") << wrong.reason;
  EXPECT_EQ(wrong.metrics.at("stage_grasp"), 1);
  EXPECT_EQ(wrong.metrics.at("stage_manipulation"), 0);
  EXPECT_LT(wrong.metrics.at("rise_mm"), 80);
  EXPECT_NE(wrong.reason.find("manipulation:"), std::string::npos) << wrong.reason;
}

TEST(ManipulationBenchmark, APullProtocolIsRefusedWithTheReason) {
  gd::harness::Suite suite = ManipulationSuite("[shadow]", "[manip-bottle]");
  suite.protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  const gd::results::TrialRecord r =
      gd::harness::RunOneTrial(suite, gd::harness::ExpandTrials(suite)[0]);
  EXPECT_EQ(r.status, gd::results::TrialStatus::kError);
  EXPECT_NE(r.reason.find("test_motion postgrasp"), std::string::npos) << r.reason;
}

gd::results::TrialRecord Staged(const std::string& task, const std::string& demos,
                                std::vector<int> stages, gd::results::TrialStatus status) {
  gd::results::TrialRecord r;
  r.benchmark = "manipulation";
  r.split = "manipulation";
  r.hand = "shadow";
  r.method = "graspdreamer";
  r.variant = "full";
  r.demos = demos;
  r.task = task;
  r.status = status;
  const char* names[] = {"stage_generation", "stage_grasp", "stage_manipulation"};
  for (size_t i = 0; i < stages.size(); ++i) r.metrics[names[i]] = stages[i];
  return r;
}

TEST(ManipulationLayout, CountsEveryTrialAtEachStage) {
  using gd::results::TrialStatus;
  const std::vector<gd::results::TrialRecord> records = {
      Staged("pull_tissue", "clean", {1, 1, 1}, TrialStatus::kSuccess),
      Staged("pull_tissue", "clean", {1, 1, 0}, TrialStatus::kFailed),
      Staged("pull_tissue", "clean", {}, TrialStatus::kFailed),  // the method gave no plan
      Staged("open_pot", "clean", {1, 0, 0}, TrialStatus::kFailed),
      Staged("open_pot", "clean", {}, TrialStatus::kError)};
  gd::results::PaperTableOptions options;
  options.layout = gd::results::ParsePaperLayout("manipulation");
  const std::string table = gd::results::FormatPaperTable(records, {}, options);
  EXPECT_NE(
      table.find("| shadow | graspdreamer | clean | pull_tissue | 3 | 2/3 | 2/3 | 1/3 | 33.3 |"),
      std::string::npos)
      << table;
  EXPECT_NE(table.find("| open_pot | 2 (1 errors) | 1/2 | 0/2 | 0/2 | 0.0 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| all tasks | 5 (1 errors) | 3/5 | 2/5 | 1/5 | 20.0 |"), std::string::npos)
      << table;
  EXPECT_THROW(gd::results::FormatPaperTable({}, {}, options), gd::results::ResultsError);
}

TEST(ManipulationDemo, TheImplausibleProfileTurnsTheMotionDownThroughTheSupport) {
  const std::vector<ManipulationTask> tasks = gd::benchmarks::BuildManipulationTasks();
  const ManipulationTask& bottle = TaskOf(tasks, "manip-bottle");
  gd::benchmarks::synthetic::SyntheticDemoOptions options;
  options.render = false;
  options.object_motion = bottle.motion_W;
  options.num_frames = options.grasp_frame + 1 + 20;
  const auto clean =
      gd::benchmarks::synthetic::MakeSyntheticDemo(bottle.object, bottle.object.tasks[0], options);
  options.corruption = {"implausible-motion", 1.0};
  const auto wrong =
      gd::benchmarks::synthetic::MakeSyntheticDemo(bottle.object, bottle.object.tasks[0], options);
  // The hand's wrist, from the grasp frame to the last: up 12 cm, or down
  // to 5 cm below where it grasped.
  auto wrist_rise = [](const gd::benchmarks::synthetic::SyntheticDemo& demo) {
    const auto& frames = demo.bundle.frames;
    const Eigen::Isometry3d X_CW_grasp = frames[demo.bundle.grasp_frame].X_CW;
    const Eigen::Isometry3d X_CW_last = frames.back().X_CW;
    const Eigen::Isometry3d X_OC = demo.truth.X_OC;
    return ((X_OC * X_CW_last).translation() - (X_OC * X_CW_grasp).translation()).z();
  };
  EXPECT_NEAR(wrist_rise(clean), 0.12, 0.005);
  EXPECT_NEAR(wrist_rise(wrong), -0.05, 0.005);
}

// Two successful rollouts of the bottle, read back by Debian's h5py: the
// robomimic layout (tests/results/robomimic_check.py), then what the
// samples must hold if the recording is right: the commanded wrist rises
// with the hand, the action has the wrist's 7 numbers and one target per
// actuated joint, the camera sees the bottle move up the image.
TEST(PolicyExport, WritesSuccessfulRolloutsThatH5pyReadsInRobomimicsLayout) {
  if (std::system((std::string(gd::testing::kPython) + " -c 'import h5py' 2>/dev/null").c_str()) !=
      0)
    GTEST_SKIP() << "needs /usr/bin/python3 with h5py (Debian's python3-h5py, scripts/setup.sh)";
  gd::testing::ScratchDir dir("gd-policy-export");
  gd::harness::Suite suite = ManipulationSuite("[shadow]", "[manip-bottle]");
  gd::harness::PolicyExportOptions options;
  options.task = "pick_up_bottle";
  options.hand = "shadow";
  options.rollouts = 2;
  options.image_size = 32;
  options.depth = true;
  options.out = dir.path() / "bottle.hdf5";
  const gd::harness::PolicyExportReport report = gd::harness::ExportRollouts(suite, options);
  EXPECT_EQ(report.written, 2);
  EXPECT_GE(report.tried, 2);
  EXPECT_GT(report.bytes, 0u);
  const std::string check = fmt::format(
      "{} {}/tests/results/robomimic_check.py {} --demos 2 --image-key agentview_image "
      "--depth-key agentview_depth",
      gd::testing::kPython, GD_SOURCE_DIR, options.out.string());
  EXPECT_EQ(std::system(check.c_str()), 0) << check;
  gd::testing::WriteFile(dir.path() / "samples.py", R"(
import json, sys
import h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
env = json.loads(f["data"].attrs["env_args"])
assert env["env_kwargs"]["task"] == "pick_up_bottle", env
assert env["env_kwargs"]["camera"]["width"] == 32, env
for name in ("demo_0", "demo_1"):
    demo = f["data"][name]
    n = int(demo.attrs["num_samples"])
    actions, eef = demo["actions"][()], demo["obs/robot0_eef_pos"][()]
    joints = demo["obs/robot0_joint_pos"][()]
    # The built-in Shadow hand actuates each of its 22 joints.
    assert actions.dtype == np.float64 and actions.shape == (n, 7 + 22), actions.shape
    assert np.allclose(np.linalg.norm(actions[:, 3:7], axis=1), 1, atol=1e-6)
    rise = eef[-1, 2] - eef[0, 2]
    assert 0.08 < rise < 0.16, rise
    assert np.abs(actions[-1, :3] - eef[-1]).max() < 0.02, (actions[-1, :3], eef[-1])
    image = demo["obs/agentview_image"][()]
    assert image.shape == (n, 32, 32, 3) and image.dtype == np.uint8
    assert np.abs(image[-1].astype(int) - image[0].astype(int)).mean() > 1, "the view never changed"
    assert (demo["next_obs/robot0_eef_pos"][0] == eef[1]).all()
    assert demo["rewards"][-1] == 1 and demo["rewards"][:-1].sum() == 0
print("ok")
)");
  const std::string samples = fmt::format(
      "{} {} {}", gd::testing::kPython, (dir.path() / "samples.py").string(), options.out.string());
  EXPECT_EQ(std::system(samples.c_str()), 0) << samples;
}

}  // namespace

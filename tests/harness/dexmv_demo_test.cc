// The shared DexMV recording as a bundle: its frames checked against the
// YCB mustard bottle's own pieces (geometry the importer never reads), and
// graspdreamer planning from it through the recording's pose estimates.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "assets/demo_bundle.h"
#include "assets/dexmv_import.h"
#include "assets/object_set.h"
#include "harness/runner.h"
#include "harness/suite.h"
#include "metrics/object_distance.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Sequence() {
  return gd::testing::SharedDataDir() / "real_demos/dexmv_mustard/relocate_mustard_example_seq";
}

gd::assets::DexmvImportRequest Request() {
  gd::assets::DexmvImportRequest request;
  request.sequence = Sequence();
  request.object = "ycb/006_mustard_bottle";
  request.task = "pick up";
  request.part = "body";
  request.instruction = "Pick up the mustard bottle to move it.";
  return request;
}

// The mean distance of the five fingertips to the bottle's pieces, in frame t.
double TipDistance(const gd::assets::DemoBundle& bundle, const gd::metrics::ObjectDistance& bottle,
                   int t) {
  const gd::assets::DemoFrame& f = bundle.frames[t];
  double mean = 0;
  for (int tip : {4, 8, 12, 16, 20})
    mean += std::max(0.0, bottle.SignedDistance(f.X_CO->inverse() * f.keypoints_C[tip])) / 5;
  return mean;
}

TEST(DexmvImport, TheRecordingsHandHoldsTheBottleOnlyThroughItsCameraTransform) {
  GD_REQUIRE_SHARED_DATA();
  const gd::assets::DemoBundle bundle = gd::assets::ImportDexmvSequence(Request());
  EXPECT_EQ(bundle.frame_count, 122);
  EXPECT_EQ(bundle.object_poses, "estimate:dexmv");
  EXPECT_EQ(bundle.grasp_frame, 70);
  const gd::metrics::ObjectDistance bottle(
      gd::assets::ObjectSet(gd::testing::SharedDataDir() / "real_objects")
          .LoadObject("ycb/006_mustard_bottle")
          .pieces);
  // Held from the grasp to the end, and far before it.
  for (int t = bundle.grasp_frame; t < bundle.frame_count; t += 10)
    EXPECT_LT(TipDistance(bundle, bottle, t), 0.03) << "frame " << t;
  EXPECT_GT(TipDistance(bundle, bottle, 0), 0.2);
  // Without the transform between the two cameras the hand misses the bottle.
  gd::assets::DexmvImportRequest same_camera = Request();
  same_camera.X_OH = Eigen::Isometry3d::Identity();
  same_camera.grasp_frame = 70;
  const gd::assets::DemoBundle wrong = gd::assets::ImportDexmvSequence(same_camera);
  EXPECT_GT(TipDistance(wrong, bottle, 100), 0.1);

  gd::testing::ScratchDir dir("dexmv");
  gd::assets::WriteDemoBundle(dir.path(), bundle);
  const gd::assets::DemoCheckResult check = gd::assets::CheckDemoBundle(dir.path());
  EXPECT_TRUE(check.ok()) << check.problems.front();
}

TEST(DexmvImport, AMissingOrMisshapenFileIsNamed) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("dexmv-bad");
  fs::copy(Sequence(), dir.path() / "seq", fs::copy_options::recursive);
  gd::assets::DexmvImportRequest request = Request();
  request.sequence = dir.path() / "seq";
  fs::remove(dir.path() / "seq/object_pose/50.npy");
  EXPECT_THAT(gd::testing::InputErrorOf([&] { gd::assets::ImportDexmvSequence(request); }),
              HasSubstr("object_pose/50.npy: missing"));
  fs::copy_file(dir.path() / "seq/hand_pose/mano_3.npy", dir.path() / "seq/hand_pose/joints_3.npy",
                fs::copy_options::overwrite_existing);
  EXPECT_THAT(
      gd::testing::InputErrorOf([&] { gd::assets::ImportDexmvSequence(request); }),
      HasSubstr(
          "joints_3.npy: expected a numeric array of shape (21, 3), found dtype <f4 shape (61,)"));
}

TEST(DexmvImport, GraspDreamerPlansFromTheRealDemonstrationThroughItsPoseEstimates) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("dexmv-run");
  const fs::path demos = dir.path() / "demos";
  gd::assets::WriteDemoBundle(demos / "ycb/006_mustard_bottle" / "pick up",
                              gd::assets::ImportDexmvSequence(Request()));
  const std::string yaml = fmt::format(
      R"(suite: dexmv
benchmarks:
  - name: objects
    root: "{}"
    annotations: "{}"
    objects: [ycb/006_mustard_bottle]
hands: [allegro]
methods:
  - {{name: graspdreamer, demos: "folder:{}", pipeline: {{registration: object_poses}}}}
protocol: {{name: dexgraspnet, test_time: 0.3, settle_time: 0.1}}
)",
      (gd::testing::SharedDataDir() / "real_objects").string(),
      (fs::path(GD_SOURCE_DIR) / "benchmarks/annotations/real_objects").string(), demos.string());
  gd::harness::RunOptions options;
  options.out = dir.path() / "run";
  options.progress = false;
  gd::harness::RunSuite(gd::harness::ParseSuite(yaml, "dexmv.yaml", dir.path()), options);
  int planned = 0;
  for (const auto& r : gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll()) {
    EXPECT_EQ(r.variant, "registration=object_poses+oracle_scene_pose");
    if (r.task != "pick up") {
      EXPECT_EQ(r.outcome, "invalid_input") << r.task;  // no demonstration for it
      continue;
    }
    ++planned;
    EXPECT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    EXPECT_EQ(r.demos, "dexmv-recording");
    const nlohmann::json details = nlohmann::json::parse(r.details_json);
    EXPECT_THAT(details.dump(),
                HasSubstr("through the demonstration's object poses (estimate:dexmv)"));
  }
  EXPECT_EQ(planned, 1);
  // The default registration cannot place a recording whose camera is unknown, and says so.
  options.out = dir.path() / "default";
  const std::string full = yaml.substr(0, yaml.find(", pipeline:")) + "}\nprotocol: dexgraspnet\n";
  gd::harness::RunSuite(gd::harness::ParseSuite(full, "full.yaml", dir.path()), options);
  for (const auto& r : gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll()) {
    if (r.task == "pick up") {
      EXPECT_THAT(r.reason, HasSubstr("the demonstration's camera is unknown"));
    }
  }
}

// The synthetic generator's object poses are its truth: the variant that
// reads object poses refuses them rather than plan from ground truth.
TEST(DexmvImport, RegistrationThroughObjectPosesRefusesTheGeneratorsTruth) {
  gd::testing::ScratchDir dir("poses-truth");
  const std::string yaml = R"(suite: truth
benchmarks:
  - {name: mini, objects: [mini-mug]}
hands: [allegro]
methods:
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {registration: object_poses}}
)";
  gd::harness::RunOptions options;
  options.out = dir.path() / "run";
  options.progress = false;
  gd::harness::RunSuite(gd::harness::ParseSuite(yaml, "truth.yaml", dir.path()), options);
  for (const auto& r : gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll()) {
    EXPECT_EQ(r.status, gd::results::TrialStatus::kFailed);  // the method cannot plan
    EXPECT_THAT(r.reason, HasSubstr("object poses a pose estimator made (object_poses "
                                    "estimate:<tool>), found 'truth'"));
  }
}

}  // namespace

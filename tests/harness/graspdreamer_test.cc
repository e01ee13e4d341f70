#include "harness/methods/graspdreamer.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"
#include "assets/npy.h"
#include "assets/npz.h"
#include "assets/observation.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/registry.h"
#include "harness/runner.h"
#include "render/raycast.h"
#include "results/clustered.h"
#include "results/paired.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::harness::ParseSuite;
using gd::harness::Suite;
using ::testing::HasSubstr;

Suite MiniSuite(const std::string& hands, const std::string& methods, int seeds = 1,
                const fs::path& base = fs::current_path()) {
  return ParseSuite(fmt::format("suite: t\nseeds: {}\nbenchmarks: [{{name: mini, split: mini}}]\n"
                                "hands: {}\nmethods:\n{}\nprotocol: dexgraspnet\n",
                                seeds, hands, methods),
                    "t.yaml", base);
}

gd::harness::TrialSpec Find(const Suite& suite, const std::string& object,
                            const std::string& task) {
  for (const gd::harness::TrialSpec& t : gd::harness::ExpandTrials(suite))
    if (t.object == object && t.task == task) return t;
  ADD_FAILURE() << "no trial " << object << " " << task;
  return {};
}

gd::harness::RunReport RunWithTwoThreads(const Suite& suite, const fs::path& out) {
  gd::harness::RunOptions options;
  options.out = out;
  options.threads = 2;
  options.progress = false;
  return gd::harness::RunSuite(suite, options);
}

const gd::harness::DemoSource& Demos(const Suite& suite, int method) {
  return dynamic_cast<const gd::harness::GraspDreamerMethod&>(*suite.methods[method].method)
      .demos();
}

nlohmann::json Stage(const gd::results::TrialRecord& record, const std::string& name) {
  const nlohmann::json details = nlohmann::json::parse(record.details_json);
  for (const nlohmann::json& stage : details["stages"])
    if (stage["stage"] == name) return stage;
  ADD_FAILURE() << "no stage " << name;
  return {};
}

TEST(GraspDreamerSuiteTest, SwitchesNameTheVariantAndSourcesParse) {
  gd::testing::ScratchDir dir("gd-switches");
  fs::create_directories(dir.path() / "bundles/veo");
  const Suite suite = MiniSuite("[allegro]", R"(
  - {name: graspdreamer, demos: "synthetic:scale-drift", demo_strength: 0.5}
  - {name: graspdreamer, demos: "synthetic:scale-drift", pipeline: {hand_opt: false, contact: false}}
  - {name: graspdreamer, demos: "folder:bundles/veo"})",
                                1, dir.path());
  ASSERT_EQ(suite.methods.size(), 3u);
  EXPECT_EQ(suite.methods[0].variant, "full");
  EXPECT_EQ(Demos(suite, 0).strength, 0.5);
  EXPECT_EQ(suite.methods[1].variant, "hand_opt=off,contact=off");
  EXPECT_EQ(Demos(suite, 2).kind, "folder");
  EXPECT_EQ(Demos(suite, 2).Label(), "veo");
  // 11 (object, task) pairs per method, none on other benchmarks.
  EXPECT_EQ(gd::harness::ExpandTrials(suite).size(), 33u);
}

TEST(GraspDreamerSuiteTest, BadSourcesAndKeysNameTheKey) {
  try {
    MiniSuite("[allegro]", "  - {name: graspdreamer, demos: \"synthetic:blurry\"}");
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("methods.0.demos"));
    EXPECT_THAT(e.what(), HasSubstr("'blurry'"));
    EXPECT_THAT(e.what(), HasSubstr("scale-drift"));
  }
  EXPECT_THROW(
      MiniSuite("[allegro]", "  - {name: heuristic-palm-facing, demos: \"synthetic:clean\"}"),
      gd::InputError);
  EXPECT_THROW(MiniSuite("[allegro]", "  - {name: graspdreamer, pipeline: {hand_opt: maybe}}"),
               gd::InputError);
  EXPECT_THROW(MiniSuite("[allegro]", "  - {name: graspdreamer, pipeline: {denoise: true}}"),
               gd::InputError);
}

// A synthetic demonstration whose frame 0 is the trial's observation view
// (a generated video starts from the observation image), and that view.
struct ObservedDemo {
  gd::harness::BenchmarkObject object;
  gd::assets::Observation seen;
  gd::benchmarks::synthetic::SyntheticDemoOptions options;
};
ObservedDemo ObservedDemoOptions(const Suite& suite, const std::string& code) {
  ObservedDemo out;
  out.object = gd::harness::MakeBenchmark(suite.benchmarks[0])->LoadObject(code);
  out.seen =
      gd::harness::RenderObservation(suite.observation, out.object.pieces, out.object.support_z, 0);
  out.options.width = out.seen.camera.width;
  out.options.height = out.seen.camera.height;
  out.options.focal = out.seen.camera.fx;
  out.options.X_OC = Eigen::Translation3d(-out.object.demo_model->p_WM) * out.seen.X_WC;
  return out;
}

TEST(GraspDreamerTrialTest, EveryStageRunsOnAScaleDriftDemonstration) {
  const Suite suite =
      MiniSuite("[allegro]", "  - {name: graspdreamer, demos: \"synthetic:scale-drift\"}");
  const gd::results::TrialRecord record =
      gd::harness::RunOneTrial(suite, Find(suite, "mini-bottle", "pour"));
  ASSERT_NE(record.status, gd::results::TrialStatus::kError) << record.reason;
  EXPECT_EQ(record.demos, "scale-drift");
  // Scale-drift puts the hand 1.5-2x too far; hand_opt brings the scale back.
  const nlohmann::json hand_opt = Stage(record, "hand_opt");
  EXPECT_TRUE(hand_opt["ran"]);
  EXPECT_GT(hand_opt["values"]["mean_scale"].get<double>(), 0.5);
  EXPECT_LT(hand_opt["values"]["mean_scale"].get<double>(), 0.67);
  // The rendered hand is the demonstrator's own surface, not the capsules
  // the optimiser fits: a residual of a few millimetres remains.
  EXPECT_LT(hand_opt["values"]["icp_rms_after_mm"].get<double>(), 3.0);
  EXPECT_TRUE(Stage(record, "registration")["ran"]);
  EXPECT_EQ(nlohmann::json::parse(record.details_json)["grasp_type"], "LargeDiameter");
  const nlohmann::json contact = Stage(record, "contact");
  EXPECT_TRUE(contact["ran"]);
  EXPECT_LT(contact["values"]["distance_after_mm"].get<double>(),
            contact["values"]["distance_before_mm"].get<double>());
  for (const char* stage : {"hand_opt", "retarget", "contact"})
    EXPECT_GT(record.timings.at(stage), 0) << stage;
}

// The grasp type comes from a user's rules file, or from a VLM provider
// (here a shell line standing in for one) that replaces the rules.
TEST(GraspDreamerTrialTest, UserRulesAndAProviderDecideTheGraspType) {
  gd::testing::ScratchDir dir("gd-grasp-type");
  gd::testing::WriteFile(
      dir.path() / "rules.yaml",
      "schema: 1\nrules:\n  - {task: \"*\", object: \"*\", part: \"*\", type: Tripod}\n");
  const Suite suite = MiniSuite("[allegro]", fmt::format(R"(
  - {{name: graspdreamer, variant: rules, pipeline: {{taxonomy_rules: "{}"}}}}
  - {{name: graspdreamer, variant: vlm, pipeline: {{grasp_type_provider: {{command: "echo '{{\"type\": \"PowerSphere\"}}' > {{out}}/grasp_type.json", cache: false}}}}}})",
                                                         (dir.path() / "rules.yaml").string()));
  for (const gd::harness::TrialSpec& t : gd::harness::ExpandTrials(suite)) {
    if (t.object != "mini-knife" || t.task != "cut") continue;
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(suite, t);
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    const nlohmann::json details = nlohmann::json::parse(r.details_json);
    if (suite.methods[t.method].variant == "rules") {
      EXPECT_EQ(details["grasp_type"], "Tripod");
      EXPECT_THAT(details["grasp_type_source"].get<std::string>(), HasSubstr("rules.yaml:3"));
    } else {
      EXPECT_EQ(details["grasp_type"], "PowerSphere");
      EXPECT_EQ(details["grasp_type_source"], "provider");
    }
  }
}

TEST(GraspDreamerTrialTest, ReadsBundlesFromAFolderByObjectAndTask) {
  gd::testing::ScratchDir dir("gd-folder-demos");
  const gd::benchmarks::MiniObject mug = gd::benchmarks::BuildMiniObjects().front();
  gd::benchmarks::synthetic::SyntheticDemoOptions options =
      ObservedDemoOptions(MiniSuite("[shadow]", "  - graspdreamer"), mug.code).options;
  options.corruption = {"depth-affine", 1.0};
  gd::benchmarks::synthetic::WriteSyntheticDemo(
      dir.path() / "veo" / mug.code / mug.tasks[0].task,
      gd::benchmarks::synthetic::MakeSyntheticDemo(mug, mug.tasks[0], options));
  const Suite suite =
      MiniSuite("[shadow]", fmt::format("  - {{name: graspdreamer, demos: \"folder:{}\"}}",
                                        (dir.path() / "veo").string()));
  const gd::results::TrialRecord ok =
      gd::harness::RunOneTrial(suite, Find(suite, mug.code, mug.tasks[0].task));
  ASSERT_NE(ok.status, gd::results::TrialStatus::kError) << ok.reason;
  EXPECT_EQ(ok.demos, "synthetic");  // the bundle's generator
  // The PNG depth went through the affine error; registration takes it out.
  const nlohmann::json calibration = Stage(ok, "registration");
  EXPECT_TRUE(calibration["ran"]);
  EXPECT_GT(calibration["values"]["rms_before_mm"].get<double>(), 5.0);
  EXPECT_LT(calibration["values"]["rms_after_mm"].get<double>(), 3.0);
  // A pair without a bundle is that trial's failure (the method had no
  // demonstration to plan from), naming the file.
  const gd::results::TrialRecord missing =
      gd::harness::RunOneTrial(suite, Find(suite, "mini-knife", "cut"));
  EXPECT_EQ(missing.status, gd::results::TrialStatus::kFailed);
  EXPECT_EQ(missing.metrics.at("success"), 0);
  EXPECT_EQ(missing.outcome, "invalid_input");
  EXPECT_THAT(missing.reason, HasSubstr("mini-knife/cut"));
}

std::string F8(const std::vector<int64_t>& shape, const std::vector<double>& values) {
  return gd::assets::EncodeNpy("<f8", shape, values.data());
}

// A real tool chain's bundle: HaMeR's per-frame files and Video-Depth-
// Anything's depths (no object pose anywhere), imported by `gdbench demo
// import`, then run on the mini mug. The files hold a synthetic hand's
// motion seen from the trial's observation camera, as HaMeR's crop camera
// (f = 5000/256 · 320 px: the hand 19.5 times farther, its shape metric) and
// a depth model with a 5 % scale error would report it.
TEST(GraspDreamerTrialTest, AnImportedBundleWithoutObjectPosesRunsEndToEnd) {
  gd::testing::ScratchDir dir("gd-imported");
  Suite suite = MiniSuite("[allegro]", "  - graspdreamer");
  const ObservedDemo observed = ObservedDemoOptions(suite, "mini-mug");
  const gd::assets::Observation& seen = observed.seen;
  const gd::benchmarks::MiniObject& model = observed.object.demo_model->object;
  const gd::benchmarks::synthetic::SyntheticDemo demo =
      gd::benchmarks::synthetic::MakeSyntheticDemo(model, model.tasks[0], observed.options);
  const int W = seen.camera.width, H = seen.camera.height, T = demo.bundle.frame_count;
  const double hamer_focal = 5000.0 / 256 * std::max(W, H), box = std::max(W, H);
  std::vector<float> depths;
  fs::create_directories(dir.path() / "hamer");
  for (int t = 0; t < T; ++t) {
    gd::render::WriteRgbPng(dir.path() / "frames" / fmt::format("{:05d}.png", t), demo.images[t]);
    for (float d : demo.images[t].depth) depths.push_back(1.05f * d);
    const gd::assets::DemoFrame& frame = demo.bundle.frames[t];
    // HaMeR's hand: the metric shape about the wrist, placed where the wrist's
    // pixel and the hand's size in the image put it for HaMeR's focal length.
    const Eigen::Vector3d& wrist = frame.keypoints_C[0];
    const Eigen::Vector3d t_full(wrist.x(), wrist.y(), wrist.z() * hamer_focal / seen.camera.fx);
    std::vector<double> kp, R;
    for (int i = 0; i < 21; ++i)
      for (int a = 0; a < 3; ++a) kp.push_back(frame.keypoints_C[i][a] - wrist[a]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R.push_back(frame.X_CW.linear()(r, c));
    const double s = 2 * hamer_focal / (box * t_full.z());
    gd::assets::WriteNpz(dir.path() / "hamer" / fmt::format("{:05d}.npz", t),
                         {{"pred_keypoints_3d", F8({21, 3}, kp)},
                          {"pred_cam", F8({3}, {s, t_full.x(), t_full.y()})},
                          {"global_orient", F8({1, 3, 3}, R)},
                          {"box_center", F8({2}, {W / 2.0, H / 2.0})},
                          {"box_size", F8({}, {box})},
                          {"img_size", F8({2}, {double(W), double(H)})},
                          {"right", F8({}, {1})}},
                         false);
  }
  gd::assets::WriteNpz(dir.path() / "depths.npz",
                       {{"depths", gd::assets::EncodeNpy("<f4", {T, H, W}, depths.data())}}, true);
  const fs::path bundle = dir.path() / "veo/mini-mug/drink";
  const std::string import = fmt::format(
      "'{}' demo import --hamer '{}' --depth '{}' --depth-units metres --frames '{}' --task drink "
      "--object mini-mug --part handle --generator test-video-model --grasp-frame {} --out '{}' "
      "2> '{}'",
      GD_GDBENCH, (dir.path() / "hamer").string(), (dir.path() / "depths.npz").string(),
      (dir.path() / "frames").string(), demo.bundle.grasp_frame, bundle.string(),
      (dir.path() / "stderr.txt").string());
  ASSERT_EQ(std::system(import.c_str()), 0) << gd::testing::ReadFile(dir.path() / "stderr.txt");
  const gd::assets::DemoBundle imported = gd::assets::ReadDemoBundle(bundle);
  ASSERT_FALSE(imported.frames[0].X_CO);

  suite = MiniSuite("[allegro]", fmt::format("  - {{name: graspdreamer, demos: \"folder:{}\"}}",
                                             (dir.path() / "veo").string()));
  const gd::results::TrialRecord record =
      gd::harness::RunOneTrial(suite, Find(suite, "mini-mug", "drink"));
  ASSERT_NE(record.status, gd::results::TrialStatus::kError) << record.reason;
  // Planned and simulated: the outcome is the simulation's, not a planning failure.
  EXPECT_TRUE(record.outcome == "held" || record.outcome == "moved" || record.outcome == "dropped")
      << record.outcome << ": " << record.reason;
  const nlohmann::json registration = Stage(record, "registration");
  EXPECT_TRUE(registration["ran"]) << registration.dump();
  EXPECT_NEAR(registration["values"]["scale"].get<double>(), 1 / 1.05, 0.01);
  const nlohmann::json details = nlohmann::json::parse(record.details_json);
  int contacts = 0;
  for (const auto& [link, count] : details["contacts_per_link"].items())
    contacts += count.get<int>();
  EXPECT_GT(contacts, 0) << details.dump();
}

// The paper's Table II setting: graspdreamer on DexGraspNet objects, one
// trial per (object, task) of the sample's annotations, with both
// dexterous hands; each plan reaches the simulation.
TEST(GraspDreamerTrialTest, RunsOnTheDexGraspNetSampleTasksWithBothDexterousHands) {
  GD_REQUIRE_SHARED_DATA();
  const fs::path suite_file = fs::path(GD_SOURCE_DIR) / "benchmarks/dexgraspnet_tasks.yaml";
  const Suite suite = gd::harness::LoadSuite(suite_file);
  const std::vector<gd::harness::TrialSpec> trials = gd::harness::ExpandTrials(suite);
  EXPECT_EQ(trials.size(), 3u * 2 * 2 * 2 * 3);  // objects × tasks × hands × methods × seeds
  for (const gd::harness::TrialSpec& t : trials) {
    if (suite.methods[t.method].name != "graspdreamer" || t.seed_index != 0 ||
        t.object != "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03" || t.task != "drink")
      continue;
    EXPECT_DOUBLE_EQ(t.scale, 0.1);
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(suite, t);
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    EXPECT_TRUE(r.outcome == "held" || r.outcome == "moved" || r.outcome == "dropped")
        << suite.hands[t.hand].name << ": " << r.outcome << ": " << r.reason;
    EXPECT_TRUE(Stage(r, "registration")["ran"]);
    EXPECT_GT(Stage(r, "object")["values"]["part_pieces"].get<double>(), 0);
  }
}

TEST(GraspDreamerTrialTest, AFailingProviderIsTheTrialsStatusWithItsStderr) {
  gd::testing::ScratchDir dir("gd-provider-demos");
  const fs::path providers = fs::path(GD_SOURCE_DIR) / "tests/harness/providers";
  gd::testing::WriteFile(dir.path() / "failing.yaml",
                         fmt::format("generator: {{command: [\"{}\"], retries: 0, cache: false}}\n",
                                     (providers / "fail.sh").string()));
  gd::testing::WriteFile(
      dir.path() / "synth.yaml",
      fmt::format(
          "generator: {{command: [\"{}\", \"{}\", \"{{request}}\", \"{{out}}\"], cache: false}}\n",
          (providers / "synth.sh").string(), GD_GDBENCH));
  const Suite suite = MiniSuite("[allegro]", fmt::format(R"(
  - {{name: graspdreamer, demos: "providers:{}"}}
  - {{name: graspdreamer, demos: "providers:{}"}})",
                                                         (dir.path() / "failing.yaml").string(),
                                                         (dir.path() / "synth.yaml").string()));
  std::vector<gd::harness::TrialSpec> mug;
  for (const gd::harness::TrialSpec& t : gd::harness::ExpandTrials(suite))
    if (t.object == "mini-mug" && t.task == "drink") mug.push_back(t);
  ASSERT_EQ(mug.size(), 2u);
  for (const gd::harness::TrialSpec& t : mug) {
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(suite, t);
    if (Demos(suite, t.method).path.filename() == "failing.yaml") {
      EXPECT_EQ(r.status, gd::results::TrialStatus::kFailed);
      EXPECT_EQ(r.outcome, "provider_failed");
      EXPECT_THAT(r.reason, HasSubstr("weights not found"));
    } else {
      // An unrendered bundle: no depth, so hand_opt says why it did not run.
      EXPECT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
      EXPECT_FALSE(Stage(r, "hand_opt")["ran"]);
      EXPECT_THAT(Stage(r, "hand_opt")["note"].get<std::string>(), HasSubstr("no depth"));
    }
  }
}

// The providers see what the robot's camera saw: the video generator gets
// the trial's observation as a capture folder (the image it is conditioned
// on), and a failing segmenter (`perception: provider`) fails the trial.
TEST(GraspDreamerTrialTest, ProvidersAreGivenTheTrialsObservation) {
  gd::testing::ScratchDir dir("gd-provider-observation");
  const fs::path request = dir.path() / "generator_request.json";
  gd::testing::WriteFile(
      dir.path() / "gen.yaml",
      fmt::format("generator: {{command: \"cp {{request}} '{}'; exit 3\", retries: 0, cache: "
                  "false}}\n",
                  request.string()));
  const Suite suite =
      MiniSuite("[allegro]", fmt::format("  - {{name: graspdreamer, demos: \"providers:{}\"}}",
                                         (dir.path() / "gen.yaml").string()));
  const gd::results::TrialRecord r =
      gd::harness::RunOneTrial(suite, Find(suite, "mini-mug", "drink"));
  EXPECT_EQ(r.outcome, "provider_failed");
  const nlohmann::json sent = nlohmann::json::parse(gd::testing::ReadFile(request));
  const gd::assets::Observation seen =
      gd::assets::ReadObservationCapture(sent["observation"].get<std::string>());
  int on_object = 0;
  for (int v = 0; v < seen.camera.height; ++v)
    for (int u = 0; u < seen.camera.width; ++u)
      if (seen.MaskAt(u, v)) {
        ++on_object;
        EXPECT_NEAR(seen.DepthAt(u, v), suite.observation.view.distance, 0.15);
      }
  EXPECT_GT(on_object, 1000);
  EXPECT_EQ(seen.perception, "oracle");

  const Suite segmented = ParseSuite(
      "suite: t\nbenchmarks: [{name: mini, split: mini}]\nhands: [allegro]\n"
      "methods: [{name: graspdreamer}]\nprotocol: dexgraspnet\n"
      "observation: {perception: provider, segmenter: {command: \"echo no model >&2; exit 1\", "
      "retries: 0}}\n",
      "t.yaml", dir.path());
  const gd::results::TrialRecord failed =
      gd::harness::RunOneTrial(segmented, Find(segmented, "mini-mug", "drink"));
  EXPECT_EQ(failed.status, gd::results::TrialStatus::kFailed);
  EXPECT_EQ(failed.outcome, "provider_failed");
  EXPECT_THAT(failed.reason, HasSubstr("segmenter"));
  EXPECT_THAT(failed.reason, HasSubstr("no model"));
  EXPECT_THROW(ParseSuite("suite: t\nbenchmarks: [{name: mini, split: mini}]\nhands: [allegro]\n"
                          "methods: [{name: graspdreamer}]\nobservation: {perception: provider}\n",
                          "t.yaml", dir.path()),
               gd::InputError);
}

// `part_source: provider`: the part segmenter's mask on the observation is
// what the pipeline takes for the task part. A mask over the whole image
// makes every observed piece the part; an empty one, none.
TEST(GraspDreamerTrialTest, APartSegmenterDecidesWhereTheTaskPartIs) {
  gd::testing::ScratchDir dir("gd-part-segmenter");
  for (int fill : {0, 255}) {
    ASSERT_TRUE(cv::imwrite((dir.path() / fmt::format("mask{}.png", fill)).string(),
                            cv::Mat(240, 320, CV_8UC1, cv::Scalar(fill))));
  }
  const Suite suite = MiniSuite("[allegro]", fmt::format(R"(
  - {{name: graspdreamer, variant: all, pipeline: {{part_source: provider, part_segmenter: {{command: "cp '{0}/mask255.png' {{out}}/part_mask.png"}}}}}}
  - {{name: graspdreamer, variant: none, pipeline: {{part_source: provider, part_segmenter: {{command: "cp '{0}/mask0.png' {{out}}/part_mask.png"}}}}}})",
                                                         dir.path().string()));
  int ran = 0;
  for (const gd::harness::TrialSpec& t : gd::harness::ExpandTrials(suite)) {
    if (t.object != "mini-mug" || t.task != "drink") continue;
    ++ran;
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(suite, t);
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    ASSERT_FALSE(r.details_json.empty()) << r.reason;
    const nlohmann::json object = Stage(r, "object");
    const double pieces = object["values"]["pieces"], part = object["values"]["part_pieces"];
    EXPECT_GT(pieces, 50);
    EXPECT_EQ(part, r.variant == "all" ? pieces : 0) << r.variant;
    EXPECT_THAT(object["note"].get<std::string>(), HasSubstr("part from the provider"));
  }
  EXPECT_EQ(ran, 2);
  EXPECT_THROW(
      MiniSuite("[allegro]", "  - {name: graspdreamer, pipeline: {part_source: provider}}"),
      gd::InputError);
}

// On the mini suite's TaskGrasp tree the scans are centred on the cloud's
// mean, so the plan made in the demonstration's object frame must be moved
// into the scan's: a grasp put in the wrong frame would hold no cloud
// points between its pads (PIA 0) and match no candidate near it.
TEST(GraspDreamerTrialTest, GraspsLandOnTheTaskPartOfTheTaskGraspTree) {
  gd::testing::ScratchDir dir("gd-taskgrasp");
  const Suite suite = ParseSuite(R"(suite: t
benchmarks: [{name: mini-taskgrasp, split: t/0}, {name: mini-taskgrasp, split: o/0}]
hands: [robotiq-2f85]
methods: [{name: graspdreamer, demos: "synthetic:clean"}]
protocol: jaw-lift-shake
)",
                                 "t.yaml", fs::current_path());
  const gd::harness::RunReport report = RunWithTwoThreads(suite, dir.path());
  EXPECT_EQ(report.errors, 0);
  const auto records = gd::results::OpenRun(dir.path()).LoadAll();
  ASSERT_GE(records.size(), 8u);
  int positives = 0;
  for (const gd::results::TrialRecord& r : records) {
    SCOPED_TRACE(r.object + " " + r.task);
    ASSERT_TRUE(r.metrics.count("pia"));
    EXPECT_GT(r.metrics.at("pia"), 0);
    // SE(3) distance (m, 5 cm per radian): within a few cm and degrees of a
    // candidate; a grasp in the wrong frame lands tens of cm away.
    EXPECT_LT(nlohmann::json::parse(r.details_json)["match_distance"].get<double>(), 0.15);
    positives += r.metrics.at("success") > 0.5;
  }
  EXPECT_GE(positives, 2);
}

// The ablation pairs each variant's trial with the full pipeline's on the
// same (object, task, demonstration): 3 seeds of 11 (object, task) pairs are
// 33 pairs in 11 clusters, and its p is the clustered sign-flip test's, which
// three copies of a cluster's outcome do not make smaller.
TEST(GraspDreamerAblationTest, VariantsPairWithTheFullPipelineByCluster) {
  gd::testing::ScratchDir dir("gd-ablation");
  const Suite suite = MiniSuite("[allegro]", R"(
  - {name: graspdreamer, demos: "synthetic:scale-drift"}
  - {name: graspdreamer, demos: "synthetic:scale-drift", pipeline: {hand_opt: false}})",
                                3);
  const gd::harness::RunReport report = RunWithTwoThreads(suite, dir.path());
  EXPECT_EQ(report.errors, 0);
  const auto records = gd::results::OpenRun(dir.path()).LoadAll();
  const auto comparisons = gd::results::ComparePairedVariants(records);
  ASSERT_EQ(comparisons.size(), 1u);
  const gd::results::PairedComparison& c = comparisons[0];
  std::cout << fmt::format(
      "{} {}: full {}/{}, variant {}/{}, discordant {}/{} in {} clusters, p {:.3g}\n", c.hand,
      c.variant, c.base_successes, c.pairs, c.successes, c.pairs, c.only_base, c.only_variant,
      c.discordant_clusters, c.p_value);
  EXPECT_EQ(c.pairs, 33);
  EXPECT_EQ(c.clusters, 11);
  // The p of the clustered test on these very outcomes, rebuilt here.
  std::map<std::string, gd::results::PairedCluster> clusters;
  std::map<std::tuple<std::string, std::string, int>, int> full;
  for (const auto& r : records) {
    const int seed = nlohmann::json::parse(r.details_json).value("seed_index", 0);
    if (r.variant == "full") full[{r.object, r.task, seed}] = r.metrics.at("success") > 0.5;
  }
  for (const auto& r : records) {
    if (r.variant == "full") continue;
    const int seed = nlohmann::json::parse(r.details_json).value("seed_index", 0);
    auto& cluster = clusters[r.object + "|" + r.task];
    cluster.cluster = r.object + "|" + r.task;
    cluster.pairs.push_back({full.at({r.object, r.task, seed}), r.metrics.at("success") > 0.5});
  }
  std::vector<gd::results::PairedCluster> list;
  for (const auto& [name, cluster] : clusters) list.push_back(cluster);
  EXPECT_DOUBLE_EQ(c.p_value, gd::results::ClusteredSignFlipTest(list).p_value);
  EXPECT_GE(c.p_value, gd::results::McNemarExactP(c.only_base, c.only_variant));
  EXPECT_THAT(report.ablation_table, HasSubstr("hand_opt=off vs full"));
}

}  // namespace

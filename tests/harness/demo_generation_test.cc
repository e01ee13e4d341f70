// `demo generate` with the models' own steps: a video generator, a depth
// model and a hand estimator as providers (stand-ins copying files in the
// real formats), imported into a bundle.

#include "harness/demo_generation.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>

#include "assets/demo_bundle.h"
#include "assets/npy.h"
#include "assets/npz.h"
#include "render/raycast.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 64, kHeight = 48, kFrames = 3;

std::string F8(const std::vector<int64_t>& shape, const std::vector<double>& values) {
  return gd::assets::EncodeNpy("<f8", shape, values.data());
}

// What the three models would have written, in their formats: PNG frames and
// generation.json; Video-Depth-Anything's depths.npz; HaMeR's per-frame npz
// (a right hand, identity orientation, the crop box on the whole image).
fs::path PrepareModelOutputs(const fs::path& root, std::vector<Eigen::Vector3d>& keypoints) {
  gd::render::RaycastImage image;
  image.width = kWidth;
  image.height = kHeight;
  image.rgb.assign(3 * kWidth * kHeight, 128);
  for (int t = 0; t < kFrames; ++t)
    gd::render::WriteRgbPng(root / "video/frames" / fmt::format("{:05d}.png", t), image);
  gd::testing::WriteFile(root / "video/generation.json",
                         R"({"generator": "test-video-model", "prompt": "a hand picks up the mug",)"
                         R"( "grasp_frame": 1})");
  std::vector<float> depths(kFrames * kWidth * kHeight, 0.5f);
  fs::create_directories(root / "depth");
  gd::assets::WriteNpz(
      root / "depth/depths.npz",
      {{"depths", gd::assets::EncodeNpy("<f4", {kFrames, kHeight, kWidth}, depths.data())}}, true);
  keypoints.clear();
  std::vector<double> kp;
  for (int k = 0; k < 21; ++k) {
    keypoints.emplace_back(0.01 * k, -0.005 * k, 0.002 * k);
    for (int i = 0; i < 3; ++i) kp.push_back(keypoints.back()[i]);
  }
  fs::create_directories(root / "hamer");
  for (int t = 0; t < kFrames; ++t) {
    gd::assets::WriteNpz(root / "hamer" / fmt::format("{:05d}.npz", t),
                         {{"pred_keypoints_3d", F8({21, 3}, kp)},
                          {"pred_cam", F8({3}, {1, 0, 0})},
                          {"global_orient", F8({1, 3, 3}, {1, 0, 0, 0, 1, 0, 0, 0, 1})},
                          {"box_center", F8({2}, {kWidth / 2.0, kHeight / 2.0})},
                          {"box_size", F8({}, {64})},
                          {"img_size", F8({2}, {kWidth, kHeight})},
                          {"right", F8({}, {1})}},
                         false);
  }
  return root;
}

std::string Providers(const fs::path& prepared, const std::string& hands_command) {
  const fs::path copy = fs::path(GD_SOURCE_DIR) / "tests/harness/providers/copy.sh";
  return fmt::format(R"(generator: {{command: [/bin/sh, "{0}", "{1}/video", "{{out}}"], retries: 0}}
depth: {{command: [/bin/sh, "{0}", "{1}/depth", "{{out}}"]}}
hands: {{command: {2}, retries: 0}}
depth_units: metres
)",
                     copy.string(), prepared.string(), hands_command);
}

TEST(DemoGenerationTest, ImportsTheModelsOutputsIntoAVerifiedBundle) {
  gd::testing::ScratchDir dir("demo_generation");
  std::vector<Eigen::Vector3d> keypoints;
  const fs::path prepared = PrepareModelOutputs(dir.path() / "prepared", keypoints);
  const fs::path copy = fs::path(GD_SOURCE_DIR) / "tests/harness/providers/copy.sh";
  gd::testing::WriteFile(
      dir.path() / "providers.yaml",
      Providers(prepared, fmt::format(R"([/bin/sh, "{}", "{}/hamer", "{{out}}"])", copy.string(),
                                      prepared.string())));
  const gd::harness::DemoGenerationSpec spec =
      gd::harness::ReadDemoGenerationSpec(dir.path() / "providers.yaml");
  const gd::harness::VerifiedResult result = gd::harness::GenerateDemo(
      spec, {"mini-mug", "drink", "handle", "Pick up the mug to drink from it.", {}},
      dir.path() / "cache");
  ASSERT_TRUE(result.accepted()) << result.reason;
  EXPECT_TRUE(gd::assets::CheckDemoBundle(result.out()).ok());
  const gd::assets::DemoBundle bundle = gd::assets::ReadDemoBundle(result.out());
  EXPECT_EQ(bundle.frame_count, kFrames);
  EXPECT_EQ(bundle.grasp_frame, 1);
  EXPECT_EQ(bundle.generator, "test-video-model");
  EXPECT_EQ(bundle.part, "handle");
  EXPECT_TRUE(bundle.has_rgb);
  EXPECT_TRUE(bundle.has_depth);
  EXPECT_EQ(bundle.depth_units, "metres");
  // HaMeR's crop camera on the whole 64×48 image, s = 1: f' = 5000/256 · 64,
  // box 64 px, so the hand sits t_z = 2 f' / 64 = 39.0625 m out (a toy scale).
  EXPECT_DOUBLE_EQ(bundle.camera.fx, 1250);
  for (int k = 0; k < 21; ++k) {
    EXPECT_NEAR(
        (bundle.frames[2].keypoints_C[k] - keypoints[k] - Eigen::Vector3d(0, 0, 39.0625)).norm(), 0,
        1e-9);
  }
}

TEST(DemoGenerationTest, AFailingHandEstimatorFailsTheTryWithItsReason) {
  gd::testing::ScratchDir dir("demo_generation_fail");
  std::vector<Eigen::Vector3d> keypoints;
  const fs::path prepared = PrepareModelOutputs(dir.path() / "prepared", keypoints);
  const fs::path fail = fs::path(GD_SOURCE_DIR) / "tests/harness/providers/fail.sh";
  gd::testing::WriteFile(dir.path() / "providers.yaml",
                         Providers(prepared, fmt::format(R"([/bin/sh, "{}"])", fail.string())));
  const gd::harness::VerifiedResult result =
      gd::harness::GenerateDemo(gd::harness::ReadDemoGenerationSpec(dir.path() / "providers.yaml"),
                                {"mini-mug", "drink", "handle", "", {}}, dir.path() / "cache");
  EXPECT_FALSE(result.accepted());
  EXPECT_EQ(result.outcome, gd::harness::VerificationOutcome::kGeneratorFailed);
  EXPECT_NE(result.reason.find("exited with code 3"), std::string::npos) << result.reason;

  // A generator's record without the grasp frame, or with a number as its
  // name, fails the try naming the file and key.
  const fs::path copy = fs::path(GD_SOURCE_DIR) / "tests/harness/providers/copy.sh";
  const std::pair<std::string, std::string> records[] = {
      {R"({"generator": "test-video-model"})",
       "generation.json: key 'grasp_frame': expected an integer"},
      {R"({"generator": 7, "grasp_frame": 1})",
       "generation.json: key 'generator': expected a string, found 7"},
  };
  int n = 0;
  for (const auto& [record, expected] : records) {
    gd::testing::WriteFile(prepared / "video/generation.json", record);
    gd::testing::WriteFile(
        dir.path() / "record.yaml",
        Providers(prepared, fmt::format(R"([/bin/sh, "{}", "{}/hamer", "{{out}}"])", copy.string(),
                                        prepared.string())));
    const gd::harness::VerifiedResult bad_record = gd::harness::GenerateDemo(
        gd::harness::ReadDemoGenerationSpec(dir.path() / "record.yaml"),
        {"mini-mug", "drink", "handle", "", {}}, dir.path() / fmt::format("cache-{}", n++));
    EXPECT_FALSE(bad_record.accepted());
    EXPECT_EQ(bad_record.outcome, gd::harness::VerificationOutcome::kGeneratorFailed);
    EXPECT_NE(bad_record.reason.find(expected), std::string::npos) << bad_record.reason;
  }

  gd::testing::WriteFile(dir.path() / "bad.yaml",
                         "generator: {command: [x]}\ndepth: {command: [y]}\n");
  EXPECT_NE(gd::testing::InputErrorOf([&] {
              gd::harness::ReadDemoGenerationSpec(dir.path() / "bad.yaml");
            }).find("key 'depth': needs 'hands'"),
            std::string::npos);
}

}  // namespace

namespace {

// The same model outputs through the command line: `gdbench demo import`
// builds a bundle that `gdbench demo check` passes, with the keypoints in
// the camera frame; a missing HaMeR folder is bad input (exit 2).
TEST(DemoImportCliTest, BuildsACheckedBundleFromTheModelsFiles) {
  gd::testing::ScratchDir dir("demo_import_cli");
  std::vector<Eigen::Vector3d> keypoints;
  const fs::path prepared = PrepareModelOutputs(dir.path() / "prepared", keypoints);
  const fs::path out = dir.path() / "bundle";
  const std::string import = fmt::format(
      "'{}' demo import --hamer '{}' --depth '{}' --depth-units metres --frames '{}' --task drink "
      "--object mini-mug --part handle --generator test-video-model --grasp-frame 1 --out '{}' "
      "2> '{}'",
      GD_GDBENCH, (prepared / "hamer").string(), (prepared / "depth/depths.npz").string(),
      (prepared / "video/frames").string(), out.string(), (dir.path() / "stderr.txt").string());
  ASSERT_EQ(std::system(import.c_str()), 0) << gd::testing::ReadFile(dir.path() / "stderr.txt");
  EXPECT_EQ(std::system(
                fmt::format("'{}' demo check '{}' > /dev/null", GD_GDBENCH, out.string()).c_str()),
            0);
  const gd::assets::DemoBundle bundle = gd::assets::ReadDemoBundle(out);
  EXPECT_EQ(bundle.frame_count, kFrames);
  EXPECT_EQ(bundle.generator, "test-video-model");
  EXPECT_TRUE(bundle.has_rgb && bundle.has_depth);
  for (int k = 0; k < 21; ++k) {
    EXPECT_NEAR(
        (bundle.frames[0].keypoints_C[k] - keypoints[k] - Eigen::Vector3d(0, 0, 39.0625)).norm(), 0,
        1e-9);
  }
  const int missing = std::system(
      fmt::format("'{}' demo import --hamer '{}' --task t --object o --part p --generator g "
                  "--grasp-frame 0 --out '{}' 2> /dev/null",
                  GD_GDBENCH, (dir.path() / "nowhere").string(), (dir.path() / "b2").string())
          .c_str());
  EXPECT_EQ(WEXITSTATUS(missing), 2);
}

}  // namespace

// Synthetic demonstrations: bundles of the synthetic hand's grasps on the mini
// suite, their corruption profiles, and the verification loop over them.

#include "benchmarks/synthetic/synthetic_demo.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "assets/demo_bundle.h"
#include "benchmarks/synthetic/synthetic_hand.h"
#include "harness/provider.h"
#include "metrics/object_distance.h"
#include "render/raycast.h"
#include "retarget/human_hand.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
namespace syn = gd::benchmarks::synthetic;

const gd::benchmarks::MiniObject& Object(const std::string& code) {
  static const std::vector<gd::benchmarks::MiniObject> objects = gd::benchmarks::BuildMiniObjects();
  for (const auto& o : objects)
    if (o.code == code) return o;
  throw std::runtime_error("no mini object " + code);
}

const gd::benchmarks::MiniTask& Task(const gd::benchmarks::MiniObject& object,
                                     const std::string& name) {
  for (const auto& t : object.tasks)
    if (t.task == name) return t;
  throw std::runtime_error("no task " + name);
}

gd::metrics::ObjectDistance PartDistance(const gd::benchmarks::MiniObject& object,
                                         const std::string& part) {
  std::vector<gd::assets::TriangleMesh> pieces;
  for (size_t i = 0; i < object.pieces.size(); ++i)
    if (object.piece_labels[i] == part) pieces.push_back(object.pieces[i]);
  return gd::metrics::ObjectDistance(pieces);
}

// From the bundle alone (keypoints in the camera, the object's pose) and the
// synthetic hand's finger radii: the distance from each of the thumb, index
// and middle distal segments' skin to `part`, at the grasp frame.
std::vector<double> FingertipDistances(const gd::assets::DemoBundle& bundle,
                                       const gd::benchmarks::MiniObject& object,
                                       const std::string& part) {
  const gd::assets::DemoFrame& frame = bundle.frames.at(bundle.grasp_frame);
  const Eigen::Isometry3d X_OC = frame.X_CO->inverse();
  const syn::HandShape rest =
      syn::SyntheticHand().Pose(Eigen::Isometry3d::Identity(), syn::HandJoints::Zero());
  const gd::metrics::ObjectDistance distance = PartDistance(object, part);
  std::vector<double> out;
  for (syn::Digit digit : {syn::Digit::kThumb, syn::Digit::kIndex, syn::Digit::kMiddle}) {
    const int tip = syn::TipKeypoint(digit);
    syn::Capsule capsule = rest.capsules[tip - 1];
    const Eigen::Vector3d p_tip = X_OC * frame.keypoints_C[tip];
    capsule.p_start = X_OC * frame.keypoints_C[syn::ParentKeypoint(tip)];
    capsule.p_end = p_tip - capsule.radius * (p_tip - capsule.p_start).normalized();
    out.push_back(syn::CapsuleSignedDistance(capsule, distance));
  }
  return out;
}

// Small, short demos for the tests that render: width × ¾ width pixels.
syn::SyntheticDemoOptions SmallDemo(int frames, int grasp_frame, int width) {
  syn::SyntheticDemoOptions options;
  options.num_frames = frames;
  options.grasp_frame = grasp_frame;
  options.width = width;
  options.height = width * 3 / 4;
  options.focal = width;
  return options;
}

// The issue's bar: at the grasp frame the fingertips touch the task part
// (under 5 mm) in at least 90 % of the mini suite's (object, task) pairs.
TEST(SyntheticDemoTest, FingertipsTouchTheTaskPartInNineTenthsOfTheMiniSuite) {
  syn::SyntheticDemoOptions options;
  options.render = false;
  int pairs = 0, touching = 0;
  for (const auto& object : gd::benchmarks::BuildMiniObjects()) {
    for (const auto& task : object.tasks) {
      const syn::SyntheticDemo demo = syn::MakeSyntheticDemo(object, task, options);
      EXPECT_EQ(demo.bundle.generator, "synthetic");
      EXPECT_EQ(demo.bundle.part, task.part);
      const std::vector<double> d = FingertipDistances(demo.bundle, object, task.part);
      const bool touches = *std::max_element(d.begin(), d.end()) < 0.005;
      std::cout << fmt::format("{} / {} ({}): thumb, index, middle {:.1f} {:.1f} {:.1f} mm\n",
                               object.code, task.task, task.part, 1e3 * d[0], 1e3 * d[1],
                               1e3 * d[2]);
      ++pairs;
      touching += touches;
    }
  }
  EXPECT_EQ(pairs, 11);
  EXPECT_GE(touching, 10);  // ⌈0.9 × 11⌉
}

TEST(SyntheticDemoTest, RenderedBundlesPassTheCheckAndShowTheScene) {
  gd::testing::ScratchDir dir("synthetic_demo");
  const auto& mug = Object("mini-mug");
  const syn::SyntheticDemoOptions options = SmallDemo(6, 4, 80);
  const syn::SyntheticDemo demo = syn::MakeSyntheticDemo(mug, Task(mug, "drink"), options);
  syn::WriteSyntheticDemo(dir.path() / "b", demo);
  const gd::assets::DemoCheckResult check = gd::assets::CheckDemoBundle(dir.path() / "b");
  EXPECT_TRUE(check.ok()) << (check.problems.empty() ? "" : check.problems[0]);
  ASSERT_EQ(demo.images.size(), 6u);
  // The camera looks at the mug: its centre pixel sees it at about the camera
  // distance, and the hand is in view at the grasp.
  const auto& image = demo.images[4];
  const size_t centre = static_cast<size_t>(30) * 80 + 40;
  EXPECT_GE(image.label[centre], 1);
  EXPECT_NEAR(image.depth[centre], options.camera_distance, 0.06);
  EXPECT_GT(std::count(image.label.begin(), image.label.end(), 100), 20);
  const gd::assets::DemoBundle read = gd::assets::ReadDemoBundle(dir.path() / "b");
  EXPECT_TRUE(read.frames[4].keypoints_C[8].isApprox(demo.bundle.frames[4].keypoints_C[8], 0));
}

TEST(SyntheticDemoTest, CorruptionProfilesDoWhatTheySay) {
  const auto& mug = Object("mini-mug");
  const auto& task = Task(mug, "drink");
  const syn::SyntheticDemoOptions options = SmallDemo(8, 5, 40);
  const syn::SyntheticDemo clean = syn::MakeSyntheticDemo(mug, task, options);
  auto with = [&](const std::string& name, double strength, uint64_t seed = 0) {
    syn::SyntheticDemoOptions o = options;
    o.corruption = {name, strength};
    o.seed = seed;
    return syn::MakeSyntheticDemo(mug, task, o);
  };

  // scale-drift: the hand is scaled about the camera, so it projects to the
  // same pixels, by 1.15 at the first frame and 1.3 at the last.
  const syn::SyntheticDemo drift = with("scale-drift", 0.3);
  EXPECT_DOUBLE_EQ(drift.truth.hand_scale.front(), 1.15);
  EXPECT_DOUBLE_EQ(drift.truth.hand_scale.back(), 1.3);
  for (int t = 0; t < 8; ++t) {
    for (int k = 0; k < 21; ++k) {
      const Eigen::Vector3d a = clean.bundle.frames[t].keypoints_C[k];
      const Eigen::Vector3d b = drift.bundle.frames[t].keypoints_C[k];
      EXPECT_NEAR(b.z(), drift.truth.hand_scale[t] * a.z(), 1e-12);
      EXPECT_NEAR(b.x() / b.z(), a.x() / a.z(), 1e-12);
      EXPECT_NEAR(b.y() / b.z(), a.y() / a.z(), 1e-12);
    }
  }
  // noisy: jitter of about 5 mm · strength, the wrist keypoint still at X_CW.
  const syn::SyntheticDemo noisy = with("noisy", 1.0);
  double sum_sq = 0;
  int n = 0;
  for (int t = 0; t < 8; ++t) {
    EXPECT_LT(
        (noisy.bundle.frames[t].keypoints_C[0] - noisy.bundle.frames[t].X_CW.translation()).norm(),
        1e-12);
    for (int k = 0; k < 21; ++k, ++n)
      sum_sq += (noisy.bundle.frames[t].keypoints_C[k] - clean.bundle.frames[t].keypoints_C[k])
                    .squaredNorm();
  }
  const double rms_per_axis = std::sqrt(sum_sq / (3 * n));
  EXPECT_GT(rms_per_axis, 0.004);
  EXPECT_LT(rms_per_axis, 0.006);
  // depth-affine: every depth pixel is a · d + b.
  const syn::SyntheticDemo affine = with("depth-affine", 1.0);
  EXPECT_NE(affine.truth.depth_scale, 1.0);
  for (size_t i = 0; i < clean.images[3].depth.size(); ++i) {
    const double d = clean.images[3].depth[i];
    EXPECT_NEAR(affine.images[3].depth[i],
                d > 0 ? affine.truth.depth_scale * d + affine.truth.depth_shift : 0.0, 1e-6);
  }
  // single-frame: the grasp frame alone.
  const syn::SyntheticDemo single = with("single-frame", 1.0);
  ASSERT_EQ(single.bundle.frame_count, 1);
  EXPECT_EQ(single.bundle.grasp_frame, 0);
  EXPECT_TRUE(single.bundle.frames[0].X_CW.isApprox(clean.bundle.frames[5].X_CW, 0));
  // hallucinating at strength 1: the hand holds the body, the bundle says handle.
  const syn::SyntheticDemo wrong = with("hallucinating", 1.0);
  EXPECT_TRUE(wrong.truth.hallucinated);
  EXPECT_EQ(wrong.truth.grasped_part, "body");
  EXPECT_EQ(wrong.bundle.part, "handle");
  const std::vector<double> on_handle = FingertipDistances(wrong.bundle, mug, "handle");
  const std::vector<double> on_body = FingertipDistances(wrong.bundle, mug, "body");
  EXPECT_LT(*std::max_element(on_body.begin(), on_body.end()), 0.005);
  EXPECT_GT(*std::min_element(on_handle.begin(), on_handle.end()), 0.005);

  // video-depth: an affine per video and a different one per frame.
  const syn::SyntheticDemo video = with("video-depth", 1.0);
  std::vector<double> ratios;
  for (int t : {1, 6}) {
    for (size_t i = 0; i < clean.images[t].depth.size(); ++i) {
      if (clean.images[t].depth[i] > 0 && clean.images[t].label[i] >= 1) {
        ratios.push_back(video.images[t].depth[i] / clean.images[t].depth[i]);
        break;
      }
    }
  }
  ASSERT_EQ(ratios.size(), 2u);
  EXPECT_GT(std::abs(ratios[0] - ratios[1]), 1e-4);  // flicker
  // hand-estimator: right in the image (within a few px), wrong in depth.
  const syn::SyntheticDemo estimator = with("hand-estimator", 1.0);
  double worst_px = 0, worst_depth = 0;
  for (int t = 0; t < 8; ++t) {
    for (int k = 0; k < 21; ++k) {
      const Eigen::Vector3d a = clean.bundle.frames[t].keypoints_C[k];
      const Eigen::Vector3d b = estimator.bundle.frames[t].keypoints_C[k];
      worst_px =
          std::max(worst_px, options.focal * (b.head<2>() / b.z() - a.head<2>() / a.z()).norm());
      worst_depth = std::max(worst_depth, std::abs(b.z() - a.z()));
    }
  }
  EXPECT_LT(worst_px, 12.0);  // 2 px σ per axis, 336 draws
  EXPECT_GT(worst_depth, 0.005);
  // segmentation: the masks move at their edges and get holes; depth stays.
  const syn::SyntheticDemo segmented = with("segmentation", 1.0);
  int changed = 0;
  for (size_t i = 0; i < clean.images[5].label.size(); ++i)
    changed += (clean.images[5].label[i] >= 1) != (segmented.images[5].label[i] >= 1);
  EXPECT_GT(changed, 0);
  EXPECT_EQ(segmented.images[5].depth, clean.images[5].depth);

  EXPECT_THROW(with("blurry", 1.0), gd::InputError);
}

// The rendered hand is the demonstrator's own surface: wider than the
// capsules across the fingers, thinner through them, so the optimiser's
// capsule skin cannot fit it exactly.
TEST(SyntheticDemoTest, TheRenderedHandIsNotTheOptimisersCapsules) {
  const auto& mug = Object("mini-mug");
  const syn::SyntheticDemo demo =
      syn::MakeSyntheticDemo(mug, Task(mug, "drink"), SmallDemo(8, 5, 160));
  const gd::assets::DemoFrame& frame = demo.bundle.frames[5];
  std::vector<gd::render::RaycastSurface> capsules;
  const gd::retarget::KeypointSkin skin = gd::retarget::MakeKeypointSkin(frame.keypoints_C);
  capsules.push_back({gd::retarget::SkinMesh(skin), {1, 1, 1}, 1});
  const gd::render::RaycastImage fitted =
      gd::render::RaycastScene(std::move(capsules))
          .Render(demo.bundle.camera, Eigen::Isometry3d::Identity());
  int differ = 0, both = 0;
  double sum = 0;
  for (size_t i = 0; i < fitted.depth.size(); ++i) {
    const bool rendered = demo.images[5].label[i] == syn::kSyntheticHandLabel;
    const bool skin_pixel = fitted.label[i] == 1;
    differ += rendered != skin_pixel;
    if (rendered && skin_pixel) {
      ++both;
      sum += std::abs(demo.images[5].depth[i] - fitted.depth[i]);
    }
  }
  ASSERT_GT(both, 100);
  EXPECT_GT(differ, both / 20);   // the silhouettes differ
  EXPECT_GT(sum / both, 0.5e-3);  // and so does the depth where both are
}

// The paper's closed loop with a provider command shipped with the tests (a
// script calling `gdbench demo synth`), a hallucinating generator and a
// geometric verifier standing in for the VLM: regenerate until the hand holds
// the task part, at most N tries.
TEST(SyntheticDemoTest, VerificationRegeneratesHallucinatedDemosAndStopsAfterNTries) {
  gd::testing::ScratchDir dir("synthetic_verify");
  const auto& mug = Object("mini-mug");
  gd::harness::ProviderSpec generator;
  generator.name = "synth";
  generator.command = {"/bin/sh",
                       (fs::path(GD_SOURCE_DIR) / "tests/harness/providers/synth.sh").string(),
                       GD_GDBENCH, "{request}", "{out}"};
  generator.timeout_s = 60;
  generator.retries = 0;
  gd::harness::ProviderRunOptions run;
  run.cache_dir = dir.path() / "cache";
  run.validate = [](const fs::path& out) {
    const gd::assets::DemoCheckResult check = gd::assets::CheckDemoBundle(out);
    return check.ok() ? std::string() : check.problems.front();
  };
  // The draws are fixed: at strength 0.6, seeds 5 and 6 hallucinate and 7 does not.
  constexpr int kFirstSeed = 5;
  int generated = 0;
  auto generate = [&](int attempt) {
    ++generated;
    return gd::harness::RunProvider(generator,
                                    {{"object", "mini-mug"},
                                     {"task", "drink"},
                                     {"profile", "hallucinating"},
                                     {"strength", 0.6},
                                     {"seed", kFirstSeed + attempt}},
                                    run);
  };
  auto verify = [&](const gd::harness::ProviderResult& result) {
    const gd::assets::DemoBundle bundle = gd::assets::ReadDemoBundle(result.out);
    const std::vector<double> d = FingertipDistances(bundle, mug, bundle.part);
    const bool on_part = *std::max_element(d.begin(), d.end()) < 0.005;
    return gd::harness::Verdict{
        on_part, on_part ? "the hand holds the task part" : "the fingertips are off the task part"};
  };
  auto hallucinated = [&](int attempt) {
    const fs::path truth = dir.path() / "cache";
    for (const auto& entry : fs::directory_iterator(truth)) {
      std::ifstream request(entry.path() / "request.json");
      if (nlohmann::json::parse(request)["seed"] != kFirstSeed + attempt) continue;
      std::ifstream in(entry.path() / "out/synthetic_truth.json");
      return nlohmann::json::parse(in)["hallucinated"].get<bool>();
    }
    throw std::runtime_error("no try " + std::to_string(attempt));
  };

  const gd::harness::VerifiedResult result = gd::harness::GenerateVerified(generate, verify, 6);
  ASSERT_TRUE(result.accepted()) << result.reason;
  ASSERT_EQ(result.tries.size(), 3u) << result.reason;
  EXPECT_EQ(generated, 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(hallucinated(i), i < 2) << "try " << i;
  EXPECT_FALSE(result.tries[0].verdict.accepted);
  EXPECT_FALSE(result.tries[1].verdict.accepted);

  // At most two tries: both hallucinated demos are rejected (from the cache
  // now), with their reasons, and the loop stops.
  generated = 0;
  const gd::harness::VerifiedResult twice = gd::harness::GenerateVerified(generate, verify, 2);
  EXPECT_FALSE(twice.accepted());
  ASSERT_EQ(twice.tries.size(), 2u);
  EXPECT_TRUE(twice.tries[0].generation.cached);
  EXPECT_TRUE(twice.tries[1].generation.cached);
  EXPECT_NE(twice.reason.find("off the task part"), std::string::npos) << twice.reason;
}

// `gdbench demo generate` end to end: providers from YAML (the synth.sh
// generator on the hallucinating profile, a verifier script), the loop, the
// accepted bundle copied out; a second run is served from the cache.
TEST(SyntheticDemoTest, DemoGenerateRunsTheConfiguredProviders) {
  gd::testing::ScratchDir dir("demo_generate");
  const fs::path providers = fs::path(GD_SOURCE_DIR) / "tests/harness/providers";
  gd::testing::WriteFile(dir.path() / "providers.yaml",
                         fmt::format(R"(generator:
  command: [/bin/sh, "{0}/synth.sh", "{1}", "{{request}}", "{{out}}"]
  env: {{PROFILE: hallucinating, STRENGTH: "0.6", FIRST_SEED: "5"}}
  retries: 0
verifier:
  command: [/bin/sh, "{0}/verify_truth.sh", "{{request}}", "{{out}}"]
max_tries: 4
)",
                                     providers.string(), GD_GDBENCH));
  const std::string command = fmt::format(
      "'{}' demo generate '{}' --object mini-mug --task drink --cache '{}' --out '{}' "
      "2> '{}'",
      GD_GDBENCH, (dir.path() / "providers.yaml").string(), (dir.path() / "cache").string(),
      (dir.path() / "demo").string(), (dir.path() / "stderr.txt").string());
  ASSERT_EQ(std::system(command.c_str()), 0) << gd::testing::ReadFile(dir.path() / "stderr.txt");
  const std::string log = gd::testing::ReadFile(dir.path() / "stderr.txt");
  // Seeds 5 and 6 hallucinate (the test above), so the third try is accepted.
  EXPECT_NE(log.find("try 1: ok: the hand holds another part"), std::string::npos) << log;
  EXPECT_NE(log.find("try 2: ok: the hand holds the task part"), std::string::npos) << log;
  EXPECT_TRUE(gd::assets::CheckDemoBundle(dir.path() / "demo").ok());
  EXPECT_EQ(gd::assets::ReadDemoBundle(dir.path() / "demo").part, "handle");
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_NE(gd::testing::ReadFile(dir.path() / "stderr.txt").find("try 2: ok (cached)"),
            std::string::npos);
}

}  // namespace

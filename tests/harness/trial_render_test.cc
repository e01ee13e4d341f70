#include "harness/trial_render.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>
#include <tuple>

#include "assets/error.h"
#include "benchmarks/mini/mini_taskgrasp.h"
#include "harness/runner.h"
#include "harness/suite.h"
#include "render/figures.h"
#include "results/run_store.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::harness::ParseSuite;

const char* kMiniSuite = R"(suite: render-test
benchmarks: [{name: mini, split: mini, objects: [mini-mug]}]
hands: [robotiq-2f85]
methods: [heuristic-palm-facing]
protocol: {name: dexgraspnet, test_time: 0.2, settle_time: 0.1}
)";

TEST(TrialRenderTest, SuiteReadsTheRenderBlockAndHashesItOnlyWhenOn) {
  const gd::harness::Suite plain = ParseSuite(kMiniSuite, "s.yaml", ".");
  EXPECT_FALSE(plain.render.enabled);
  const gd::harness::Suite off =
      ParseSuite(kMiniSuite, "s.yaml", ".", {"render.enabled=false", "render.width=32"});
  EXPECT_EQ(gd::harness::ConfigHash(off), gd::harness::ConfigHash(plain));
  const gd::harness::Suite on = ParseSuite(kMiniSuite, "s.yaml", ".",
                                           {"render.enabled=true", "render.width=320",
                                            "render.height=240", "render.cameras=[top, iso]"});
  EXPECT_TRUE(on.render.enabled);
  EXPECT_EQ(on.render.width, 320);
  EXPECT_EQ(on.render.cameras, (std::vector<std::string>{"top", "iso"}));
  EXPECT_NE(gd::harness::ResolvedYaml(on).find("render:"), std::string::npos);
  EXPECT_NE(gd::harness::ConfigHash(on), gd::harness::ConfigHash(plain));

  try {
    ParseSuite(kMiniSuite, "s.yaml", ".", {"render.cameras=[front, below]"});
    FAIL() << "an unknown camera was accepted";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'below'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("render.cameras"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseSuite(kMiniSuite, "s.yaml", ".", {"render.colour=1"}), gd::InputError);
  EXPECT_THROW(ParseSuite(kMiniSuite, "s.yaml", ".", {"render.width=0"}), gd::InputError);
}

// A run with rendering on writes renders/<trial_id>/<camera>.png per trial
// (and the video), and lists them in the trial's details.
// The suite with Allegro beside the 2F-85, for figures across hands.
std::string TwoHands() {
  std::string yaml = kMiniSuite;
  const std::string one = "hands: [robotiq-2f85]";
  return yaml.replace(yaml.find(one), one.size(), "hands: [robotiq-2f85, allegro]");
}

TEST(TrialRenderTest, RunWritesEachTrialsViews) {
  const gd::testing::ScratchDir dir("trial_render_test");
  const gd::harness::Suite suite = ParseSuite(
      TwoHands(), "s.yaml", ".",
      {"render.enabled=true", "render.width=80", "render.height=60", "render.labels=true",
       "render.depth=true", "render.video=true", "render.video_fps=10"});
  gd::harness::RunOptions options;
  options.out = dir.path() / "out";
  options.progress = false;
  options.threads = 2;  // the two trials render at the same time
  const gd::harness::RunReport report = gd::harness::RunSuite(suite, options);
  ASSERT_GT(report.ran, 0);
  for (const gd::results::TrialRecord& record :
       gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll()) {
    const nlohmann::json details = nlohmann::json::parse(record.details_json);
    ASSERT_TRUE(details.contains("render")) << record.details_json;
    EXPECT_FALSE(details["render"].contains("warning")) << details["render"].dump();
    int views_with_object = 0;
    for (const char* camera : {"front", "left", "top"}) {
      const fs::path png =
          options.out / "renders" / record.trial_id / (std::string(camera) + ".png");
      const cv::Mat image = cv::imread(png.string());
      ASSERT_FALSE(image.empty()) << png;
      EXPECT_EQ(image.cols, 80);
      EXPECT_EQ(image.rows, 60);
      const cv::Mat labels = cv::imread(
          (options.out / "renders" / record.trial_id / (std::string(camera) + "_label.png"))
              .string(),
          cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(labels.empty());
      // The hand (2) and the object (3 or its part, 4) are both in view.
      int hand = 0, object = 0;
      for (int v = 0; v < labels.rows; ++v) {
        for (int u = 0; u < labels.cols; ++u) {
          hand += labels.at<uint8_t>(v, u) == 2;
          object += labels.at<uint8_t>(v, u) >= 3;
        }
      }
      EXPECT_GT(hand, 20) << camera;
      views_with_object += object > 20;  // the palm may hide the mug from one side
    }
    EXPECT_GE(views_with_object, 2);
    EXPECT_TRUE(
        fs::is_regular_file(options.out / "renders" / record.trial_id / "video/animation.png"));
    EXPECT_GT(details["render"]["video_frames"].get<int>(), 3);
  }

  // The same task across hands, side by side: one figure per task, as wide
  // as its hands' views together.
  const std::vector<fs::path> figures = gd::harness::WriteAcrossHandsFigures(options.out, "front");
  ASSERT_FALSE(figures.empty());
  std::set<std::string> hands;
  for (const auto& record : gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll())
    hands.insert(record.hand);
  for (const fs::path& figure : figures) {
    const cv::Mat image = cv::imread(figure.string());
    ASSERT_FALSE(image.empty()) << figure;
    EXPECT_EQ(image.cols, 80 * static_cast<int>(hands.size())) << figure;
    EXPECT_GT(image.rows, 60);  // the caption band
  }
  EXPECT_THROW(gd::harness::WriteAcrossHandsFigures(options.out, "no-such-camera"), gd::InputError);
}

// Runs `suite` into `out` and returns its trials.
std::vector<gd::results::TrialRecord> RunRendered(const gd::harness::Suite& suite,
                                                  const fs::path& out) {
  gd::harness::RunOptions options;
  options.out = out;
  options.progress = false;
  EXPECT_GT(gd::harness::RunSuite(suite, options).ran, 0);
  return gd::results::RunStore::Open(out / "results.sqlite").LoadAll();
}

// Pixels of `image` (BGR) of the hue of `rgb` (in [0, 1]), shaded or not.
int PixelsOfHue(const cv::Mat& image, const Eigen::Vector3d& rgb) {
  int n = 0;
  for (int v = 0; v < image.rows; ++v)
    for (int u = 0; u < image.cols; ++u) {
      const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
      const Eigen::Vector3d x(c[2], c[1], c[0]);
      n += x.norm() > 60 && x.normalized().dot(rgb.normalized()) > 0.995;
    }
  return n;
}

// Pixels of `image` (BGR) of exactly `rgb` (in [0, 1], rounded to bytes).
int PixelsOfColour(const cv::Mat& image, const Eigen::Vector3d& rgb) {
  const cv::Vec3b want(static_cast<uint8_t>(std::lround(255 * rgb[2])),
                       static_cast<uint8_t>(std::lround(255 * rgb[1])),
                       static_cast<uint8_t>(std::lround(255 * rgb[0])));
  int n = 0;
  for (int v = 0; v < image.rows; ++v)
    for (int u = 0; u < image.cols; ++u) n += image.at<cv::Vec3b>(v, u) == want;
  return n;
}

// Views a rater can judge: a light background, the object's parts in their
// colours, and, for a grasp that held, red dots where the hand touches the
// object at the end; the label images stay the scene's alone.
TEST(TrialRenderTest, ViewsShowPartsContactsAndALightBackground) {
  const gd::testing::ScratchDir dir("trial_render_views");
  const gd::harness::Suite suite =
      ParseSuite(TwoHands(), "s.yaml", ".",
                 {"render.enabled=true", "render.width=160", "render.height=120",
                  "render.state=final", "render.labels=true", "render.cameras=[front, iso]"});
  const fs::path out = dir.path() / "out";
  int held = 0, handle_seen = 0;
  for (const gd::results::TrialRecord& record : RunRendered(suite, out)) {
    const nlohmann::json render = nlohmann::json::parse(record.details_json).at("render");
    EXPECT_FALSE(render.contains("warning")) << render.dump();
    int body = 0, handle = 0, red = 0;
    for (const char* camera : {"front", "iso"}) {
      const fs::path base = out / "renders" / record.trial_id / camera;
      const cv::Mat image = cv::imread(base.string() + ".png");
      ASSERT_FALSE(image.empty());
      // The front view's top corner is sky: the light background (0.96, 0.96,
      // 0.95); the iso view looks down on the ground there.
      if (std::string(camera) == "front") {
        EXPECT_EQ(image.at<cv::Vec3b>(0, 0), cv::Vec3b(242, 245, 245));
      }
      // The label image is of the scene alone: its support plane (which the
      // views replace by a finite slab) fills the iso view's corner.
      const cv::Mat labels = cv::imread(base.string() + "_label.png", cv::IMREAD_GRAYSCALE);
      EXPECT_EQ(labels.at<uint8_t>(0, 0), std::string(camera) == "iso" ? 1 : 0) << camera;
      // Parts in name order: body, handle.
      body += PixelsOfHue(image, gd::render::PartColour(0));
      handle += PixelsOfHue(image, gd::render::PartColour(1));
      for (int v = 0; v < image.rows; ++v)
        for (int u = 0; u < image.cols; ++u) {
          const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
          red += c[2] > 200 && c[1] < 40 && c[0] < 40;
        }
    }
    EXPECT_GT(body, 50) << record.trial_id;
    handle_seen += handle > 5;
    const int marked = render.at("contacts_marked").get<int>();
    EXPECT_EQ(red > 0, marked > 0) << record.trial_id << ": " << marked << " contacts";
    if (record.outcome == "held") {
      ++held;
      EXPECT_GT(marked, 0) << "a held object touches the hand";
    }
  }
  EXPECT_GT(held, 0);
  EXPECT_GT(handle_seen, 0);
}

// Rendering that cannot start is a warning in the details, not an error.
TEST(TrialRenderTest, AFailureIsAWarning) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::assets::SceneObject object;
  object.pieces = {gd::testing::BoxMesh({-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03})};
  gd::harness::TrialRenderInput input;
  input.scene = gd::assets::CompileScene(hand, object, {});
  gd::assets::DataPtr data(mj_makeData(input.scene->model.get()));
  input.final_state = data.get();
  input.trial_id = "t";
  const gd::testing::ScratchDir dir("trial_render_fail");
  input.out = dir.path();
  gd::harness::RenderSpec spec;
  spec.enabled = true;
  nlohmann::ordered_json details;
  // The platform override is read when a thread makes its context.
  setenv("GD_EGL_PLATFORM", "no-such-platform", 1);
  std::thread([&] { gd::harness::RenderTrialViews(spec, input, details); }).join();
  unsetenv("GD_EGL_PLATFORM");
  ASSERT_TRUE(details["render"].contains("warning"));
  EXPECT_NE(details["render"]["warning"].get<std::string>().find("no-such-platform"),
            std::string::npos);
  EXPECT_TRUE(details["render"]["files"].empty());
}

}  // namespace

namespace {

// TaskGrasp trials are rendered too, with the seed paper's figure beside the
// views: the grasp and its top-3 matched candidates, each hand in its tint.
TEST(TrialRenderTest, TaskGraspTrialsShowTheirTopMatches) {
  const gd::testing::ScratchDir dir("trial_render_taskgrasp");
  const gd::harness::Suite suite =
      ParseSuite(R"(suite: tg
benchmarks: [{name: mini-taskgrasp, split: t/0}]
hands: [robotiq-2f85]
methods: [heuristic-palm-facing]
protocol: jaw-lift-shake
)",
                 "s.yaml", ".", {"render.enabled=true", "render.width=80", "render.height=60"});
  const fs::path out = dir.path() / "out";
  for (const gd::results::TrialRecord& record : RunRendered(suite, out)) {
    const fs::path views = out / "renders" / record.trial_id;
    const cv::Mat grasp = cv::imread((views / "front.png").string());
    const cv::Mat matches = cv::imread((views / "front_matches.png").string());
    ASSERT_FALSE(grasp.empty()) << record.details_json;
    ASSERT_FALSE(matches.empty()) << record.details_json;
    // The first tint and at least one other both show.
    std::set<std::tuple<int, int, int>> colours;
    for (int v = 0; v < matches.rows; ++v)
      for (int u = 0; u < matches.cols; ++u) {
        const cv::Vec3b c = matches.at<cv::Vec3b>(v, u);
        colours.insert({c[0] / 64, c[1] / 64, c[2] / 64});
      }
    EXPECT_GE(colours.size(), 4u);  // background, object, two tints at least
    EXPECT_GT(cv::norm(grasp, matches, cv::NORM_L1), 0);
    // The paper's colours: the grasp blue, matches green, brown, red; the scan
    // as points in its parts' colours, unshaded, instead of the mesh.
    const std::vector<Eigen::Vector3d> tints = gd::render::TaskGraspFigureTints();
    EXPECT_GT(PixelsOfHue(matches, tints[0]), 5) << record.trial_id;
    // A match may lie under the grasp; not all three.
    EXPECT_GT(PixelsOfHue(matches, tints[1]) + PixelsOfHue(matches, tints[2]) +
                  PixelsOfHue(matches, tints[3]),
              5)
        << record.trial_id;
    EXPECT_GT(PixelsOfColour(matches, gd::render::PartColour(0)) +
                  PixelsOfColour(matches, gd::render::PartColour(1)),
              20);
  }
}

// A TaskGrasp object without a mesh (as TaskGrasp ships them) is drawn as its
// scan: the gripper and the points, in their parts' colours.
TEST(TrialRenderTest, ACloudOnlyObjectIsDrawnAsItsPoints) {
  const gd::testing::ScratchDir dir("trial_render_cloud");
  const std::string tree = (dir.path() / "taskgrasp").string();
  gd::benchmarks::WriteMiniTaskGrasp(tree);
  for (const auto& entry : fs::recursive_directory_iterator(tree))
    if (entry.path().filename().string().rfind("mesh", 0) == 0) fs::remove(entry.path());
  const gd::harness::Suite suite =
      ParseSuite(fmt::format(R"(suite: tg-cloud
benchmarks: [{{name: taskgrasp, root: '{}', split: t/0}}]
hands: [robotiq-2f85]
methods: [random-candidate]
)",
                             tree),
                 "s.yaml", ".", {"render.enabled=true", "render.width=160", "render.height=120"});
  const fs::path out = dir.path() / "out";
  for (const gd::results::TrialRecord& record : RunRendered(suite, out)) {
    const nlohmann::json render = nlohmann::json::parse(record.details_json).at("render");
    EXPECT_FALSE(render.contains("warning")) << render.dump();
    const cv::Mat front = cv::imread((out / "renders" / record.trial_id / "front.png").string());
    ASSERT_FALSE(front.empty());
    EXPECT_GT(PixelsOfColour(front, gd::render::PartColour(0)) +
                  PixelsOfColour(front, gd::render::PartColour(1)),
              50)
        << record.object;
  }
}

}  // namespace

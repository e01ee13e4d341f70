// The observation a trial's method sees, the demonstration registered to it,
// and what the pipeline may not see.

#include "harness/observation.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/provider.h"
#include "render/depth_noise.h"
#include "render/raycast.h"
#include "retarget/hand_kinematics.h"
#include "retarget/pipeline.h"
#include "retarget/registration.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::benchmarks::MiniObject;
using gd::benchmarks::synthetic::SyntheticDemo;

const MiniObject& Mug() {
  static const MiniObject mug = gd::benchmarks::BuildMiniObjects().front();
  return mug;
}

// The mug at W's origin, seen by the default observation camera.
gd::assets::Observation MugObservation(const gd::harness::ObservationOptions& options = {}) {
  return gd::harness::RenderObservation(options, Mug().pieces, std::nullopt, 7);
}

SyntheticDemo DemoFrom(const gd::assets::Observation& observation, const std::string& profile) {
  gd::benchmarks::synthetic::SyntheticDemoOptions options;
  options.seed = 3;
  options.width = observation.camera.width;
  options.height = observation.camera.height;
  options.focal = observation.camera.fx;
  options.X_OC = observation.X_WC;
  options.corruption = {profile, 1.0};
  return gd::benchmarks::synthetic::MakeSyntheticDemo(Mug(), Mug().tasks.front(), options);
}

gd::retarget::DepthImage Depth(const gd::render::RaycastImage& image) {
  return {image.width, image.height, image.depth};
}

gd::retarget::MaskImage ObjectMask(const gd::render::RaycastImage& image) {
  gd::retarget::MaskImage mask{image.width, image.height, {}};
  for (int label : image.label)
    mask.in.push_back(label > 0 && label < gd::benchmarks::synthetic::kSyntheticHandLabel);
  return mask;
}

// What the pipeline sees of the mug's first task: the demonstration's
// images (its labels as masks) and the observation.
gd::retarget::PipelineInput MugInput(const SyntheticDemo& demo,
                                     const gd::assets::Observation& seen) {
  gd::retarget::PipelineInput input;
  input.bundle = &demo.bundle;
  input.observation = &seen;
  for (const auto& image : demo.images) {
    input.depth.push_back(Depth(image));
    input.object_mask.push_back(ObjectMask(image));
    gd::retarget::MaskImage hand_mask{image.width, image.height, {}};
    for (int label : image.label)
      hand_mask.in.push_back(label == gd::benchmarks::synthetic::kSyntheticHandLabel);
    input.hand_mask.push_back(hand_mask);
  }
  input.task = Mug().tasks.front().task;
  input.part = Mug().tasks.front().part;
  input.object_category = Mug().category;
  return input;
}

TEST(ObservationTest, TheViewSeesTheObjectOnItsTableAndTheMaskIsTheObjects) {
  const double table = Mug().pieces.front().Bounds().min().z();
  const gd::assets::Observation seen = gd::harness::RenderObservation({}, Mug().pieces, table, 1);
  int object = 0, table_pixels = 0;
  for (size_t i = 0; i < seen.depth.size(); ++i) {
    if (seen.object_mask[i]) ++object;
    if (!seen.object_mask[i] && seen.depth[i] > 0) ++table_pixels;
  }
  EXPECT_GT(object, 1000);
  EXPECT_GT(table_pixels, 10000);
  // Every masked point back-projects onto the mug's box (W through X_WC).
  Eigen::AlignedBox3d box;
  for (const auto& piece : Mug().pieces) box.extend(piece.Bounds());
  box.extend(box.min() - Eigen::Vector3d::Constant(1e-3));
  box.extend(box.max() + Eigen::Vector3d::Constant(1e-3));
  for (const Eigen::Vector3d& p_C : seen.ObjectCloud_C(5))
    EXPECT_TRUE(box.contains(seen.X_WC * p_C)) << (seen.X_WC * p_C).transpose();
  EXPECT_EQ(seen.perception, "oracle");
}

TEST(ObservationTest, StructuredLightNoiseQuantisesPerturbsAndDropsEdges) {
  gd::harness::ObservationOptions options;
  const gd::assets::Observation clean = MugObservation(options);
  options.noise.model = "structured-light";
  const gd::assets::Observation noisy = MugObservation(options);
  int dropped = 0, changed = 0, valid = 0;
  double sum_sq = 0;
  for (size_t i = 0; i < clean.depth.size(); ++i) {
    if (clean.depth[i] <= 0 || !clean.object_mask[i]) continue;
    ++valid;
    if (noisy.depth[i] == 0) {
      ++dropped;
      continue;
    }
    const double e = noisy.depth[i] - clean.depth[i];
    changed += std::abs(e) > 1e-6;
    sum_sq += e * e;
  }
  ASSERT_GT(valid, 1000);
  EXPECT_GT(dropped, 0);
  EXPECT_LT(dropped, valid / 4);  // only at edges
  EXPECT_GT(changed, valid / 2);
  // σ = 0.2 % of ~0.6 m plus a ~1.7 mm step's rounding: a few millimetres.
  const double rms = std::sqrt(sum_sq / (valid - dropped));
  EXPECT_GT(rms, 0.5e-3);
  EXPECT_LT(rms, 4e-3);
  gd::render::DepthNoiseOptions bad;
  bad.model = "kinect";
  EXPECT_THROW(gd::render::ApplyDepthNoise(bad, clean.camera, clean.depth, 0), gd::InputError);
}

// A real capture folder stands in for the rendered view: what it holds is
// what the method sees, and a broken one is refused naming file and key.
TEST(ObservationTest, ACaptureFolderIsReadInPlaceOfTheRender) {
  gd::testing::ScratchDir dir("capture");
  const gd::assets::Observation seen = MugObservation();
  const fs::path folder = dir.path() / "mini-mug";
  gd::render::RaycastImage image;
  image.width = seen.camera.width;
  image.height = seen.camera.height;
  image.depth = seen.depth;
  image.rgb = seen.rgb;
  image.label.assign(seen.object_mask.begin(), seen.object_mask.end());
  gd::render::WriteDepthPng(folder / "depth.png", image);
  gd::render::WriteMaskPng(folder / "mask.png", image, {1});
  gd::render::WriteRgbPng(folder / "rgb.png", image);
  std::vector<double> X;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X.push_back(seen.X_WC.matrix()(r, c));
  nlohmann::json doc = {{"schema", 1},
                        {"width", seen.camera.width},
                        {"height", seen.camera.height},
                        {"fx", seen.camera.fx},
                        {"fy", seen.camera.fy},
                        {"cx", seen.camera.cx},
                        {"cy", seen.camera.cy},
                        {"X_WC", X},
                        {"perception", "sam2"}};
  gd::testing::WriteFile(folder / "observation.json", doc.dump());
  const gd::assets::Observation read = gd::assets::ReadObservationCapture(folder);
  EXPECT_TRUE(read.X_WC.isApprox(seen.X_WC, 1e-12));
  EXPECT_EQ(read.object_mask, seen.object_mask);
  EXPECT_EQ(read.rgb, seen.rgb);
  EXPECT_EQ(read.perception, "sam2");
  double worst = 0;
  for (size_t i = 0; i < seen.depth.size(); ++i)
    worst = std::max(worst, std::abs(double(read.depth[i]) - seen.depth[i]));
  EXPECT_LE(worst, 0.5e-3 + 1e-6);  // millimetre PNG rounding
  doc["X_WC"] = std::vector<double>(16, 1.0);
  gd::testing::WriteFile(folder / "observation.json", doc.dump());
  try {
    gd::assets::ReadObservationCapture(folder);
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("observation.json: key 'X_WC': expected a rigid"),
              std::string::npos)
        << e.what();
  }
}

// Every view goes into the capture folder and comes back: the primary at
// the top, the others under views/, each with its own camera pose.
TEST(ObservationTest, MoreViewsRoundTripThroughACaptureFolder) {
  gd::testing::ScratchDir dir("capture_views");
  const gd::harness::ObservationOptions options = gd::harness::ParseObservationOptions(
      YAML::Load("{distance: 0.5, more_views: [{azimuth_deg: 130, elevation_deg: 40}]}"), "s.yaml",
      "observation", dir.path());
  ASSERT_EQ(options.more_views.size(), 1u);
  EXPECT_EQ(options.more_views[0].distance, 0.5);  // the primary's, unless given
  try {
    gd::harness::ParseObservationOptions(YAML::Load("{more_views: [{azimuth: 130}]}"), "s.yaml",
                                         "observation", dir.path());
    FAIL() << "an unknown key was accepted";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("observation.more_views.0"), std::string::npos)
        << e.what();
  }
  const gd::assets::Observation seen = MugObservation(options);
  ASSERT_EQ(seen.Views().size(), 2u);
  EXPECT_FALSE(seen.other_views[0].X_WC.isApprox(seen.X_WC, 1e-3));
  gd::assets::WriteObservationCapture(dir.path() / "mug", seen);
  const gd::assets::Observation read = gd::assets::ReadObservationCapture(dir.path() / "mug");
  ASSERT_EQ(read.Views().size(), 2u);
  for (size_t v = 0; v < 2; ++v) {
    const gd::assets::Observation& a = *seen.Views()[v];
    const gd::assets::Observation& b = *read.Views()[v];
    EXPECT_TRUE(b.X_WC.isApprox(a.X_WC, 1e-12)) << "view " << v;
    EXPECT_EQ(b.object_mask, a.object_mask) << "view " << v;
    EXPECT_EQ(b.rgb, a.rgb) << "view " << v;
    double worst = 0;
    for (size_t i = 0; i < a.depth.size(); ++i)
      worst = std::max(worst, std::abs(double(b.depth[i]) - a.depth[i]));
    EXPECT_LE(worst, 0.5e-3 + 1e-6) << "view " << v;
  }
}

// Of the mug's surface that some camera on a ring around it sees, the
// observed pieces of the primary view cover only the near side; a second
// view from behind adds the far side.
TEST(ObservationTest, AViewFromBehindCoversWhatTheFirstCannotSee) {
  std::vector<Eigen::Vector3d> surface_W;
  for (int a = 0; a < 8; ++a) {
    gd::harness::ObservationOptions ring;
    ring.view = {0.6, 45.0 * a, 20};
    const gd::assets::Observation view = MugObservation(ring);
    for (const Eigen::Vector3d& p_C : view.ObjectCloud_C(3)) surface_W.push_back(view.X_WC * p_C);
  }
  ASSERT_GT(surface_W.size(), 2000u);
  auto covered = [&](const gd::harness::ObservationOptions& options) {
    const gd::retarget::ObservedPieces observed =
        gd::retarget::ObservePieces({}, MugObservation(options));
    const gd::retarget::ConvexObject object(observed.pieces_W, {});
    int near = 0;
    for (const Eigen::Vector3d& p : surface_W) {
      double d = 0;
      object.ClosestOnPart(p, "", &d);
      near += d < 3e-3;
    }
    return double(near) / surface_W.size();
  };
  gd::harness::ObservationOptions one, two;
  two.more_views = {{0.6, one.view.azimuth_deg + 180, 30}};
  const double single = covered(one), both = covered(two);
  std::cout << "surface within 3 mm of the observed pieces: " << 100 * single
            << " % from one view, " << 100 * both << " % from two\n";
  // Measured: 69.6 % and 98.4 %.
  EXPECT_LT(single, 0.8);
  EXPECT_GT(both, 0.95);
}

// `perception: provider`: the segmenter gets each view as a capture folder
// (with an empty mask) and its mask.png becomes the view's object mask; a
// mask of the wrong size is the provider's failure, naming the file.
TEST(ObservationTest, ASegmenterProviderDrawsEachViewsMask) {
  gd::testing::ScratchDir dir("segmenter");
  gd::harness::ObservationOptions options;
  options.more_views = {{0.6, 130, 30}};
  const gd::assets::Observation rendered = MugObservation(options);
  // The "segmenter's" answer, made beforehand: the oracle mask with its top
  // half cut off, so it differs from what the renderer's labels say.
  const int w = rendered.camera.width, h = rendered.camera.height;
  cv::Mat prepared(h, w, CV_8UC1, cv::Scalar(0));
  std::vector<uint8_t> expected(rendered.object_mask.size(), 0);
  for (int v = h / 2; v < h; ++v)
    for (int u = 0; u < w; ++u)
      if (rendered.MaskAt(u, v)) prepared.at<uint8_t>(v, u) = 200, expected[v * w + u] = 1;
  ASSERT_TRUE(cv::imwrite((dir.path() / "mask.png").string(), prepared));
  gd::harness::ProviderSpec segmenter;
  segmenter.name = "test-sam";
  segmenter.shell = true;
  segmenter.command = {fmt::format(
      "cp {{request}} '{0}/request.json' && cp '{0}/mask.png' {{out}}/", dir.path().string())};
  gd::assets::Observation seen = rendered;
  gd::harness::SegmentObservation(segmenter, "mug", dir.path() / "cache", seen);
  for (const gd::assets::Observation* view : seen.Views()) {
    EXPECT_EQ(view->object_mask, expected);
    EXPECT_EQ(view->perception, "provider:test-sam");
  }
  // The request of the last view: its image, with no mask to copy from.
  const nlohmann::json request =
      nlohmann::json::parse(gd::testing::ReadFile(dir.path() / "request.json"));
  EXPECT_EQ(request["object"], "mug");
  const gd::assets::Observation given =
      gd::assets::ReadObservationCapture(request["observation"].get<std::string>());
  EXPECT_TRUE(given.X_WC.isApprox(rendered.other_views[0].X_WC, 1e-12));
  EXPECT_TRUE(given.other_views.empty());
  EXPECT_EQ(std::count(given.object_mask.begin(), given.object_mask.end(), 1), 0);
  EXPECT_EQ(given.rgb, rendered.other_views[0].rgb);

  cv::Mat small(h / 2, w, CV_8UC1, cv::Scalar(255));
  ASSERT_TRUE(cv::imwrite((dir.path() / "mask.png").string(), small));
  segmenter.retries = 0;
  segmenter.cache = false;
  gd::assets::Observation again = rendered;
  try {
    gd::harness::SegmentObservation(segmenter, "mug", dir.path() / "cache", again);
    FAIL() << "a wrong-sized mask was accepted";
  } catch (const gd::harness::ProviderFailure& e) {
    EXPECT_NE(std::string(e.what()).find("mask.png: expected a 320×240 8-bit grey PNG"),
              std::string::npos)
        << e.what();
  }
}

// `part_source: provider`: the observed pieces whose pixels lie on the part
// segmenter's mask are the task part. With the true handle drawn as the
// mask, the labelled pieces are the handle's; the body's mask labels others.
// (The mask is the truth rendered: this checks the labelling, not a segmenter.)
TEST(ObservationTest, APartMaskLabelsTheObservedPiecesOnIt) {
  const gd::assets::Observation seen = MugObservation();
  // The true parts drawn into the view, independently of the observed pieces.
  std::vector<gd::render::RaycastSurface> surfaces;
  for (size_t i = 0; i < Mug().pieces.size(); ++i)
    surfaces.push_back(
        {Mug().pieces[i], {0.5, 0.5, 0.5}, Mug().piece_labels[i] == "handle" ? 1 : 2});
  const gd::render::RaycastImage parts =
      gd::render::RaycastScene(std::move(surfaces)).Render(seen.camera, seen.X_WC);
  auto mask_of = [&](int label) {
    std::vector<uint8_t> mask(parts.label.size());
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = parts.label[i] == label;
    return mask;
  };
  const gd::retarget::ConvexObject truth(Mug().pieces, Mug().piece_labels);
  auto labelled = [&](int label, int* on_handle) {
    const gd::retarget::ObservedPieces observed =
        gd::retarget::ObservePieces({}, seen, {mask_of(label)});
    int count = 0;
    *on_handle = 0;
    for (size_t i = 0; i < observed.pieces_W.size(); ++i) {
      if (!observed.on_part_mask[i]) continue;
      ++count;
      double d_handle = 0, d_body = 0;
      const Eigen::Vector3d centre = observed.pieces_W[i].vertices.rowwise().mean();
      truth.ClosestOnPart(centre, "handle", &d_handle);
      truth.ClosestOnPart(centre, "body", &d_body);
      *on_handle += d_handle < d_body;
    }
    return count;
  };
  int handle_on_handle = 0, body_on_handle = 0;
  const int handle = labelled(1, &handle_on_handle), body = labelled(2, &body_on_handle);
  std::cout << "handle mask: " << handle_on_handle << " of " << handle
            << " pieces on the handle; body mask: " << body_on_handle << " of " << body << "\n";
  ASSERT_GT(handle, 10);
  ASSERT_GT(body, 3 * handle);
  // Measured: 18 of 20 and 1 of 165; the strays are cells where the handle
  // meets the body.
  EXPECT_GE(handle_on_handle, 0.85 * handle);
  EXPECT_LT(body_on_handle, 0.05 * body);
  EXPECT_THROW(gd::retarget::ObservePieces({}, seen, {mask_of(1), mask_of(1)}), gd::InputError);
}

// Known answer: the generator moved the video's object 5 mm and 3° and
// scaled it by 3 % against the observation; registration takes it back.
TEST(RegistrationTest, RecoversAnInjectedGeneratorDrift) {
  const gd::assets::Observation seen = MugObservation();
  const SyntheticDemo demo = DemoFrom(seen, "generator-drift");
  const auto& truth = demo.truth;
  ASSERT_NEAR(std::abs(truth.drift_scale - 1), 0.03, 1e-12);
  const gd::retarget::MaskImage seen_mask{seen.camera.width, seen.camera.height, seen.object_mask};
  const gd::retarget::RegistrationResult fit = gd::retarget::RegisterToObservation(
      {}, seen.camera, Depth(demo.images[0]), ObjectMask(demo.images[0]),
      {seen.camera.width, seen.camera.height, seen.depth}, seen_mask);
  ASSERT_TRUE(fit.registered) << fit.reason;
  const gd::retarget::Similarity& S = fit.video_to_observation;
  EXPECT_NEAR(S.scale * truth.drift_scale, 1, 0.01);
  const double turn = Eigen::AngleAxisd(S.R * truth.X_drift.linear()).angle() * 180 / M_PI;
  EXPECT_LT(turn, 1.0);
  // Where the mug's points end up: each observed point, drifted into the
  // video and registered back, lands within 2 mm of where it was.
  double worst = 0;
  for (const Eigen::Vector3d& p_C : seen.ObjectCloud_C(4)) {
    const Eigen::Vector3d video = truth.drift_scale * (truth.X_drift * p_C);
    worst = std::max(worst, (S(video) - p_C).norm());
  }
  EXPECT_LT(worst, 2e-3);
  // The same-pixel start alone does not get there: the closest-point rounds do.
  EXPECT_GT(fit.rms_before, fit.rms_after);
}

// What the method may not see: the benchmark's part labels and mesh (its
// back side included) and the bundle's object poses. Changing them leaves
// the default plan as it was; the oracle variants, which read them, move.
TEST(PipelineInputTest, GroundTruthReachesOnlyTheOracleVariants) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  const gd::assets::Observation seen = MugObservation();
  const SyntheticDemo demo = DemoFrom(seen, "clean");
  gd::retarget::PipelineInput input = MugInput(demo, seen);
  const gd::retarget::PipelineOracle truth{Mug().pieces, Mug().piece_labels};

  // The changed world: labels swapped between parts, the back half of every
  // piece gone, object poses in the bundle moved by 10 cm.
  gd::retarget::PipelineOracle changed = truth;
  for (std::string& label : changed.piece_labels) label = label == input.part ? "body" : input.part;
  for (auto& piece : changed.pieces_W) piece.vertices.row(1).array() *= 0.5;
  gd::assets::DemoBundle moved_bundle = demo.bundle;
  for (auto& frame : moved_bundle.frames) frame.X_CO->translation() += Eigen::Vector3d(0.1, 0, 0);
  gd::retarget::PipelineInput changed_input = input;
  changed_input.bundle = &moved_bundle;

  auto plan = [&](const std::string& geometry, const std::string& part_source,
                  const gd::retarget::PipelineInput& in, const gd::retarget::PipelineOracle& o) {
    gd::retarget::PipelineOptions options;
    options.object_geometry = geometry;
    options.part_source = part_source;
    return gd::retarget::RunGraspDreamer(options, hand, in, &o).grasp;
  };
  auto same = [](const gd::retarget::PlanStep& a, const gd::retarget::PlanStep& b) {
    if (!a.X_WR.isApprox(b.X_WR, 1e-12) || a.q.size() != b.q.size()) return false;
    for (size_t i = 0; i < a.q.size(); ++i)
      if (std::abs(a.q[i] - b.q[i]) > 1e-12) return false;
    return true;
  };
  EXPECT_TRUE(same(plan("observation", "demo", input, truth),
                   plan("observation", "demo", changed_input, changed)));
  EXPECT_FALSE(same(plan("observation", "oracle", input, truth),
                    plan("observation", "oracle", changed_input, changed)));
  EXPECT_FALSE(
      same(plan("mesh", "demo", input, truth), plan("mesh", "demo", changed_input, changed)));
  // Without ground truth an oracle variant refuses rather than guess.
  gd::retarget::PipelineOptions oracle_options;
  oracle_options.object_geometry = "mesh";
  EXPECT_THROW(gd::retarget::RunGraspDreamer(oracle_options, hand, input, nullptr), gd::InputError);
}

// Contact refinement on the observed (single-view) pieces against the same
// on the full mesh, from the same demonstration, part labels from the oracle
// in both: where the refined fingertips land apart. Measured: 5.3 mm on
// average, 6.2 mm at most (Allegro, the mug's handle, the default view), not
// the 3 mm hoped for: each 4 × 4-pixel cell (7.5 mm at 0.6 m) puts its front
// face at its nearest depth, so sloped surfaces stand a few millimetres
// proud, and the fingers settle against that. 2 × 2 cells reach 3.9 mm on
// average but 8.6 mm at most, with four times the pieces. The bound below
// is what it reaches, with room; a wrong camera pose or a cloud in the wrong
// frame puts the tips centimetres apart.
TEST(PipelineInputTest, CloudBasedRefinementLandsNearTheMeshBasedOne) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  const gd::assets::Observation seen = MugObservation();
  const SyntheticDemo demo = DemoFrom(seen, "clean");
  gd::retarget::PipelineInput input = MugInput(demo, seen);
  const gd::retarget::PipelineOracle truth{Mug().pieces, Mug().piece_labels};
  auto tips = [&](const std::string& geometry) {
    gd::retarget::PipelineOptions options;
    options.object_geometry = geometry;
    options.part_source = "oracle";
    const gd::retarget::PlanStep grasp =
        gd::retarget::RunGraspDreamer(options, hand, input, &truth).grasp;
    gd::retarget::HandKinematics kinematics(hand);
    kinematics.SetJoints(grasp.q);
    std::vector<Eigen::Vector3d> out;
    for (size_t f = 0; f < hand.fingertips.size(); ++f)
      out.push_back(grasp.X_WR * kinematics.Position(kinematics.Fingertip(static_cast<int>(f))));
    return out;
  };
  const std::vector<Eigen::Vector3d> cloud = tips("observation"), mesh = tips("mesh");
  double worst = 0, mean = 0;
  for (size_t f = 0; f < cloud.size(); ++f) {
    const double d = (cloud[f] - mesh[f]).norm();
    worst = std::max(worst, d);
    mean += d / cloud.size();
  }
  RecordProperty("mean_tip_distance_mm", std::to_string(1e3 * mean));
  RecordProperty("worst_tip_distance_mm", std::to_string(1e3 * worst));
  std::cout << "cloud vs mesh refinement: fingertips " << 1e3 * mean << " mm apart on average, "
            << 1e3 * worst << " mm at most\n";
  EXPECT_LT(mean, 7e-3);
  EXPECT_LT(worst, 10e-3);
}

}  // namespace

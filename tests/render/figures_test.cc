#include "render/figures.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"
#include "assets/hand_model.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::render::RaycastImage;

RaycastImage Flat(int w, int h, float depth, uint8_t value, int label) {
  RaycastImage image;
  image.width = w;
  image.height = h;
  image.rgb.assign(3 * size_t(w) * h, value);
  image.depth.assign(size_t(w) * h, depth);
  image.label.assign(size_t(w) * h, label);
  return image;
}

TEST(FiguresTest, ComposeByDepthTakesTheNearestLayerPerPixel) {
  RaycastImage far = Flat(4, 2, 2.0f, 10, 1), near = Flat(4, 2, 1.0f, 200, 2),
               empty = Flat(4, 2, 0.0f, 99, -1);
  near.depth[0] = 0;  // nothing there: the far layer shows
  far.depth[7] = 0;
  const RaycastImage out = gd::render::ComposeByDepth({far, empty, near});
  EXPECT_EQ(out.rgb[0], 10);
  EXPECT_EQ(out.label[0], 1);
  EXPECT_EQ(out.rgb[3], 200);
  EXPECT_FLOAT_EQ(out.depth[3], 1.0f);
  EXPECT_EQ(out.label[7], 2);
  EXPECT_THROW(gd::render::ComposeByDepth({far, Flat(3, 2, 1, 1, 1)}), gd::InputError);
}

// Points hide behind nearer surfaces, cover farther ones, and the nearer of
// two points wins; markers go over everything. Camera at the origin looking
// along +z, f = 10 px, centre (5, 5) on a 10×10 image.
TEST(FiguresTest, PointsAreDepthTestedAndMarkersAreDrawnOnTop) {
  gd::render::RigCamera camera;
  camera.intrinsics = {10, 10, 10, 10, 5, 5};
  RaycastImage image = Flat(10, 10, 0.0f, 0, -1);
  for (int u = 0; u < 5; ++u)
    for (int v = 0; v < 10; ++v) image.depth[v * 10 + u] = 1.0f;  // a wall on the left half, 1 m
  Eigen::Matrix3Xd points(3, 4), rgb(3, 4);
  // Behind the wall; in front of it; far on the right; near on the right, same pixel.
  points << -0.25, -0.15, 0.1, 0.05, 0, 0, 0, 0, 2, 0.5, 2, 1;
  rgb << 1, 0, 0, 0,  //
      0, 1, 0, 0,     //
      0, 0, 1, 1;
  gd::render::DrawPoints(image, camera, points, rgb, 0);
  auto at = [&](int u, int v) {
    const size_t i = 3 * (size_t(v) * 10 + u);
    return std::array<int, 3>{image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]};
  };
  EXPECT_EQ(at(3, 5), (std::array<int, 3>{0, 0, 0}));    // (-0.25, 0, 2) projects to u 3.75: hidden
  EXPECT_EQ(at(2, 5), (std::array<int, 3>{0, 255, 0}));  // (-0.15, 0, 0.5): u 2, in front
  EXPECT_FLOAT_EQ(image.depth[5 * 10 + 2], 0.5f);
  EXPECT_EQ(at(5, 5), (std::array<int, 3>{0, 0, 255}));  // both land on u 5: the nearer, at 1 m
  EXPECT_FLOAT_EQ(image.depth[5 * 10 + 5], 1.0f);
  EXPECT_THROW(gd::render::DrawPoints(image, camera, points, rgb.leftCols(2), 0), gd::InputError);

  gd::render::DrawMarkers(image, camera, {Eigen::Vector3d(-0.25, 0, 2)}, {1, 0, 0}, 1);
  EXPECT_EQ(at(3, 5)[0], 255);  // over the wall that hid the point
  EXPECT_EQ(at(3, 5)[1], 0);
}

// The decor of figure views: a light background where nothing is, the slab
// under the scene, geoms recoloured and left out.
TEST(FiguresTest, DecorColoursHidesAndAddsAGround) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::assets::SceneObject object;
  object.pieces = {gd::testing::BoxMesh({-0.03, -0.03, -0.03}, {0.0, 0.03, 0.03}),
                   gd::testing::BoxMesh({0.0, -0.03, -0.03}, {0.03, 0.03, 0.03})};
  const auto scene = gd::assets::CompileScene(hand, object, {});
  gd::assets::DataPtr data(mj_makeData(scene->model.get()));
  gd::assets::HandState away;
  away.q = std::vector<double>(hand.joints.size(), 0.0);
  away.X_WR.translation() = Eigen::Vector3d(0, 0, 1);  // out of view
  gd::assets::SetHandState(*scene, away, data.get());
  gd::render::MujocoRenderOptions options;
  options.width = 80;
  options.height = 60;
  gd::render::MujocoRenderer renderer(scene->model.get(), options);
  const gd::render::RigCamera front = gd::render::OrbitRig(
      Eigen::Vector3d::Zero(), 0.05, {"front"}, gd::render::CenteredIntrinsics(80, 60, 45))[0];
  const std::vector<int> labels = gd::render::GeomLabels(*scene);
  gd::render::FigureDecor decor;
  decor.geom_rgb[scene->layout.object_geoms[0]] = {1, 0, 0};
  decor.hidden_geoms = {scene->layout.object_geoms[1]};
  decor.ground_z = -0.03;
  decor.ground_half_extent_m = 0.5;
  const RaycastImage view = renderer.Render(data.get(), front, &labels, {}, &decor);
  const RaycastImage plain = renderer.Render(data.get(), front, &labels);
  int red = 0, object_pixels = 0, ground = 0;
  for (size_t i = 0; i < view.depth.size(); ++i) {
    const int r = view.rgb[3 * i], g = view.rgb[3 * i + 1], b = view.rgb[3 * i + 2];
    if (plain.label[i] == gd::render::kLabelObject) ++object_pixels;
    red += view.label[i] == gd::render::kLabelObject && r > 2 * g + 30 && r > 2 * b + 30;
    ground += view.label[i] == gd::render::kLabelOther && view.depth[i] > 0;
    if (view.depth[i] == 0) {
      EXPECT_EQ(r, 245);  // 0.96
      EXPECT_EQ(b, 242);
    }
  }
  // The front camera (+x) sees the second box's face; hidden, the first one's red face shows.
  EXPECT_GT(red, 50);
  EXPECT_GT(object_pixels, 50);
  EXPECT_GT(ground, 200);  // the lower half of the view, below the box
  // Row 0 is sky, the bottom row ground.
  EXPECT_EQ(view.depth[0], 0);
  EXPECT_GT(view.depth[view.depth.size() - 1], 0);
}

// Two 2F-85 grasps of one box, each tinted: both hands appear in the
// figure, each in its own hue, and the box once.
TEST(FiguresTest, GraspsFigureDrawsEachHandInItsTint) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  gd::assets::SceneObject object;
  object.pieces = {gd::testing::BoxMesh({-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03})};
  const auto scene = gd::assets::CompileScene(hand, object, {});
  gd::assets::DataPtr data(mj_makeData(scene->model.get()));

  gd::assets::HandState above, beside;
  above.q = beside.q = std::vector<double>(hand.joints.size(), 0.0);
  // The root 0.15 m above (approach −z) and 0.15 m beside (approach −y).
  above.X_WR.translation() = Eigen::Vector3d(0, 0, 0.15);
  above.X_WR.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  beside.X_WR.translation() = Eigen::Vector3d(0, 0.15, 0);
  beside.X_WR.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();

  gd::render::MujocoRenderOptions options;
  options.width = 160;
  options.height = 120;
  gd::render::MujocoRenderer renderer(scene->model.get(), options);
  const gd::render::RigCamera camera = gd::render::OrbitRig(
      Eigen::Vector3d::Zero(), 0.2, {"front"}, gd::render::CenteredIntrinsics(160, 120, 45))[0];
  const RaycastImage figure =
      gd::render::RenderGraspsFigure(renderer, *scene, {above, beside}, camera, data.get());

  const std::vector<int> labels = gd::render::GeomLabels(*scene);
  auto hand_mask = [&](const gd::assets::HandState& state) {
    gd::assets::SetHandState(*scene, state, data.get());
    return renderer.Render(data.get(), camera, &labels).label;
  };
  const std::vector<int> mask_above = hand_mask(above), mask_beside = hand_mask(beside);
  // Mean colour of the figure where only one hand is.
  auto mean_rgb = [&](const std::vector<int>& mine, const std::vector<int>& other) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < mine.size(); ++i) {
      if (mine[i] != gd::render::kLabelHand || other[i] == gd::render::kLabelHand) continue;
      for (int c = 0; c < 3; ++c) sum[c] += figure.rgb[3 * i + c];
      ++n;
    }
    EXPECT_GT(n, 100);
    return Eigen::Vector3d(sum / std::max(n, 1));
  };
  const Eigen::Vector3d a = mean_rgb(mask_above, mask_beside),
                        b = mean_rgb(mask_beside, mask_above);
  // Tint 0 is blue (0, 0.45, 0.7), tint 1 orange (0.9, 0.62, 0).
  EXPECT_GT(a.z(), a.x() + 30) << a.transpose();
  EXPECT_GT(b.x(), b.z() + 30) << b.transpose();
  const int object_pixels = static_cast<int>(
      std::count(figure.label.begin(), figure.label.end(), gd::render::kLabelObject));
  EXPECT_GT(object_pixels, 60);
  if (const char* dump = std::getenv("GD_DUMP_FIGURE")) gd::render::WriteRgbPng(dump, figure);
}

TEST(FiguresTest, GridHasOneCellPerTileAndCaptions) {
  const RaycastImage tile = Flat(40, 30, 1, 128, 0);
  const RaycastImage grid = gd::render::ComposeGrid({tile, tile, tile}, {"allegro", "shadow"}, 2);
  EXPECT_EQ(grid.width, 80);
  ASSERT_GT(grid.height, 60);
  const int band = grid.height / 2 - 30;
  ASSERT_GT(band, 0);
  // The first tile sits under its band; the fourth cell stays white.
  EXPECT_EQ(grid.rgb[3 * (size_t(band + 5) * 80 + 5)], 128);
  EXPECT_EQ(grid.rgb[3 * (size_t(grid.height - 5) * 80 + 75)], 255);
  // The caption darkens some pixels of the first band, none of the third's.
  int dark_first = 0, dark_third = 0;
  for (int v = 0; v < band; ++v) {
    for (int u = 0; u < 40; ++u) {
      dark_first += grid.rgb[3 * (size_t(v) * 80 + u)] < 128;
      dark_third += grid.rgb[3 * (size_t(v + band + 30) * 80 + u)] < 128;
    }
  }
  EXPECT_GT(dark_first, 10);
  EXPECT_EQ(dark_third, 0);
}

uint32_t Be32(const std::string& s, size_t at) {
  return (uint32_t(uint8_t(s[at])) << 24) | (uint32_t(uint8_t(s[at + 1])) << 16) |
         (uint32_t(uint8_t(s[at + 2])) << 8) | uint32_t(uint8_t(s[at + 3]));
}

TEST(FiguresTest, AnimationIsAnApngWithEveryFrameAndAPngSequence) {
  const gd::testing::ScratchDir dir("figures_test");
  std::vector<RaycastImage> frames = {Flat(8, 6, 1, 0, 0), Flat(8, 6, 1, 100, 0),
                                      Flat(8, 6, 1, 200, 0)};
  gd::render::WriteAnimation(dir.path() / "video", frames, 10);
  for (int f = 0; f < 3; ++f)
    EXPECT_TRUE(fs::is_regular_file(dir.path() / "video" / fmt::format("frame_{:04d}.png", f)));
  std::ifstream in(dir.path() / "video/animation.png", std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  std::vector<std::string> types;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t n = Be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    types.push_back(type);
    if (type == "acTL") {
      EXPECT_EQ(Be32(png, at + 8), 3u);  // frames
    }
    at += 12 + n;
  }
  ASSERT_GE(types.size(), 9u);
  EXPECT_EQ(types[0], "IHDR");
  EXPECT_EQ(types[1], "acTL");
  EXPECT_EQ(std::count(types.begin(), types.end(), "fcTL"), 3);
  EXPECT_GE(std::count(types.begin(), types.end(), "fdAT"), 2);
  EXPECT_EQ(types.back(), "IEND");
  // A plain PNG reader sees the first frame.
  const cv::Mat first = cv::imread((dir.path() / "video/animation.png").string());
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.cols, 8);
  EXPECT_EQ(first.at<cv::Vec3b>(0, 0)[0], 0);
}

}  // namespace

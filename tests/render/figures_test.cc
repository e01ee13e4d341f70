#include "render/figures.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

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

#include "render/mujoco_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "assets/mujoco_util.h"
#include "tests/render/render_fixtures.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::render::kLabelHand;
using gd::render::kLabelObject;
using gd::render::kLabelTaskPart;
using gd::render::MujocoRenderer;
using gd::render::MujocoRenderOptions;
using gd::render::RaycastImage;
using gd::render::RigCamera;
using gd::testing::BoxScene;

int Count(const RaycastImage& image, int label) {
  return static_cast<int>(std::count(image.label.begin(), image.label.end(), label));
}

// Mean pixel centre (u + ½, v + ½) of the pixels with `label`.
Eigen::Vector2d Centroid(const RaycastImage& image, int label) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      if (image.label[size_t(v) * image.width + u] != label) continue;
      sum += Eigen::Vector2d(u + 0.5, v + 0.5);
      ++n;
    }
  }
  return n ? Eigen::Vector2d(sum / n) : sum;
}

MujocoRenderOptions Options(int width, int height) {
  MujocoRenderOptions options;
  options.width = width;
  options.height = height;
  return options;
}

// The object box (half sizes 0.05, 0.04, 0.03 m at the origin) seen from the
// front camera at +X, 0.45 m from its near face: that face's projection is
// the silhouette, every pixel of it at depth 0.45 m.
TEST(MujocoRendererTest, BoxLandsOnItsProjectionWithMetricDepth) {
  const BoxScene scene;
  MujocoRenderer renderer(scene.model.get(), Options(160, 120));
  const gd::assets::CameraIntrinsics k = gd::render::CenteredIntrinsics(160, 120, 45);
  RigCamera camera{"front", scene.LookFromFront(0.5), k};
  const RaycastImage image = renderer.Render(scene.data.get(), camera, &scene.labels);

  // Projection of the face |y| ≤ 0.04, |z| ≤ 0.03 at z_C = 0.45.
  const double half_u = k.fx * 0.04 / 0.45, half_v = k.fy * 0.03 / 0.45;
  const double expected_area = 4 * half_u * half_v;
  const int area = Count(image, kLabelObject);
  EXPECT_NEAR(area, expected_area, 0.05 * expected_area);
  const Eigen::Vector2d c = Centroid(image, kLabelObject);
  EXPECT_NEAR(c.x(), k.cx, 0.5);
  EXPECT_NEAR(c.y(), k.cy, 0.5);
  // Depth at pixels well inside the face, and none at the corners.
  for (int du : {-8, 0, 7}) {
    for (int dv : {-6, 0, 5}) {
      const size_t i = size_t(60 + dv) * 160 + (80 + du);
      EXPECT_NEAR(image.depth[i], 0.45, 1e-3) << du << "," << dv;
      EXPECT_EQ(image.label[i], kLabelObject);
    }
  }
  EXPECT_EQ(image.depth[0], 0.0f);
  EXPECT_EQ(image.label[0], -1);
  // The hand sphere (r 0.02 at z = 0.06) is above the box, in its own class.
  EXPECT_GT(Count(image, kLabelHand), 100);
  EXPECT_LT(Centroid(image, kLabelHand).y(), k.cy - half_v);
}

TEST(MujocoRendererTest, LabelsAreExactCodesAndTheTaskPartIsItsOwnClass) {
  const BoxScene scene;
  const std::vector<int> labels = gd::render::GeomLabels(scene.model.get(), scene.hand_body,
                                                         scene.object_body, {scene.part_geom});
  MujocoRenderer renderer(scene.model.get(), Options(160, 120));
  const RaycastImage image = renderer.Render(
      scene.data.get(),
      {"front", scene.LookFromFront(0.5), gd::render::CenteredIntrinsics(160, 120, 45)}, &labels);
  for (int label : image.label) ASSERT_TRUE(label >= -1 && label <= kLabelTaskPart) << label;
  // No geom here is "other": a pixel of that label would be an edge blended
  // from two codes (background 0 and object 3 resolving to 1).
  EXPECT_EQ(Count(image, gd::render::kLabelOther), 0);
  // The part box is the object's +y half: right of the image centre, since
  // the front camera's right is world +y.
  EXPECT_GT(Count(image, kLabelTaskPart), 200);
  EXPECT_GT(Count(image, kLabelObject), 200);
  EXPECT_GT(Centroid(image, kLabelTaskPart).x(), 80 + 3);
  EXPECT_LT(Centroid(image, kLabelObject).x(), 80 - 3);
}

// Embree (render/raycast.h) and OpenGL see the same box from an oblique
// camera with an off-centre principal point: the same silhouette and depths
// within 2 mm.
TEST(MujocoRendererTest, GlDepthAgreesWithEmbreeDepth) {
  const BoxScene scene;
  gd::assets::CameraIntrinsics k = gd::render::CenteredIntrinsics(160, 120, 45);
  k.cx = 70;
  k.cy = 68;
  const std::vector<RigCamera> rig =
      gd::render::OrbitRig(Eigen::Vector3d(0.01, -0.02, 0.0), 0.08, {"iso"}, k);
  // Without multisampling the depth is the pixel centre's, as Embree's ray.
  MujocoRenderOptions options = Options(160, 120);
  options.samples = 0;
  MujocoRenderer renderer(scene.model.get(), options);
  const RaycastImage gl = renderer.Render(scene.data.get(), rig[0], &scene.labels);

  gd::render::RaycastSurface box;
  box.mesh_W = gd::testing::BoxMesh({-0.05, -0.04, -0.03}, {0.05, 0.04, 0.03});
  box.label = kLabelObject;
  const gd::render::RaycastScene embree({box});
  const RaycastImage ray = embree.Render(k, rig[0].X_WC);

  int both = 0, either = 0, close = 0;
  double worst = 0;
  for (size_t i = 0; i < ray.label.size(); ++i) {
    const bool a = ray.label[i] == kLabelObject, b = gl.label[i] == kLabelObject;
    if (gl.label[i] == kLabelHand) continue;  // the sphere is not in the Embree scene
    either += a || b;
    if (!(a && b)) continue;
    ++both;
    const double diff = std::abs(double(ray.depth[i]) - gl.depth[i]);
    worst = std::max(worst, diff);
    close += diff < 2e-3;
  }
  ASSERT_GT(both, 500);
  EXPECT_GT(double(both) / either, 0.97);  // silhouettes differ by edge pixels only
  // Edge pixels may sample another face of the box; all others agree.
  EXPECT_GT(double(close) / both, 0.99) << "worst " << worst;
}

// Two threads, each with its own context and renderer, render the same
// views at the same time as the serial render: identical images.
TEST(MujocoRendererTest, TwoThreadsRenderTheSameImagesAsOneThread) {
  const BoxScene scene;
  const gd::assets::CameraIntrinsics k = gd::render::CenteredIntrinsics(96, 72, 45);
  const std::vector<RigCamera> rig =
      gd::render::OrbitRig(Eigen::Vector3d::Zero(), 0.08, {"front", "left", "top", "iso"}, k);
  auto render_all = [&](std::vector<RaycastImage>& out) {
    gd::assets::DataPtr data(mj_makeData(scene.model.get()));
    mj_forward(scene.model.get(), data.get());
    MujocoRenderer renderer(scene.model.get(), Options(96, 72));
    for (int repeat = 0; repeat < 3; ++repeat)
      for (const RigCamera& camera : rig)
        out.push_back(renderer.Render(data.get(), camera, &scene.labels));
  };
  std::vector<RaycastImage> serial, a, b;
  render_all(serial);
  std::thread ta([&] { render_all(a); }), tb([&] { render_all(b); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.size(), serial.size());
  ASSERT_EQ(b.size(), serial.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(a[i].rgb, serial[i].rgb) << i;
    EXPECT_EQ(b[i].rgb, serial[i].rgb) << i;
    EXPECT_EQ(a[i].depth, serial[i].depth) << i;
    EXPECT_EQ(b[i].label, serial[i].label) << i;
  }
}

// A hand link drawn only by a collision geom (group 4) brings group 4 in; a
// link with a visual geom in 0–2 does not bring its collision group.
TEST(MujocoRendererTest, VisibleGroupsShowLinksThatHaveOnlyCollisionGeoms) {
  gd::assets::InstallMujocoHandlers();
  const gd::assets::ModelPtr m = gd::assets::CompileMjcf(R"(
<mujoco>
  <worldbody>
    <body name="object"><geom type="box" size="0.1 0.1 0.1"/></body>
    <body name="hand" pos="0 0 1">
      <geom type="sphere" size="0.1" group="1"/>
      <geom type="sphere" size="0.1" group="3"/>
      <body name="finger" pos="0 0 0.2"><geom type="capsule" size="0.01 0.05" group="4"/></body>
    </body>
  </worldbody>
</mujoco>)",
                                                         {}, "groups test");
  const std::array<bool, mjNGROUP> groups = gd::render::VisibleGroups(
      m.get(), gd::render::GeomLabels(m.get(), gd::assets::BodyId(m.get(), "hand"),
                                      gd::assets::BodyId(m.get(), "object")));
  EXPECT_EQ(groups, (std::array<bool, mjNGROUP>{true, true, true, false, true, false}));
}

TEST(MujocoRendererTest, RejectsACameraOfAnotherSize) {
  const BoxScene scene;
  MujocoRenderer renderer(scene.model.get(), Options(64, 48));
  const RigCamera camera{"x", scene.LookFromFront(0.5), gd::render::CenteredIntrinsics(65, 48, 45)};
  EXPECT_THROW(renderer.Render(scene.data.get(), camera, nullptr), gd::render::RenderError);
}

TEST(MujocoRendererTest, UnknownPlatformOverrideIsNamed) {
  // The override is read when a context is created: on a fresh thread.
  setenv("GD_EGL_PLATFORM", "vulkan", 1);
  std::string message;
  std::thread([&] {
    try {
      gd::render::EglContext::Create();
    } catch (const gd::render::RenderError& e) {
      message = e.what();
    }
  }).join();
  unsetenv("GD_EGL_PLATFORM");
  EXPECT_NE(message.find("expected 'device' or 'surfaceless'"), std::string::npos) << message;
  EXPECT_NE(message.find("vulkan"), std::string::npos);
}

TEST(MujocoRendererTest, SurfacelessOverrideGivesASurfacelessContext) {
  setenv("GD_EGL_PLATFORM", "surfaceless", 1);
  std::unique_ptr<gd::render::EglContext> context;
  std::thread([&] { context = gd::render::EglContext::Create(); }).join();
  unsetenv("GD_EGL_PLATFORM");
  ASSERT_TRUE(context);
  EXPECT_EQ(context->platform(), gd::render::EglPlatform::kSurfaceless);
}

// Golden images: llvmpipe is deterministic on one machine, but Mesa versions
// may shift edges, hence tolerances. Regenerate with
//   GD_UPDATE_GOLDEN=1 ctest -R MujocoRendererTest.MatchesGoldenImages
// (writes tests/render/golden/ in the source tree; review and commit them).
TEST(MujocoRendererTest, MatchesGoldenImages) {
  const BoxScene scene;
  const gd::assets::CameraIntrinsics k = gd::render::CenteredIntrinsics(96, 72, 45);
  MujocoRenderer renderer(scene.model.get(), Options(96, 72));
  const fs::path golden_dir = fs::path(GD_SOURCE_DIR) / "tests/render/golden";
  const bool update = std::getenv("GD_UPDATE_GOLDEN") != nullptr;
  for (const RigCamera& camera :
       gd::render::OrbitRig(Eigen::Vector3d::Zero(), 0.08, {"front", "top", "iso"}, k)) {
    const RaycastImage image = renderer.Render(scene.data.get(), camera, &scene.labels);
    const fs::path path = golden_dir / ("box_" + camera.name + ".png");
    if (update) {
      fs::create_directories(golden_dir);
      gd::render::WriteRgbPng(path, image);
      continue;
    }
    const cv::Mat golden = cv::imread(path.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(golden.empty()) << "missing " << path << " (see the comment to regenerate)";
    ASSERT_EQ(golden.cols, 96);
    ASSERT_EQ(golden.rows, 72);
    int worst = 0;
    double total = 0;
    for (int v = 0; v < 72; ++v) {
      for (int u = 0; u < 96; ++u) {
        const cv::Vec3b g = golden.at<cv::Vec3b>(v, u);  // BGR
        for (int c = 0; c < 3; ++c) {
          const int diff = std::abs(int(g[2 - c]) - int(image.rgb[3 * (size_t(v) * 96 + u) + c]));
          worst = std::max(worst, diff);
          total += diff;
        }
      }
    }
    EXPECT_LE(worst, 64) << camera.name;
    EXPECT_LE(total / (96 * 72 * 3), 1.0) << camera.name;
  }
}

}  // namespace

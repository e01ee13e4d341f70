#include "assets/demo_import.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"
#include "assets/npz.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::testing::InputErrorOf;
using gd::testing::Npy;
using gd::testing::Raw;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A hand whose camera-frame keypoints are known; the HaMeR outputs are derived
// from them by inverting the crop→full conversion, so importing must give
// them back.
struct HamerFixture {
  bool right = true;
  bool float64 = false;
  bool batch = true;
  enum class CamT { kNone, kAsModel, kAfterDemoFlip } cam_t = CamT::kAsModel;
  bool mano = true;
  int width = 640, height = 480;
  Eigen::Vector2d box_center{400, 310};  // off the image centre
  double box_size = 180;
  Eigen::Vector3d t_full{0.05, -0.03, 0.6};
  Eigen::Matrix3d R_CW =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();

  Eigen::Vector3d Keypoint(int i) const {
    return t_full + Eigen::Vector3d(0.011 * i - 0.04, 0.02 * std::sin(i), 0.004 * i - 0.02);
  }
  Eigen::Vector3d Vertex(int v) const {
    return t_full + Eigen::Vector3d(1e-4 * v - 0.03, 0.03 * std::cos(v), 2e-5 * v);
  }
  Eigen::Matrix3d Pose(int j) const {
    return Eigen::AngleAxisd(0.1 * j, Eigen::Vector3d(1, 0.2 * j, -0.5).normalized())
        .toRotationMatrix();
  }
  double Focal() const { return 5000.0 / 256 * std::max(width, height); }
};

Eigen::Matrix3d Mirror(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d M = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  return M * R * M;
}

void AppendMatrix(std::vector<double>& out, const Eigen::Matrix3d& m) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.push_back(m(r, c));
}

void WriteHamer(const fs::path& file, const HamerFixture& h) {
  const auto array = [&](const std::vector<int>& dims, const std::vector<double>& values) {
    std::vector<int> all = dims;
    if (h.batch) all.insert(all.begin(), 1);
    std::string shape = fmt::format("({}{})", fmt::join(all, ", "), all.size() == 1 ? "," : "");
    if (h.float64) return Npy("<f8", shape, Raw(values));
    return Npy("<f4", shape, Raw(std::vector<float>(values.begin(), values.end())));
  };
  const double mirror = h.right ? 1 : -1;
  const auto mano_frame = [&](const Eigen::Vector3d& p_C) {
    const Eigen::Vector3d p = p_C - h.t_full;
    return std::vector<double>{mirror * p.x(), p.y(), p.z()};
  };
  // The formulas of cam_crop_to_full, solved for the crop camera.
  const double s = 2 * h.Focal() / (h.box_size * h.t_full.z());
  const double b = h.box_size * s;
  const double tx = h.t_full.x() - 2 * (h.box_center.x() - h.width / 2.0) / b;
  const double ty = h.t_full.y() - 2 * (h.box_center.y() - h.height / 2.0) / b;
  const double model_tx = mirror * tx;  // the model predicts the mirrored crop
  const double dumped_tx = h.cam_t == HamerFixture::CamT::kAfterDemoFlip ? tx : model_tx;

  std::vector<double> keypoints, vertices, orient, pose, betas;
  for (int i = 0; i < 21; ++i) {
    for (const double x : mano_frame(h.Keypoint(i))) keypoints.push_back(x);
  }
  for (int v = 0; v < 778; ++v) {
    for (const double x : mano_frame(h.Vertex(v))) vertices.push_back(x);
  }
  AppendMatrix(orient, h.right ? h.R_CW : Mirror(h.R_CW));
  for (int j = 0; j < 15; ++j) AppendMatrix(pose, h.right ? h.Pose(j) : Mirror(h.Pose(j)));
  for (int k = 0; k < 10; ++k) betas.push_back(0.1 * k - 0.3);

  std::vector<std::pair<std::string, std::string>> members = {
      {"pred_keypoints_3d", array({21, 3}, keypoints)},
      {"pred_cam", array({3}, {s, dumped_tx, ty})},
      {"global_orient", array({1, 3, 3}, orient)},
      {"box_center", array({2}, {h.box_center.x(), h.box_center.y()})},
      {"box_size", array({}, {h.box_size})},
      {"img_size", array({2}, {double(h.width), double(h.height)})},
      {"right", array({}, {h.right ? 1.0 : 0.0})}};
  if (h.cam_t != HamerFixture::CamT::kNone) {
    members.push_back({"pred_cam_t", array({3}, {model_tx, ty, 2 * 5000 / (256 * s)})});
  }
  if (h.mano) {
    members.push_back({"hand_pose", array({15, 3, 3}, pose)});
    members.push_back({"betas", array({10}, betas)});
    members.push_back({"pred_vertices", array({778, 3}, vertices)});
  }
  gd::assets::WriteNpz(file, members, false);
}

void ExpectRecovered(const gd::assets::HamerFrame& got, const HamerFixture& h) {
  for (int i = 0; i < 21; ++i) {
    EXPECT_LT((got.frame.keypoints_C[i] - h.Keypoint(i)).norm(), 1e-6) << "keypoint " << i;
  }
  EXPECT_LT((got.frame.X_CW.linear() - h.R_CW).norm(), 1e-6);
  EXPECT_LT((got.frame.X_CW.translation() - h.Keypoint(0)).norm(), 1e-6);
  EXPECT_NEAR(
      (got.frame.X_CW.linear().transpose() * got.frame.X_CW.linear() - Eigen::Matrix3d::Identity())
          .norm(),
      0, 1e-12);
  EXPECT_EQ(got.right, h.right);
  EXPECT_EQ(got.camera.width, h.width);
  EXPECT_EQ(got.camera.height, h.height);
  EXPECT_DOUBLE_EQ(got.camera.fx, h.Focal());
  EXPECT_DOUBLE_EQ(got.camera.fy, h.Focal());
  EXPECT_DOUBLE_EQ(got.camera.cx, h.width / 2.0);
  EXPECT_DOUBLE_EQ(got.camera.cy, h.height / 2.0);
  ASSERT_EQ(got.frame.mano.has_value(), h.mano);
  if (!h.mano) return;
  const auto& mano = *got.frame.mano;
  EXPECT_LT((mano.global_orient - h.R_CW).norm(), 1e-6);
  for (int j = 0; j < 15; ++j) EXPECT_LT((mano.hand_pose[j] - h.Pose(j)).norm(), 1e-6) << j;
  EXPECT_NEAR(mano.betas[5], 0.2, 1e-7);
  for (int v = 0; v < 778; v += 97) {
    EXPECT_LT((mano.vertices_C.col(v) - h.Vertex(v)).norm(), 1e-6) << "vertex " << v;
  }
}

TEST(HamerImportTest, RecoversCameraFrameKeypointsOfARightHand) {
  gd::testing::ScratchDir dir("hamer_right");
  for (const bool float64 : {false, true}) {
    HamerFixture h;
    h.float64 = float64;
    h.batch = !float64;
    WriteHamer(dir.path() / "00000.npz", h);
    const gd::assets::HamerFrame got = gd::assets::ReadHamerFrame(dir.path() / "00000.npz");
    SCOPED_TRACE(float64 ? "float64, no batch dim" : "float32, batch dim");
    ExpectRecovered(got, h);
    EXPECT_TRUE(got.notes.empty()) << got.notes.front();
  }
}

TEST(HamerImportTest, MirrorsALeftHand) {
  gd::testing::ScratchDir dir("hamer_left");
  using CamT = HamerFixture::CamT;
  for (const CamT cam_t : {CamT::kAsModel, CamT::kNone, CamT::kAfterDemoFlip}) {
    HamerFixture h;
    h.right = false;
    h.cam_t = cam_t;
    WriteHamer(dir.path() / "00000.npz", h);
    const gd::assets::HamerFrame got = gd::assets::ReadHamerFrame(dir.path() / "00000.npz");
    SCOPED_TRACE(static_cast<int>(cam_t));
    ExpectRecovered(got, h);
    const std::string notes = fmt::format("{}", fmt::join(got.notes, "\n"));
    EXPECT_EQ(Contains(notes, "without pred_cam_t"), cam_t == CamT::kNone) << notes;
    EXPECT_EQ(Contains(notes, "already flipped"), cam_t == CamT::kAfterDemoFlip) << notes;
  }
}

TEST(HamerImportTest, ErrorsNameTheFileAndKey) {
  gd::testing::ScratchDir dir("hamer_errors");
  const fs::path file = dir.path() / "00003.npz";
  gd::assets::WriteNpz(file, {{"pred_cam", Npy("<f4", "(1, 3)", Raw(std::vector<float>{1, 0, 0}))}},
                       false);
  std::string error = InputErrorOf([&] { gd::assets::ReadHamerFrame(file); });
  EXPECT_TRUE(Contains(error, "00003.npz: no array 'pred_keypoints_3d'")) << error;

  gd::assets::WriteNpz(
      file, {{"pred_keypoints_3d", Npy("<f4", "(1, 20, 3)", Raw(std::vector<float>(60)))}}, false);
  error = InputErrorOf([&] { gd::assets::ReadHamerFrame(file); });
  EXPECT_TRUE(
      Contains(error, "00003.npz: 'pred_keypoints_3d' has shape (1, 20, 3); expected (21, 3)"))
      << error;

  gd::assets::WriteNpz(
      file, {{"pred_keypoints_3d", Npy("<i4", "(21, 3)", Raw(std::vector<int32_t>(63)))}}, false);
  error = InputErrorOf([&] { gd::assets::ReadHamerFrame(file); });
  EXPECT_TRUE(Contains(error, "'pred_keypoints_3d' has dtype <i4; expected float32 or float64"))
      << error;

  // A sound frame with one array's values changed by `edit`.
  const auto write_edited = [&](const std::string& name,
                                const std::function<void(std::vector<double>&)>& edit) {
    WriteHamer(file, HamerFixture{});
    std::vector<std::pair<std::string, std::string>> members;
    for (const auto& [key, array] : gd::assets::ReadNpz(file)) {
      std::vector<double> values = array.ToDoubles();
      if (key == name) edit(values);
      members.push_back({key, Npy("<f8", array.ShapeString(), Raw(values))});
    }
    gd::assets::WriteNpz(file, members, false);
  };
  // An image size no camera has (10¹² pixels wide) is refused, naming the input.
  write_edited("img_size", [](std::vector<double>& v) { v[0] = 1e12; });
  error = InputErrorOf([&] { gd::assets::ReadHamerFrame(file); });
  EXPECT_TRUE(Contains(error, "00003.npz: 'img_size' is [1000000000000, ")) << error;
  EXPECT_TRUE(Contains(error, "each 1 to 32768")) << error;

  // pred_cam_t disagreeing with pred_cam: a dump that mixes frames.
  write_edited("pred_cam_t", [](std::vector<double>& v) { v[2] *= 1.1; });
  error = InputErrorOf([&] { gd::assets::ReadHamerFrame(file); });
  EXPECT_TRUE(Contains(error, "00003.npz: 'pred_cam_t'")) << error;
  EXPECT_TRUE(Contains(error, "does not match 'pred_cam'")) << error;
}

TEST(HamerFolderTest, FramesWithoutAFileHaveNoHand) {
  gd::testing::ScratchDir dir("hamer_folder");
  HamerFixture h;
  h.mano = false;
  WriteHamer(dir.path() / "00000.npz", h);
  WriteHamer(dir.path() / "00002.npz", h);
  gd::testing::WriteFile(dir.path() / "log.txt", "not an npz: ignored");
  gd::assets::HamerSequence seq = gd::assets::ReadHamerFolder(dir.path(), 4);
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_TRUE(seq.frames[0].hand_valid);
  EXPECT_FALSE(seq.frames[1].hand_valid);
  EXPECT_TRUE(seq.frames[2].hand_valid);
  EXPECT_FALSE(seq.frames[3].hand_valid);
  EXPECT_LT((seq.frames[2].keypoints_C[5] - h.Keypoint(5)).norm(), 1e-6);
  EXPECT_EQ(seq.hand_side, "right");
  EXPECT_EQ(seq.camera.width, 640);
  ASSERT_EQ(seq.notes.size(), 1u);
  EXPECT_EQ(seq.notes[0], "2 of 4 frames have no HaMeR file: hand_valid = false");
  EXPECT_EQ(gd::assets::ReadHamerFolder(dir.path()).frames.size(), 3u);

  std::string error = InputErrorOf([&] { gd::assets::ReadHamerFolder(dir.path(), 2); });
  EXPECT_TRUE(Contains(error, "00002.npz: frame 2, but the demonstration has 2 frames")) << error;

  HamerFixture left = h;
  left.right = false;
  WriteHamer(dir.path() / "00001.npz", left);
  error = InputErrorOf([&] { gd::assets::ReadHamerFolder(dir.path()); });
  EXPECT_TRUE(Contains(error, "00001.npz: a left hand;")) << error;

  fs::remove(dir.path() / "00001.npz");
  WriteHamer(dir.path() / "frame7.npz", h);
  error = InputErrorOf([&] { gd::assets::ReadHamerFolder(dir.path()); });
  EXPECT_TRUE(Contains(error, "frame7.npz: not named by a frame index")) << error;
}

std::vector<float> Ramp(size_t n, float step) {
  std::vector<float> values(n);
  for (size_t i = 0; i < n; ++i) values[i] = 0.25f + step * i;
  return values;
}

TEST(VideoDepthTest, ReadsTheNpzExactly) {
  gd::testing::ScratchDir dir("vda_npz");
  const fs::path file = dir.path() / "clip_depths.npz";
  const std::vector<float> values = Ramp(2 * 4 * 5, 0.1f);
  gd::assets::WriteNpz(file, {{"depths", Npy("<f4", "(2, 4, 5)", Raw(values))}}, true);
  const gd::assets::VideoDepth depth = gd::assets::ReadVideoDepth(file, "relative-disparity");
  EXPECT_EQ(depth.frame_count, 2);
  EXPECT_EQ(depth.height, 4);
  EXPECT_EQ(depth.width, 5);
  EXPECT_EQ(depth.units, "relative-disparity");
  EXPECT_EQ(depth.depths, values);
  EXPECT_EQ(depth.At(1, 2, 3), values[(1 * 4 + 2) * 5 + 3]);

  // What the importer writes into a bundle reads back the same.
  gd::assets::WriteDemoDepth(depth, dir.path() / "bundle");
  const gd::assets::VideoDepth again =
      gd::assets::ReadVideoDepth(dir.path() / "bundle" / "depth.npz", "metres");
  EXPECT_EQ(again.depths, values);
  EXPECT_EQ(again.width, 5);
  EXPECT_EQ(gd::assets::ReadNpzArray(dir.path() / "bundle" / "depth.npz", "depths").dtype, "<f4");
}

TEST(VideoDepthTest, ErrorsNameTheFile) {
  gd::testing::ScratchDir dir("vda_errors");
  const fs::path file = dir.path() / "clip_depths.npz";
  const auto write = [&](const std::string& key, const std::string& shape,
                         const std::vector<float>& values) {
    gd::assets::WriteNpz(file, {{key, Npy("<f4", shape, Raw(values))}}, false);
  };
  const auto error_of = [&](const std::string& units = "metres") {
    return InputErrorOf([&] { gd::assets::ReadVideoDepth(file, units); });
  };
  write("depth", "(2, 4, 5)", Ramp(40, 0.1f));
  EXPECT_TRUE(Contains(error_of(), "clip_depths.npz: no array 'depths'")) << error_of();
  write("depths", "(8, 5)", Ramp(40, 0.1f));
  EXPECT_TRUE(
      Contains(error_of(), "clip_depths.npz: 'depths' has shape (8, 5); expected (T, H, W)"))
      << error_of();
  std::vector<float> values = Ramp(40, 0.1f);
  values[(1 * 4 + 2) * 5 + 3] = -0.5f;
  write("depths", "(2, 4, 5)", values);
  EXPECT_TRUE(Contains(error_of(), "clip_depths.npz: 'depths' frame 1: pixel (x 3, y 2) is -0.5"))
      << error_of();
  values[(1 * 4 + 2) * 5 + 3] = NAN;
  write("depths", "(2, 4, 5)", values);
  EXPECT_TRUE(Contains(error_of(), "pixel (x 3, y 2) is nan")) << error_of();
  EXPECT_TRUE(Contains(error_of("disparity"), "depth units 'disparity'")) << error_of("disparity");
}

TEST(VideoDepthTest, ReadsPerFrameExr) {
  if (!cv::haveImageWriter("probe.exr")) GTEST_SKIP() << "this OpenCV was built without OpenEXR";
  gd::testing::ScratchDir dir("vda_exr");
  const std::vector<float> values = Ramp(2 * 3 * 4, 0.5f);
  for (int t = 0; t < 2; ++t) {
    cv::Mat frame(3, 4, CV_32FC1, const_cast<float*>(values.data()) + 12 * t);
    ASSERT_TRUE(cv::imwrite((dir.path() / fmt::format("frame_{:05d}.exr", t)).string(), frame));
  }
  const gd::assets::VideoDepth depth = gd::assets::ReadVideoDepth(dir.path(), "metres");
  EXPECT_EQ(depth.frame_count, 2);
  EXPECT_EQ(depth.height, 3);
  EXPECT_EQ(depth.width, 4);
  EXPECT_EQ(depth.depths, values);

  fs::create_directories(dir.path() / "empty");
  const std::string error =
      InputErrorOf([&] { gd::assets::ReadVideoDepth(dir.path() / "empty", "metres"); });
  EXPECT_TRUE(Contains(error, "empty: no frame_00000.exr")) << error;
}

void WritePng(const fs::path& file, int width, int height, int shade) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(shade, 2 * shade, 255 - shade));
  ASSERT_TRUE(cv::imwrite(file.string(), image));
}

TEST(VideoFramesTest, ListsAFolderOfImagesInNameOrder) {
  gd::testing::ScratchDir dir("frames");
  for (int i = 0; i < 3; ++i)
    WritePng(dir.path() / fmt::format("f{:03d}.png", 2 - i), 5, 4, 10 * i);
  gd::testing::WriteFile(dir.path() / "notes.txt", "ignored");
  const gd::assets::VideoFrames frames = gd::assets::ListVideoFrames(dir.path());
  ASSERT_EQ(frames.frame_count(), 3);
  EXPECT_EQ(frames.width, 5);
  EXPECT_EQ(frames.height, 4);
  EXPECT_EQ(frames.files[0].filename(), "f000.png");
  EXPECT_EQ(frames.files[2].filename(), "f002.png");

  gd::assets::WriteDemoRgb(frames, dir.path() / "bundle");
  const cv::Mat first =
      cv::imread((dir.path() / "bundle" / "rgb" / "00000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.type(), CV_8UC3);
  EXPECT_EQ(first.at<cv::Vec3b>(3, 4), cv::Vec3b(20, 40, 235));  // f000.png, shade 20
  EXPECT_TRUE(fs::exists(dir.path() / "bundle" / "rgb" / "00002.png"));

  WritePng(dir.path() / "f003.png", 6, 4, 0);
  const std::string error = InputErrorOf([&] { gd::assets::ListVideoFrames(dir.path()); });
  EXPECT_TRUE(Contains(error, "f003.png: 6×4; f000.png is 5×4")) << error;
}

TEST(ImportDemoTest, TiesHamerDepthAndFramesIntoABundle) {
  gd::testing::ScratchDir dir("import");
  HamerFixture h;
  h.width = 5;
  h.height = 4;
  h.box_center = {3, 1.5};
  fs::create_directories(dir.path() / "hamer");
  WriteHamer(dir.path() / "hamer" / "00000.npz", h);
  WriteHamer(dir.path() / "hamer" / "00002.npz", h);
  fs::create_directories(dir.path() / "frames");
  for (int i = 0; i < 3; ++i) WritePng(dir.path() / "frames" / fmt::format("{}.png", i), 5, 4, i);
  gd::assets::WriteNpz(dir.path() / "clip_depths.npz",
                       {{"depths", Npy("<f4", "(3, 4, 5)", Raw(Ramp(60, 0.01f)))}}, false);

  gd::assets::DemoImportRequest request;
  request.hamer_dir = dir.path() / "hamer";
  request.depth = dir.path() / "clip_depths.npz";
  request.frames_dir = dir.path() / "frames";
  request.instruction = "Pick up the mug to drink from it.";
  request.task = "drink";
  request.object = "mug_01";
  request.part = "handle";
  request.generator = "veo-2";
  request.prompt = "a hand picks up a mug";
  request.grasp_frame = 2;
  const gd::assets::DemoImportResult result = gd::assets::ImportDemo(request);
  const gd::assets::DemoBundle& bundle = result.bundle;
  EXPECT_EQ(bundle.frame_count, 3);
  ASSERT_EQ(bundle.frames.size(), 3u);
  EXPECT_FALSE(bundle.frames[1].hand_valid);
  EXPECT_LT((bundle.frames[2].keypoints_C[20] - h.Keypoint(20)).norm(), 1e-6);
  EXPECT_EQ(bundle.grasp_frame, 2);
  EXPECT_EQ(bundle.camera.width, 5);
  EXPECT_DOUBLE_EQ(bundle.camera.fx, 5000.0 / 256 * 5);
  EXPECT_EQ(bundle.hand_side, "right");
  EXPECT_EQ(bundle.task, "drink");
  EXPECT_EQ(bundle.prompt, "a hand picks up a mug");
  EXPECT_TRUE(bundle.has_rgb);
  EXPECT_TRUE(bundle.has_depth);
  EXPECT_EQ(bundle.depth_units, "relative-disparity");
  ASSERT_TRUE(result.depth.has_value());
  EXPECT_EQ(result.depth->frame_count, 3);
  EXPECT_TRUE(Contains(bundle.notes, "1 of 3 frames have no HaMeR file")) << bundle.notes;
  EXPECT_TRUE(Contains(bundle.notes, "depth units 'relative-disparity' as requested"))
      << bundle.notes;

  request.grasp_frame = 1;
  std::string error = InputErrorOf([&] { gd::assets::ImportDemo(request); });
  EXPECT_TRUE(Contains(error, "grasp frame 1:")) << error;
  EXPECT_TRUE(Contains(error, "has no 00001.npz")) << error;
  request.grasp_frame = 0;

  WritePng(dir.path() / "frames" / "3.png", 5, 4, 0);
  error = InputErrorOf([&] { gd::assets::ImportDemo(request); });
  EXPECT_TRUE(Contains(error, "clip_depths.npz: 3 depth frames;")) << error;
  EXPECT_TRUE(Contains(error, "has 4 frames")) << error;

  request.depth.reset();
  h.width = 6;
  WriteHamer(dir.path() / "hamer" / "00000.npz", h);
  WriteHamer(dir.path() / "hamer" / "00002.npz", h);
  error = InputErrorOf([&] { gd::assets::ImportDemo(request); });
  EXPECT_TRUE(Contains(error, "0.png: frames are 5×4; HaMeR's img_size")) << error;
  EXPECT_TRUE(Contains(error, "is 6×4")) << error;
}

}  // namespace

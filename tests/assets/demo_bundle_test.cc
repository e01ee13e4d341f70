#include "assets/demo_bundle.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "assets/npy.h"
#include "assets/npz.h"
#include "tests/support/test_support.h"

namespace {

using gd::assets::CheckDemoBundle;
using gd::assets::DemoBundle;
using gd::assets::DemoFrame;
using gd::assets::DemoImage;
using gd::assets::DemoImagePath;
using gd::assets::ReadDemoBundle;
using gd::assets::WriteDemoBundle;
using gd::testing::InputErrorOf;
using gd::testing::ReadFile;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;

constexpr int kFrames = 12;

// A bundle as an importer would make it: the hand moving in on the object,
// every value an awkward double, so that round trips must be bit-exact.
DemoBundle MakeBundle(bool with_mano = true, bool with_object = true) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  const auto random_rotation = [&] {
    return Eigen::AngleAxisd(3 * unit(rng), Eigen::Vector3d(unit(rng), unit(rng), 1).normalized())
        .toRotationMatrix();
  };
  DemoBundle bundle;
  bundle.instruction = "Pick up the mug to drink from it.";
  bundle.task = "drink";
  bundle.object = "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03";
  bundle.part = "handle";
  bundle.generator = "synthetic";
  bundle.prompt = "A right hand reaches for a mug's handle, \"slowly\".";
  bundle.camera = {64, 48, 61.2345678901234, 60.98765432109876, 31.5 + 1e-9, 23.25 - 1e-9};
  bundle.frame_count = kFrames;
  bundle.grasp_frame = 9;
  bundle.depth_units = "millimetres";
  bundle.notes = "profile: clean";
  bundle.object_poses = with_object ? "estimate:foundationpose" : "none";
  for (int t = 0; t < kFrames; ++t) {
    DemoFrame frame;
    frame.X_CW.linear() = random_rotation();
    frame.X_CW.translation() = Eigen::Vector3d(0.1 * unit(rng), 0.1 * unit(rng), 0.5 + 0.01 * t);
    frame.keypoints_C[0] = frame.X_CW.translation();
    for (int k = 1; k < 21; ++k) {
      frame.keypoints_C[k] = frame.X_CW * Eigen::Vector3d(0.1 * unit(rng), 0.1 * unit(rng), 0);
    }
    frame.hand_valid = t != 1;
    if (with_object) {
      Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
      X_CO.linear() = random_rotation();
      X_CO.translation() = Eigen::Vector3d(unit(rng), unit(rng), 0.6 + unit(rng) / 7);
      frame.X_CO = X_CO;
    }
    if (with_mano) {
      DemoFrame::Mano mano;
      mano.global_orient = frame.X_CW.linear();
      for (Eigen::Matrix3d& R : mano.hand_pose) R = random_rotation();
      for (int i = 0; i < 10; ++i) mano.betas[i] = unit(rng);
      for (int v = 0; v < 778; ++v) {
        mano.vertices_C.col(v) = frame.X_CW * (0.1 * Eigen::Vector3d(unit(rng), unit(rng), 0));
      }
      frame.mano = mano;
    }
    bundle.frames.push_back(frame);
  }
  return bundle;
}

uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1)));
  }
  return ~crc;
}

std::string BigEndian32(uint32_t value) {
  return {static_cast<char>(value >> 24), static_cast<char>(value >> 16),
          static_cast<char>(value >> 8), static_cast<char>(value)};
}

// The start of a PNG: its signature and IHDR chunk (with a correct CRC), which
// is all the check reads.
std::string PngHead(int width, int height, int bit_depth, int colour_type) {
  std::string ihdr = "IHDR" + BigEndian32(width) + BigEndian32(height);
  ihdr += {static_cast<char>(bit_depth), static_cast<char>(colour_type), 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + BigEndian32(13) + ihdr + BigEndian32(Crc32(ihdr));
}

void WriteImages(const std::filesystem::path& dir, DemoImage image, int bit_depth,
                 int colour_type) {
  for (int t = 0; t < kFrames; ++t)
    WriteFile(DemoImagePath(dir, image, t), PngHead(64, 48, bit_depth, colour_type));
}

// A sound bundle with RGB, 16-bit depth and both masks.
void WriteSoundBundle(const std::filesystem::path& dir, DemoBundle bundle = MakeBundle()) {
  bundle.has_rgb = bundle.has_depth = bundle.has_hand_mask = bundle.has_object_mask = true;
  WriteDemoBundle(dir, bundle);
  WriteImages(dir, DemoImage::kRgb, 8, 2);
  WriteImages(dir, DemoImage::kDepth, 16, 0);
  WriteImages(dir, DemoImage::kHandMask, 8, 0);
  WriteImages(dir, DemoImage::kObjectMask, 8, 0);
}

// Replaces one array of frames.npz (as a broken exporter would write it).
void ReplaceArray(const std::filesystem::path& dir, const std::string& key,
                  const std::string& npy) {
  std::vector<std::pair<std::string, std::string>> members;
  for (const auto& [name, array] : gd::assets::ReadNpz(dir / "frames.npz")) {
    members.emplace_back(
        name,
        name == key ? npy : gd::assets::EncodeNpy(array.dtype, array.shape, array.data.data()));
  }
  gd::assets::WriteNpz(dir / "frames.npz", members, false);
}

void ReplaceInJson(const std::filesystem::path& dir, const std::string& from,
                   const std::string& to) {
  std::string text = ReadFile(dir / "demo.json");
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  WriteFile(dir / "demo.json", text.replace(at, from.size(), to));
}

template <typename Matrix>
void ExpectBitEqual(const Matrix& a, const Matrix& b, const std::string& what) {
  for (int i = 0; i < a.size(); ++i) {
    ASSERT_EQ(std::bit_cast<uint64_t>(a.data()[i]), std::bit_cast<uint64_t>(b.data()[i]))
        << what << " element " << i;
  }
}

TEST(DemoBundle, RoundTripsEveryDoubleBitForBit) {
  ScratchDir dir("demo_roundtrip");
  const DemoBundle written = MakeBundle();
  WriteDemoBundle(dir.path() / "b", written);
  const DemoBundle read = ReadDemoBundle(dir.path() / "b");

  EXPECT_EQ(read.schema, 1);
  EXPECT_EQ(read.instruction, written.instruction);
  EXPECT_EQ(read.task, written.task);
  EXPECT_EQ(read.object, written.object);
  EXPECT_EQ(read.part, written.part);
  EXPECT_EQ(read.generator, written.generator);
  EXPECT_EQ(read.prompt, written.prompt);
  EXPECT_EQ(read.hand_side, written.hand_side);
  EXPECT_EQ(read.camera.width, 64);
  EXPECT_EQ(read.camera.height, 48);
  ExpectBitEqual(
      Eigen::Vector4d(read.camera.fx, read.camera.fy, read.camera.cx, read.camera.cy),
      Eigen::Vector4d(written.camera.fx, written.camera.fy, written.camera.cx, written.camera.cy),
      "camera");
  EXPECT_EQ(read.frame_count, kFrames);
  EXPECT_EQ(read.grasp_frame, 9);
  EXPECT_EQ(read.depth_units, "millimetres");
  EXPECT_FALSE(read.has_rgb || read.has_depth || read.has_hand_mask || read.has_object_mask);
  EXPECT_EQ(read.notes, written.notes);
  EXPECT_EQ(read.object_poses, "estimate:foundationpose");
  ASSERT_EQ(read.frames.size(), static_cast<size_t>(kFrames));
  for (int t = 0; t < kFrames; ++t) {
    const DemoFrame& a = read.frames[t];
    const DemoFrame& b = written.frames[t];
    const std::string at = "frame " + std::to_string(t) + " ";
    ExpectBitEqual(a.X_CW.matrix(), b.X_CW.matrix(), at + "X_CW");
    for (int k = 0; k < 21; ++k) ExpectBitEqual(a.keypoints_C[k], b.keypoints_C[k], at + "kp");
    EXPECT_EQ(a.hand_valid, b.hand_valid) << at;
    ASSERT_TRUE(a.X_CO && a.mano) << at;
    ExpectBitEqual(a.X_CO->matrix(), b.X_CO->matrix(), at + "X_CO");
    ExpectBitEqual(a.mano->global_orient, b.mano->global_orient, at + "global_orient");
    for (int j = 0; j < 15; ++j)
      ExpectBitEqual(a.mano->hand_pose[j], b.mano->hand_pose[j], at + "hand_pose");
    ExpectBitEqual(a.mano->betas, b.mano->betas, at + "betas");
    ExpectBitEqual(a.mano->vertices_C, b.mano->vertices_C, at + "vertices_C");
  }
  EXPECT_FALSE(read.frames[1].hand_valid);

  // Deterministic: the same bundle writes the same bytes, demo.json keys in
  // the header's order, frames.npz stored (its .npy headers readable as is).
  WriteDemoBundle(dir.path() / "again", written);
  const std::string json = ReadFile(dir.path() / "b" / "demo.json");
  EXPECT_EQ(json, ReadFile(dir.path() / "again" / "demo.json"));
  EXPECT_EQ(ReadFile(dir.path() / "b" / "frames.npz"),
            ReadFile(dir.path() / "again" / "frames.npz"));
  size_t last = 0;
  for (const char* key : {"\"schema\": 1", "\"instruction\"", "\"prompt\"", "\"camera\": {",
                          "\"width\": 64", "\"cy\"", "\"frame_count\": 12", "\"grasp_frame\": 9",
                          "\"has_object_mask\": false", "\"notes\""}) {
    const size_t at = json.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    EXPECT_GT(at, last) << key;
    last = at;
  }
  EXPECT_NE(ReadFile(dir.path() / "b" / "frames.npz")
                .find("{'descr': '<f8', 'fortran_order': False, 'shape': (12, 778, 3), }"),
            std::string::npos);

  // The arrays are in NumPy's C order: X_CW[t][row][col], keypoints_C[t][k][xyz].
  const std::filesystem::path npz = dir.path() / "b" / "frames.npz";
  const std::vector<double> X_CW = gd::assets::ReadNpzArray(npz, "X_CW").ToDoubles();
  EXPECT_EQ(X_CW[16 * 5 + 4 * 1 + 3], written.frames[5].X_CW.translation().y());
  EXPECT_EQ(X_CW[16 * 5 + 4 * 0 + 1], written.frames[5].X_CW.linear()(0, 1));
  const std::vector<double> keypoints = gd::assets::ReadNpzArray(npz, "keypoints_C").ToDoubles();
  EXPECT_EQ(keypoints[63 * 2 + 3 * 7 + 2], written.frames[2].keypoints_C[7].z());
  const std::vector<double> pose = gd::assets::ReadNpzArray(npz, "mano_hand_pose").ToDoubles();
  EXPECT_EQ(pose[135 * 3 + 9 * 14 + 3 * 2 + 0], written.frames[3].mano->hand_pose[14](2, 0));
  const std::vector<double> vertices = gd::assets::ReadNpzArray(npz, "mano_vertices_C").ToDoubles();
  EXPECT_EQ(vertices[3 * (778 * 4 + 600) + 1], written.frames[4].mano->vertices_C(1, 600));
  EXPECT_EQ(gd::assets::ReadNpzArray(npz, "hand_valid").data.substr(0, 3),
            std::string("\1\0\1", 3));

  // Without the optional arrays, none are written and none come back.
  WriteDemoBundle(dir.path() / "bare", MakeBundle(false, false));
  EXPECT_EQ(gd::assets::ReadNpz(dir.path() / "bare" / "frames.npz").size(), 3u);
  const DemoBundle bare = ReadDemoBundle(dir.path() / "bare");
  EXPECT_FALSE(bare.frames[0].X_CO || bare.frames[0].mano);
}

TEST(DemoBundle, WriteRefusesWhatTheFormatCannotHold) {
  ScratchDir dir("demo_write");
  DemoBundle bundle = MakeBundle();
  bundle.frames[4].X_CO.reset();
  std::string error = InputErrorOf([&] { WriteDemoBundle(dir.path(), bundle); });
  EXPECT_NE(error.find("frames.npz: X_CO: frame 0 has one and frame 4 has none"), std::string::npos)
      << error;
  bundle = MakeBundle(true, false);
  bundle.object_poses = "truth";
  error = InputErrorOf([&] { WriteDemoBundle(dir.path(), bundle); });
  EXPECT_NE(error.find("key 'object_poses': \"truth\" but frames.npz holds no X_CO"),
            std::string::npos)
      << error;
  bundle = MakeBundle();
  bundle.frames.pop_back();
  error = InputErrorOf([&] { WriteDemoBundle(dir.path(), bundle); });
  EXPECT_NE(error.find("frame_count is 12 but the bundle holds 11 frames"), std::string::npos)
      << error;
}

TEST(DemoBundle, ReadNamesTheFileFieldAndFrame) {
  ScratchDir scratch("demo_read");
  int n = 0;
  // A fresh sound bundle, broken by `edit`; returns ReadDemoBundle's error.
  const auto error_after = [&](const std::function<void(const std::filesystem::path&)>& edit) {
    const std::filesystem::path dir = scratch.path() / std::to_string(n++);
    WriteDemoBundle(dir, MakeBundle());
    edit(dir);
    return InputErrorOf([&] { ReadDemoBundle(dir); });
  };
  using Path = const std::filesystem::path&;
  const std::vector<std::pair<std::function<void(Path)>, std::string>> cases = {
      {[](Path d) { ReplaceInJson(d, "\"schema\": 1", "\"schema\": 2"); },
       "demo.json: key 'schema': expected 1, found 2"},
      {[](Path d) { ReplaceInJson(d, "\"task\": \"drink\",", ""); },
       "demo.json: key 'task': missing"},
      {[](Path d) { ReplaceInJson(d, "\"grasp_frame\": 9", "\"grasp_frame\": \"9\""); },
       "demo.json: key 'grasp_frame': expected an integer, found \"9\""},
      {[](Path d) { ReplaceInJson(d, "\"width\": 64", "\"width\": 64.5"); },
       "demo.json: key 'camera.width': expected an integer, found 64.5"},
      {[](Path d) { ReplaceInJson(d, "\"hand_side\": \"right\"", "\"hand_side\": \"both\""); },
       "demo.json: key 'hand_side': expected one of \"left\", \"right\", found \"both\""},
      {[](Path d) { ReplaceInJson(d, "\"notes\"", "\"note\""); },
       "demo.json: key 'note': unknown in schema 1"},
      {[](Path d) {
         ReplaceInJson(d, "\"task\": \"drink\",", "\"task\": \"drink\", \"task\": \"pour\",");
       },
       "demo.json: key 'task' given twice in one object"},
      // X_CO whose source is not said: truth and estimate must not be confused.
      {[](Path d) { ReplaceInJson(d, "\"estimate:foundationpose\"", "\"none\""); },
       "demo.json: key 'object_poses': frames.npz holds X_CO: say whose poses they are"},
      {[](Path d) { ReplaceInJson(d, "\"estimate:foundationpose\"", "\"estimate:\""); },
       "demo.json: key 'object_poses': expected \"none\", \"truth\" or \"estimate:<tool>\", "
       "found \"estimate:\""},
      {[](Path d) { ReplaceInJson(d, "\"frame_count\": 12", "\"frame_count\": 11"); },
       "frames.npz: X_CW: expected shape (T, 4, 4) with T = frame_count = 11, found (12, 4, 4)"},
      {[](Path d) {
         ReplaceArray(d, "keypoints_C",
                      gd::testing::NpyF8("(12, 20, 3)", std::vector<double>(720, 0.5)));
       },
       "frames.npz: keypoints_C: expected shape (T, 21, 3) with T = frame_count = 12, found "
       "(12, 20, 3)"},
      {[](Path d) {
         ReplaceArray(d, "X_CW", gd::testing::Npy("<f4", "(12, 4, 4)", std::string(768, '\0')));
       },
       "frames.npz: X_CW: expected float64 ('<f8'), found '<f4'"},
      {[](Path d) {
         std::vector<uint8_t> flags(kFrames, 1);
         flags[5] = 2;
         ReplaceArray(d, "hand_valid", gd::assets::EncodeNpy("|u1", {kFrames}, flags.data()));
       },
       "frames.npz: hand_valid: frame 5: expected 0 or 1, found 2"},
      {[](Path d) { ReplaceArray(d, "mano_betas", ""); }, "frames.npz: member 'mano_betas.npy'"},
  };
  for (const auto& [edit, expected] : cases) {
    const std::string error = error_after(edit);
    EXPECT_NE(error.find(expected), std::string::npos) << "expected: " << expected << "\n"
                                                       << "found: " << error;
  }
  // All MANO arrays or none.
  const std::filesystem::path dir = scratch.path() / "partial_mano";
  WriteDemoBundle(dir, MakeBundle());
  std::vector<std::pair<std::string, std::string>> members;
  for (const auto& [name, array] : gd::assets::ReadNpz(dir / "frames.npz")) {
    if (name != "mano_betas" && name != "mano_hand_pose")
      members.emplace_back(name,
                           gd::assets::EncodeNpy(array.dtype, array.shape, array.data.data()));
  }
  gd::assets::WriteNpz(dir / "frames.npz", members, false);
  const std::string error = InputErrorOf([&] { ReadDemoBundle(dir); });
  EXPECT_NE(error.find("frames.npz: the MANO arrays are all or none: found mano_global_orient, "
                       "mano_vertices_C, missing mano_hand_pose, mano_betas"),
            std::string::npos)
      << error;
}

TEST(CheckDemoBundle, SoundBundlesHaveNoProblems) {
  ScratchDir dir("demo_sound");
  // A frame where the hand was not found may hold anything.
  DemoBundle bundle = MakeBundle();
  bundle.frames[1].X_CW.matrix().setZero();
  bundle.frames[1].keypoints_C[0] = Eigen::Vector3d::Constant(std::nan(""));
  WriteSoundBundle(dir.path() / "png", bundle);
  EXPECT_EQ(CheckDemoBundle(dir.path() / "png").problems, std::vector<std::string>{});

  // Depth as Video-Depth-Anything's float32 T×H×W array instead of PNGs.
  DemoBundle npz = MakeBundle(false, true);
  npz.has_depth = true;
  npz.depth_units = "relative-disparity";
  WriteDemoBundle(dir.path() / "npz", npz);
  const std::vector<float> depths(kFrames * 48 * 64, 0.5f);
  gd::assets::WriteNpz(dir.path() / "npz" / "depth.npz",
                       {{"depths", gd::assets::EncodeNpy("<f4", {kFrames, 48, 64}, depths.data())}},
                       true);
  EXPECT_TRUE(CheckDemoBundle(dir.path() / "npz").ok());
  gd::assets::WriteNpz(dir.path() / "npz" / "depth.npz",
                       {{"depths", gd::assets::EncodeNpy("<f4", {kFrames, 64, 48}, depths.data())}},
                       true);
  EXPECT_EQ(CheckDemoBundle(dir.path() / "npz").problems,
            std::vector<std::string>{(dir.path() / "npz" / "depth.npz").string() +
                                     ": depths: expected float32 ('<f4') of shape (T, H, W) = "
                                     "(12, 48, 64), found '<f4' (12, 64, 48)"});
}

TEST(CheckDemoBundle, ReportsEveryProblemWithItsLocation) {
  ScratchDir scratch("demo_broken");
  const std::filesystem::path dir = scratch.path() / "mug";
  DemoBundle bundle = MakeBundle();
  bundle.grasp_frame = kFrames;
  bundle.frames[3].X_CW.linear() *= 1.01;
  bundle.frames[5].keypoints_C[0].x() += 0.002;
  bundle.frames[6].X_CO->matrix()(3, 2) = 0.5;
  bundle.frames[8].mano->hand_pose[4].col(0) *= -1;
  bundle.frames[9].mano->betas[2] = std::numeric_limits<double>::infinity();
  WriteSoundBundle(dir, bundle);
  std::filesystem::remove(DemoImagePath(dir, DemoImage::kRgb, 7));
  WriteFile(DemoImagePath(dir, DemoImage::kRgb, 1), "GIF89a, not a PNG at all");
  WriteFile(DemoImagePath(dir, DemoImage::kRgb, 10), PngHead(640, 480, 8, 2));
  WriteFile(DemoImagePath(dir, DemoImage::kDepth, 2), PngHead(64, 48, 8, 0));
  WriteFile(DemoImagePath(dir, DemoImage::kHandMask, 0), PngHead(64, 48, 8, 6));
  std::filesystem::remove_all(dir / "object_mask");

  const std::string d = dir.string() + "/";
  const std::vector<std::string> expected = {
      d + "demo.json: grasp_frame: 12 is outside [0, 12), the frames",
      d + "frames.npz: X_CW: frame 3: rotation not orthonormal (max |R^T R - I| = 0.0201, "
          "tolerance 1e-06)",
      d + "frames.npz: keypoints_C: frame 5: the wrist keypoint (index 0) is 2 mm from X_CW's "
          "origin (tolerance 1 mm)",
      d + "frames.npz: X_CO: frame 6: bottom row is [0, 0, 0.5, 1], expected [0, 0, 0, 1]",
      d + "frames.npz: mano_hand_pose: frame 8: joint 4: rotation is a reflection (det = -1)",
      d + "frames.npz: mano_betas: frame 9: non-finite value",
      d + "rgb/00001.png: not a PNG (no PNG signature)",
      d + "rgb/00007.png: missing",
      d + "rgb/00010.png: 640×480 pixels, expected the camera's 64×48",
      d + "depth/00002.png: 8-bit grey (colour type 0) PNG, expected 16-bit grey (colour type 0)",
      d + "hand_mask/00000.png: 8-bit RGBA (colour type 6) PNG, expected 8-bit grey (colour "
          "type 0)",
      d + "object_mask: missing, but demo.json says has_object_mask true",
  };
  EXPECT_EQ(CheckDemoBundle(dir).problems, expected);
}

TEST(CheckDemoBundle, AReadErrorIsTheOneProblem) {
  ScratchDir scratch("demo_unreadable");
  const std::filesystem::path dir = scratch.path() / "mug";
  WriteSoundBundle(dir);
  ReplaceArray(dir, "keypoints_C",
               gd::testing::NpyF8("(12, 20, 3)", std::vector<double>(720, 0.5)));
  std::filesystem::remove(DemoImagePath(dir, DemoImage::kRgb, 7));
  EXPECT_EQ(CheckDemoBundle(dir).problems,
            std::vector<std::string>{(dir / "frames.npz").string() +
                                     ": keypoints_C: expected shape (T, 21, 3) with T = "
                                     "frame_count = 12, found (12, 20, 3)"});
  std::filesystem::remove(dir / "demo.json");
  EXPECT_EQ(CheckDemoBundle(dir).problems,
            std::vector<std::string>{(dir / "demo.json").string() + ": cannot read"});
  EXPECT_EQ(DemoImagePath("b", DemoImage::kObjectMask, 42),
            std::filesystem::path("b/object_mask/00042.png"));
}

}  // namespace

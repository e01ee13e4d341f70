#include "assets/demo_bundle.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>
#include <variant>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/npy.h"
#include "assets/npz.h"

namespace gd::assets {
namespace {

// frames.npz holds doubles as "<f8", copied straight from memory.
static_assert(std::endian::native == std::endian::little);

constexpr char kJsonName[] = "demo.json";
constexpr char kFramesName[] = "frames.npz";
constexpr char kDepthNpzName[] = "depth.npz";
constexpr double kRotationTolerance = 1e-6;
constexpr double kWristTolerance = 1e-3;  // metres

const char* const kManoKeys[] = {"mano_global_orient", "mano_hand_pose", "mano_betas",
                                 "mano_vertices_C"};

const char* FolderOf(DemoImage image) {
  switch (image) {
    case DemoImage::kRgb:
      return "rgb";
    case DemoImage::kDepth:
      return "depth";
    case DemoImage::kHandMask:
      return "hand_mask";
    case DemoImage::kObjectMask:
      return "object_mask";
  }
  return "";
}

// ---- demo.json -------------------------------------------------------------

// Typed access to one JSON object's keys; messages name the file and the key
// path ("camera.fx").
class JsonFields {
 public:
  JsonFields(const std::filesystem::path& file, const nlohmann::json& object, std::string prefix)
      : file_(file), object_(object), prefix_(std::move(prefix)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    throw InputError(fmt::format("{}: key '{}{}': {}", file_.string(), prefix_, key, message));
  }

  void RejectUnknown(const std::set<std::string>& known) const {
    for (const auto& [key, value] : object_.items()) {
      if (!known.count(key)) Fail(key, "unknown in schema 1");
    }
  }

  const nlohmann::json& Get(const std::string& key) const {
    const auto it = object_.find(key);
    if (it == object_.end()) Fail(key, "missing");
    return *it;
  }
  std::string String(const std::string& key) const {
    const nlohmann::json& value = Get(key);
    if (!value.is_string()) Fail(key, "expected a string, found " + value.dump());
    return value.get<std::string>();
  }
  int Int(const std::string& key) const {
    const nlohmann::json& value = Get(key);
    constexpr int64_t kMin = std::numeric_limits<int>::min(),
                      kMax = std::numeric_limits<int>::max();
    const bool in_range = value.is_number_unsigned()
                              ? value.get<uint64_t>() <= static_cast<uint64_t>(kMax)
                              : value.is_number_integer() && value.get<int64_t>() >= kMin &&
                                    value.get<int64_t>() <= kMax;
    if (!in_range) Fail(key, "expected an integer, found " + value.dump());
    return value.get<int>();
  }
  double Number(const std::string& key) const {
    const nlohmann::json& value = Get(key);
    if (!value.is_number()) Fail(key, "expected a number, found " + value.dump());
    return value.get<double>();
  }
  bool Bool(const std::string& key) const {
    const nlohmann::json& value = Get(key);
    if (!value.is_boolean()) Fail(key, "expected true or false, found " + value.dump());
    return value.get<bool>();
  }
  std::string OneOf(const std::string& key, const std::set<std::string>& allowed) const {
    std::string value = String(key);
    if (!allowed.count(value)) {
      std::string names;
      for (const std::string& name : allowed)
        names += (names.empty() ? "\"" : ", \"") + name + "\"";
      Fail(key, fmt::format("expected one of {}, found \"{}\"", names, value));
    }
    return value;
  }

 private:
  const std::filesystem::path& file_;
  const nlohmann::json& object_;
  std::string prefix_;
};

// "" when `value` is one of object_poses' forms, else what was expected.
std::string ObjectPosesProblem(const std::string& value) {
  if (value == "none" || value == "truth") return "";
  if (value.rfind("estimate:", 0) == 0 && value.size() > 9) return "";
  return fmt::format("expected \"none\", \"truth\" or \"estimate:<tool>\", found \"{}\"", value);
}

// X_CO is there exactly when demo.json says whose poses they are.
void CheckObjectPoses(const std::filesystem::path& dir, const DemoBundle& bundle) {
  const bool has_poses = !bundle.frames.empty() && bundle.frames.front().X_CO.has_value();
  if (has_poses == (bundle.object_poses != "none")) return;
  throw InputError(fmt::format(
      "{}: key 'object_poses': {}", (dir / kJsonName).string(),
      has_poses ? "frames.npz holds X_CO: say whose poses they are (\"truth\" or "
                  "\"estimate:<tool>\"), found \"none\""
                : fmt::format("\"{}\" but frames.npz holds no X_CO", bundle.object_poses)));
}

void ReadJson(const std::filesystem::path& file, DemoBundle& bundle) {
  const nlohmann::json j = ReadJsonFile(file);
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", file.string()));
  const JsonFields top(file, j, "");
  const nlohmann::json& schema = top.Get("schema");
  if (!schema.is_number_integer() || schema != 1)
    top.Fail("schema", "expected 1, found " + schema.dump());
  top.RejectUnknown({"schema", "instruction", "task", "object", "part", "generator", "prompt",
                     "hand_side", "camera", "frame_count", "grasp_frame", "depth_units", "has_rgb",
                     "has_depth", "has_hand_mask", "has_object_mask", "object_poses", "notes"});
  bundle.schema = 1;
  bundle.instruction = top.String("instruction");
  bundle.task = top.String("task");
  bundle.object = top.String("object");
  bundle.part = top.String("part");
  bundle.generator = top.String("generator");
  bundle.prompt = top.String("prompt");
  bundle.hand_side = top.OneOf("hand_side", {"right", "left"});
  const nlohmann::json& camera = top.Get("camera");
  if (!camera.is_object()) top.Fail("camera", "expected an object, found " + camera.dump());
  const JsonFields intrinsics(file, camera, "camera.");
  intrinsics.RejectUnknown({"width", "height", "fx", "fy", "cx", "cy"});
  bundle.camera.width = intrinsics.Int("width");
  bundle.camera.height = intrinsics.Int("height");
  bundle.camera.fx = intrinsics.Number("fx");
  bundle.camera.fy = intrinsics.Number("fy");
  bundle.camera.cx = intrinsics.Number("cx");
  bundle.camera.cy = intrinsics.Number("cy");
  bundle.frame_count = top.Int("frame_count");
  if (bundle.frame_count < 1) {
    top.Fail("frame_count", fmt::format("expected at least 1, found {}", bundle.frame_count));
  }
  bundle.grasp_frame = top.Int("grasp_frame");
  bundle.depth_units = top.OneOf("depth_units", {"metres", "millimetres", "relative-disparity"});
  bundle.has_rgb = top.Bool("has_rgb");
  bundle.has_depth = top.Bool("has_depth");
  bundle.has_hand_mask = top.Bool("has_hand_mask");
  bundle.has_object_mask = top.Bool("has_object_mask");
  if (j.contains("object_poses")) {
    bundle.object_poses = top.String("object_poses");
    if (const std::string why = ObjectPosesProblem(bundle.object_poses); !why.empty())
      top.Fail("object_poses", why);
  }
  bundle.notes = top.String("notes");
}

void WriteJson(const std::filesystem::path& file, const DemoBundle& bundle) {
  // ordered_json keeps the keys in this, the header's, order.
  nlohmann::ordered_json j;
  j["schema"] = 1;
  j["instruction"] = bundle.instruction;
  j["task"] = bundle.task;
  j["object"] = bundle.object;
  j["part"] = bundle.part;
  j["generator"] = bundle.generator;
  j["prompt"] = bundle.prompt;
  j["hand_side"] = bundle.hand_side;
  nlohmann::ordered_json& camera = j["camera"];
  camera["width"] = bundle.camera.width;
  camera["height"] = bundle.camera.height;
  camera["fx"] = bundle.camera.fx;
  camera["fy"] = bundle.camera.fy;
  camera["cx"] = bundle.camera.cx;
  camera["cy"] = bundle.camera.cy;
  j["frame_count"] = bundle.frame_count;
  j["grasp_frame"] = bundle.grasp_frame;
  j["depth_units"] = bundle.depth_units;
  j["has_rgb"] = bundle.has_rgb;
  j["has_depth"] = bundle.has_depth;
  j["has_hand_mask"] = bundle.has_hand_mask;
  j["has_object_mask"] = bundle.has_object_mask;
  j["object_poses"] = bundle.object_poses;
  j["notes"] = bundle.notes;
  std::ofstream out(file, std::ios::binary);
  out << j.dump(2) << "\n";
  out.close();
  if (!out) throw InputError(fmt::format("{}: cannot write", file.string()));
}

// ---- frames.npz ------------------------------------------------------------

// Row-major (C-order) copies between Eigen's column-major matrices and the
// flat arrays; a column vector's entries go in order.
template <typename Matrix>
void AppendRowMajor(const Matrix& m, std::vector<double>& out) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) out.push_back(m(r, c));
}
template <typename Matrix>
void FillRowMajor(const double* in, Matrix& m) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) m(r, c) = *in++;
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  return NdArray{"<f8", shape, false, {}, {}}.ShapeString();
}

// Whether every frame has the optional value; throws when only some do.
bool AllOrNone(const std::filesystem::path& file, const char* field, const DemoBundle& bundle,
               const std::function<bool(const DemoFrame&)>& has) {
  const bool first = has(bundle.frames[0]);
  for (size_t t = 1; t < bundle.frames.size(); ++t) {
    if (has(bundle.frames[t]) != first) {
      throw InputError(fmt::format(
          "{}: {}: frame 0 {} one and frame {} {}; an optional array is in every frame or none",
          file.string(), field, first ? "has" : "has none", t, first ? "has none" : "has"));
    }
  }
  return first;
}

void WriteFrames(const std::filesystem::path& file, const DemoBundle& bundle) {
  const int64_t t_count = bundle.frame_count;
  const bool has_object =
      AllOrNone(file, "X_CO", bundle, [](const DemoFrame& f) { return f.X_CO.has_value(); });
  const bool has_mano =
      AllOrNone(file, "mano_*", bundle, [](const DemoFrame& f) { return f.mano.has_value(); });
  std::vector<double> X_CW, keypoints_C, X_CO, global_orient, hand_pose, betas, vertices_C;
  std::vector<uint8_t> hand_valid;
  for (const DemoFrame& frame : bundle.frames) {
    AppendRowMajor(frame.X_CW.matrix(), X_CW);
    for (const Eigen::Vector3d& p_C : frame.keypoints_C) AppendRowMajor(p_C, keypoints_C);
    hand_valid.push_back(frame.hand_valid ? 1 : 0);
    if (has_object) AppendRowMajor(frame.X_CO->matrix(), X_CO);
    if (has_mano) {
      AppendRowMajor(frame.mano->global_orient, global_orient);
      for (const Eigen::Matrix3d& R : frame.mano->hand_pose) AppendRowMajor(R, hand_pose);
      AppendRowMajor(frame.mano->betas, betas);
      AppendRowMajor(frame.mano->vertices_C.transpose(), vertices_C);
    }
  }
  std::vector<std::pair<std::string, std::string>> members = {
      {"X_CW", EncodeNpy("<f8", {t_count, 4, 4}, X_CW.data())},
      {"keypoints_C", EncodeNpy("<f8", {t_count, 21, 3}, keypoints_C.data())},
      {"hand_valid", EncodeNpy("|u1", {t_count}, hand_valid.data())}};
  if (has_object) members.emplace_back("X_CO", EncodeNpy("<f8", {t_count, 4, 4}, X_CO.data()));
  if (has_mano) {
    members.emplace_back("mano_global_orient",
                         EncodeNpy("<f8", {t_count, 3, 3}, global_orient.data()));
    members.emplace_back("mano_hand_pose", EncodeNpy("<f8", {t_count, 15, 3, 3}, hand_pose.data()));
    members.emplace_back("mano_betas", EncodeNpy("<f8", {t_count, 10}, betas.data()));
    members.emplace_back("mano_vertices_C", EncodeNpy("<f8", {t_count, 778, 3}, vertices_C.data()));
  }
  WriteNpz(file, members, /*compress=*/false);
}

// The arrays of frames.npz, checked for dtype and shape as they are taken.
class FrameArrays {
 public:
  FrameArrays(const std::filesystem::path& file, int frame_count)
      : file_(file), frame_count_(frame_count), arrays_(ReadNpz(file)) {
    std::set<std::string> known = {"X_CW", "keypoints_C", "hand_valid", "X_CO"};
    known.insert(std::begin(kManoKeys), std::end(kManoKeys));
    for (const auto& [key, array] : arrays_) {
      if (!known.count(key)) {
        throw InputError(fmt::format(
            "{}: unexpected array '{}' (a bundle's are X_CW, keypoints_C, hand_valid, X_CO and "
            "mano_*)",
            file_.string(), key));
      }
    }
  }

  bool Has(const std::string& key) const { return arrays_.count(key) > 0; }

  // Values in C order of a float64 array of shape (T, tail...).
  std::vector<double> Doubles(const std::string& key, const std::vector<int64_t>& tail) const {
    const NdArray& array = Checked(key, tail);
    if (array.dtype != "<f8" && array.dtype != ">f8") {
      throw InputError(fmt::format("{}: {}: expected float64 ('<f8'), found '{}'", file_.string(),
                                   key, array.dtype));
    }
    return array.ToDoubles();
  }

  // hand_valid: uint8 (or NumPy bool) of shape (T,), each 0 or 1.
  std::vector<bool> Flags(const std::string& key) const {
    const NdArray& array = Checked(key, {});
    if (array.dtype != "|u1" && array.dtype != "|b1") {
      throw InputError(fmt::format("{}: {}: expected uint8 ('|u1'), found '{}'", file_.string(),
                                   key, array.dtype));
    }
    std::vector<bool> flags;
    for (int t = 0; t < frame_count_; ++t) {
      const auto value = static_cast<unsigned char>(array.data[t]);
      if (value > 1) {
        throw InputError(fmt::format("{}: {}: frame {}: expected 0 or 1, found {}", file_.string(),
                                     key, t, value));
      }
      flags.push_back(value == 1);
    }
    return flags;
  }

 private:
  const NdArray& Checked(const std::string& key, const std::vector<int64_t>& tail) const {
    const auto it = arrays_.find(key);
    if (it == arrays_.end()) throw InputError(fmt::format("{}: {}: missing", file_.string(), key));
    std::vector<int64_t> expected = {frame_count_};
    expected.insert(expected.end(), tail.begin(), tail.end());
    if (it->second.shape != expected) {
      std::string pattern = "(T";
      for (int64_t dim : tail) pattern += fmt::format(", {}", dim);
      pattern += tail.empty() ? ",)" : ")";
      throw InputError(fmt::format("{}: {}: expected shape {} with T = frame_count = {}, found {}",
                                   file_.string(), key, pattern, frame_count_,
                                   ShapeText(it->second.shape)));
    }
    return it->second;
  }

  const std::filesystem::path& file_;
  int frame_count_;
  std::map<std::string, NdArray> arrays_;
};

void ReadFrames(const std::filesystem::path& file, DemoBundle& bundle) {
  const FrameArrays arrays(file, bundle.frame_count);
  const std::vector<double> X_CW = arrays.Doubles("X_CW", {4, 4});
  const std::vector<double> keypoints_C = arrays.Doubles("keypoints_C", {21, 3});
  const std::vector<bool> hand_valid = arrays.Flags("hand_valid");
  std::vector<double> X_CO;
  if (arrays.Has("X_CO")) X_CO = arrays.Doubles("X_CO", {4, 4});
  std::string present, missing;
  for (const char* key : kManoKeys) {
    std::string& list = arrays.Has(key) ? present : missing;
    list += (list.empty() ? "" : ", ") + std::string(key);
  }
  if (!present.empty() && !missing.empty()) {
    throw InputError(fmt::format("{}: the MANO arrays are all or none: found {}, missing {}",
                                 file.string(), present, missing));
  }
  const bool has_mano = missing.empty();
  std::vector<double> global_orient, hand_pose, betas, vertices_C;
  if (has_mano) {
    global_orient = arrays.Doubles("mano_global_orient", {3, 3});
    hand_pose = arrays.Doubles("mano_hand_pose", {15, 3, 3});
    betas = arrays.Doubles("mano_betas", {10});
    vertices_C = arrays.Doubles("mano_vertices_C", {778, 3});
  }

  bundle.frames.assign(bundle.frame_count, DemoFrame{});
  for (int t = 0; t < bundle.frame_count; ++t) {
    DemoFrame& frame = bundle.frames[t];
    FillRowMajor(&X_CW[16 * t], frame.X_CW.matrix());
    for (int k = 0; k < 21; ++k) FillRowMajor(&keypoints_C[63 * t + 3 * k], frame.keypoints_C[k]);
    frame.hand_valid = hand_valid[t];
    if (!X_CO.empty()) {
      frame.X_CO = Eigen::Isometry3d::Identity();
      FillRowMajor(&X_CO[16 * t], frame.X_CO->matrix());
    }
    if (has_mano) {
      DemoFrame::Mano& mano = frame.mano.emplace();
      FillRowMajor(&global_orient[9 * t], mano.global_orient);
      for (int j = 0; j < 15; ++j) FillRowMajor(&hand_pose[135 * t + 9 * j], mano.hand_pose[j]);
      FillRowMajor(&betas[10 * t], mano.betas);
      auto vertices_rows = mano.vertices_C.transpose();  // one row per vertex, as stored
      FillRowMajor(&vertices_C[778 * 3 * t], vertices_rows);
    }
  }
}

// ---- checks ----------------------------------------------------------------

// Why R is not a proper rotation, or "" when it is one within tolerance.
std::string RotationProblem(const Eigen::Matrix3d& R) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > kRotationTolerance) {
    return fmt::format("rotation not orthonormal (max |R^T R - I| = {:.3g}, tolerance {:g})", error,
                       kRotationTolerance);
  }
  if (R.determinant() < 0) {
    return fmt::format("rotation is a reflection (det = {:.6g})", R.determinant());
  }
  return "";
}

// Why a 4×4 pose is not rigid, or "".
std::string PoseProblem(const Eigen::Matrix4d& X) {
  if (!X.allFinite()) return "non-finite value";
  if (X.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    return fmt::format("bottom row is [{}, {}, {}, {}], expected [0, 0, 0, 1]", X(3, 0), X(3, 1),
                       X(3, 2), X(3, 3));
  }
  return RotationProblem(X.topLeftCorner<3, 3>());
}

struct PngHeader {
  int width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
};

// The IHDR fields of a PNG, read from its first 29 bytes (signature, then
// the IHDR chunk, which the format puts first); the CRC is not checked.
// Returns the problem instead when there is one.
std::variant<PngHeader, std::string> ReadPngHeader(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string("cannot read");
  unsigned char bytes[29] = {};
  in.read(reinterpret_cast<char*>(bytes), sizeof(bytes));
  constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() < 8 || !std::equal(kSignature, kSignature + 8, bytes)) {
    return std::string("not a PNG (no PNG signature)");
  }
  if (in.gcount() < static_cast<std::streamsize>(sizeof(bytes))) {
    return std::string("truncated PNG (no complete IHDR chunk)");
  }
  const auto u32 = [&](int at) {
    return static_cast<uint32_t>(bytes[at]) << 24 | static_cast<uint32_t>(bytes[at + 1]) << 16 |
           static_cast<uint32_t>(bytes[at + 2]) << 8 | bytes[at + 3];
  };
  if (u32(8) != 13 || std::string(bytes + 12, bytes + 16) != "IHDR") {
    return std::string("malformed PNG (the first chunk is not a 13-byte IHDR)");
  }
  if (u32(16) > static_cast<uint32_t>(std::numeric_limits<int>::max()) ||
      u32(20) > static_cast<uint32_t>(std::numeric_limits<int>::max())) {
    return std::string("malformed PNG (IHDR size out of range)");
  }
  return PngHeader{static_cast<int>(u32(16)), static_cast<int>(u32(20)), bytes[24], bytes[25]};
}

std::string PngTypeName(int bit_depth, int colour_type) {
  static const std::map<int, const char*> kNames = {
      {0, "grey"}, {2, "RGB"}, {3, "palette"}, {4, "grey+alpha"}, {6, "RGBA"}};
  const auto it = kNames.find(colour_type);
  return fmt::format("{}-bit {} (colour type {})", bit_depth,
                     it == kNames.end() ? "unknown" : it->second, colour_type);
}

class Checker {
 public:
  Checker(const std::filesystem::path& dir, const DemoBundle& bundle, std::vector<std::string>& out)
      : dir_(dir), bundle_(bundle), out_(out) {}

  void Run() {
    CheckJson();
    CheckFrames();
    CheckImages(DemoImage::kRgb, bundle_.has_rgb, 8, 2, "has_rgb");
    if (bundle_.has_depth) {
      std::error_code ec;
      if (std::filesystem::exists(dir_ / kDepthNpzName, ec)) {
        CheckDepthNpz();
      } else {
        CheckImages(DemoImage::kDepth, true, 16, 0, "has_depth");
      }
    }
    CheckImages(DemoImage::kHandMask, bundle_.has_hand_mask, 8, 0, "has_hand_mask");
    CheckImages(DemoImage::kObjectMask, bundle_.has_object_mask, 8, 0, "has_object_mask");
  }

 private:
  template <typename... Args>
  void Add(fmt::format_string<Args...> format, Args&&... args) {
    out_.push_back(fmt::format(format, std::forward<Args>(args)...));
  }

  void CheckJson() {
    const std::string json = (dir_ / kJsonName).string();
    const CameraIntrinsics& camera = bundle_.camera;
    // A recording without images may not know its camera: all zero says so.
    const bool images =
        bundle_.has_rgb || bundle_.has_depth || bundle_.has_hand_mask || bundle_.has_object_mask;
    const bool unknown = camera.width == 0 && camera.height == 0 && camera.fx == 0 &&
                         camera.fy == 0 && camera.cx == 0 && camera.cy == 0;
    if (!unknown || images) {
      if (camera.width < 1 || camera.height < 1) {
        Add("{}: camera: width and height must be positive, found {}×{}", json, camera.width,
            camera.height);
      }
      if (!(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.fx) ||
          !std::isfinite(camera.fy) || !std::isfinite(camera.cx) || !std::isfinite(camera.cy)) {
        Add("{}: camera: fx and fy must be positive and cx, cy finite, found fx {}, fy {}, cx "
            "{}, cy {}",
            json, camera.fx, camera.fy, camera.cx, camera.cy);
      }
    }
    if (bundle_.grasp_frame < 0 || bundle_.grasp_frame >= bundle_.frame_count) {
      Add("{}: grasp_frame: {} is outside [0, {}), the frames", json, bundle_.grasp_frame,
          bundle_.frame_count);
    }
  }

  // Field by field, then frame by frame. Frames without a hand carry
  // whatever the estimator left there, so their hand values go unchecked.
  void CheckFrames() {
    const std::string npz = (dir_ / kFramesName).string();
    const std::vector<DemoFrame>& frames = bundle_.frames;
    for (size_t t = 0; t < frames.size(); ++t) {
      if (!frames[t].hand_valid) continue;
      const std::string problem = PoseProblem(frames[t].X_CW.matrix());
      if (!problem.empty()) Add("{}: X_CW: frame {}: {}", npz, t, problem);
    }
    for (size_t t = 0; t < frames.size(); ++t) {
      if (!frames[t].hand_valid) continue;
      const auto& keypoints_C = frames[t].keypoints_C;
      if (!std::all_of(keypoints_C.begin(), keypoints_C.end(),
                       [](const Eigen::Vector3d& p_C) { return p_C.allFinite(); })) {
        Add("{}: keypoints_C: frame {}: non-finite value", npz, t);
        continue;
      }
      const double offset = (keypoints_C[0] - frames[t].X_CW.translation()).norm();
      if (offset > kWristTolerance) {
        Add("{}: keypoints_C: frame {}: the wrist keypoint (index 0) is {:.3g} mm from X_CW's "
            "origin (tolerance {:g} mm)",
            npz, t, offset * 1e3, kWristTolerance * 1e3);
      }
    }
    for (size_t t = 0; t < frames.size(); ++t) {
      if (!frames[t].X_CO) continue;
      const std::string problem = PoseProblem(frames[t].X_CO->matrix());
      if (!problem.empty()) Add("{}: X_CO: frame {}: {}", npz, t, problem);
    }
    const auto mano_frames = [&](const std::function<void(size_t, const DemoFrame::Mano&)>& f) {
      for (size_t t = 0; t < frames.size(); ++t) {
        if (frames[t].hand_valid && frames[t].mano) f(t, *frames[t].mano);
      }
    };
    const auto rotation = [&](const Eigen::Matrix3d& R) {
      return R.allFinite() ? RotationProblem(R) : std::string("non-finite value");
    };
    mano_frames([&](size_t t, const DemoFrame::Mano& mano) {
      const std::string problem = rotation(mano.global_orient);
      if (!problem.empty()) Add("{}: mano_global_orient: frame {}: {}", npz, t, problem);
    });
    mano_frames([&](size_t t, const DemoFrame::Mano& mano) {
      for (size_t j = 0; j < mano.hand_pose.size(); ++j) {
        const std::string problem = rotation(mano.hand_pose[j]);
        if (!problem.empty()) Add("{}: mano_hand_pose: frame {}: joint {}: {}", npz, t, j, problem);
      }
    });
    mano_frames([&](size_t t, const DemoFrame::Mano& mano) {
      if (!mano.betas.allFinite()) Add("{}: mano_betas: frame {}: non-finite value", npz, t);
    });
    mano_frames([&](size_t t, const DemoFrame::Mano& mano) {
      if (!mano.vertices_C.allFinite())
        Add("{}: mano_vertices_C: frame {}: non-finite value", npz, t);
    });
  }

  void CheckImages(DemoImage image, bool flagged, int bit_depth, int colour_type,
                   const char* flag) {
    if (!flagged) return;
    const std::filesystem::path folder = dir_ / FolderOf(image);
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) {
      Add("{}: missing, but demo.json says {} true", folder.string(), flag);
      return;
    }
    const CameraIntrinsics& camera = bundle_.camera;
    for (int t = 0; t < bundle_.frame_count; ++t) {
      const std::filesystem::path path = DemoImagePath(dir_, image, t);
      if (!std::filesystem::exists(path, ec)) {
        Add("{}: missing", path.string());
        continue;
      }
      const auto header = ReadPngHeader(path);
      if (const auto* problem = std::get_if<std::string>(&header)) {
        Add("{}: {}", path.string(), *problem);
        continue;
      }
      const PngHeader& png = std::get<PngHeader>(header);
      if (png.bit_depth != bit_depth || png.colour_type != colour_type) {
        Add("{}: {} PNG, expected {}", path.string(), PngTypeName(png.bit_depth, png.colour_type),
            PngTypeName(bit_depth, colour_type));
      }
      if (png.width != camera.width || png.height != camera.height) {
        Add("{}: {}×{} pixels, expected the camera's {}×{}", path.string(), png.width, png.height,
            camera.width, camera.height);
      }
    }
  }

  void CheckDepthNpz() {
    const std::filesystem::path path = dir_ / kDepthNpzName;
    NdArray depths;
    try {
      depths = ReadNpzArray(path, "depths");
    } catch (const InputError& e) {
      out_.push_back(e.what());
      return;
    }
    const std::vector<int64_t> expected = {bundle_.frame_count, bundle_.camera.height,
                                           bundle_.camera.width};
    if (depths.dtype != "<f4" || depths.shape != expected) {
      Add("{}: depths: expected float32 ('<f4') of shape (T, H, W) = {}, found '{}' {}",
          path.string(), ShapeText(expected), depths.dtype, depths.ShapeString());
    }
  }

  const std::filesystem::path& dir_;
  const DemoBundle& bundle_;
  std::vector<std::string>& out_;
};

}  // namespace

std::filesystem::path DemoImagePath(const std::filesystem::path& dir, DemoImage image, int frame) {
  return dir / FolderOf(image) / fmt::format("{:05d}.png", frame);
}

void WriteDemoBundle(const std::filesystem::path& dir, const DemoBundle& bundle) {
  if (bundle.schema != 1) {
    throw InputError(fmt::format("{}: schema {}: only schema 1 is written",
                                 (dir / kJsonName).string(), bundle.schema));
  }
  if (bundle.frame_count < 1 || bundle.frames.size() != static_cast<size_t>(bundle.frame_count)) {
    throw InputError(fmt::format("{}: frame_count is {} but the bundle holds {} frames",
                                 (dir / kFramesName).string(), bundle.frame_count,
                                 bundle.frames.size()));
  }
  if (const std::string why = ObjectPosesProblem(bundle.object_poses); !why.empty())
    throw InputError(fmt::format("{}: key 'object_poses': {}", (dir / kJsonName).string(), why));
  CheckObjectPoses(dir, bundle);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
  WriteFrames(dir / kFramesName, bundle);
  WriteJson(dir / kJsonName, bundle);
}

DemoBundle ReadDemoBundle(const std::filesystem::path& dir) {
  DemoBundle bundle;
  ReadJson(dir / kJsonName, bundle);
  ReadFrames(dir / kFramesName, bundle);
  CheckObjectPoses(dir, bundle);
  return bundle;
}

DemoCheckResult CheckDemoBundle(const std::filesystem::path& dir) {
  DemoCheckResult result;
  DemoBundle bundle;
  try {
    bundle = ReadDemoBundle(dir);
  } catch (const InputError& e) {
    result.problems.push_back(e.what());
    return result;
  }
  Checker(dir, bundle, result.problems).Run();
  return result;
}

}  // namespace gd::assets

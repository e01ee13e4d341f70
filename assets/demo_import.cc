#include "assets/demo_import.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/demo_bundle.h"
#include "assets/error.h"
#include "assets/npy.h"
#include "assets/npz.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

// HaMeR's crop camera: FOCAL_LENGTH and MODEL.IMAGE_SIZE of its config.
constexpr double kHamerFocal = 5000;
constexpr double kHamerCropSize = 256;
// Agreement between float32 copies of one quantity (pred_cam vs pred_cam_t).
constexpr double kFloat32Tolerance = 1e-4;

bool Close(double a, double b) {
  return std::abs(a - b) <= kFloat32Tolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  NdArray array;
  array.shape = shape;
  return array.ShapeString();
}

// Batch dimensions (HaMeR's B = 1) and singleton axes such as global_orient's
// joint axis come and go with how the user dumped the tensors, so shapes are
// compared without their leading 1s.
std::vector<int64_t> WithoutLeadingOnes(std::vector<int64_t> shape) {
  const auto first = std::find_if(shape.begin(), shape.end(), [](int64_t n) { return n != 1; });
  shape.erase(shape.begin(), first);
  return shape;
}

// The values under `key`, or nullopt when the archive has none. Float
// dtypes always; integers and bools too when `integers_ok`.
std::optional<std::vector<double>> FindValues(const std::map<std::string, NdArray>& arrays,
                                              const fs::path& file, const std::string& key,
                                              const std::vector<int64_t>& shape,
                                              bool integers_ok = false) {
  const auto it = arrays.find(key);
  if (it == arrays.end()) return std::nullopt;
  const NdArray& array = it->second;
  const char kind = array.dtype.size() > 1 ? array.dtype[1] : '?';
  const bool is_float = kind == 'f' && (array.ItemSize() == 4 || array.ItemSize() == 8);
  if (!is_float && !(integers_ok && (kind == 'i' || kind == 'u' || kind == 'b'))) {
    throw InputError(fmt::format("{}: '{}' has dtype {}; expected float32 or float64{}",
                                 file.string(), key, array.dtype,
                                 integers_ok ? " (or an integer)" : ""));
  }
  if (WithoutLeadingOnes(array.shape) != WithoutLeadingOnes(shape)) {
    throw InputError(fmt::format("{}: '{}' has shape {}; expected {} (leading 1s aside)",
                                 file.string(), key, array.ShapeString(), ShapeText(shape)));
  }
  std::vector<double> values = array.ToDoubles();
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError(fmt::format("{}: '{}' element {} is {}", file.string(), key, i, values[i]));
    }
  }
  return values;
}

std::vector<double> Values(const std::map<std::string, NdArray>& arrays, const fs::path& file,
                           const std::string& key, const std::vector<int64_t>& shape,
                           bool integers_ok = false) {
  auto values = FindValues(arrays, file, key, shape, integers_ok);
  if (!values) {
    std::string keys;
    for (const auto& [name, array] : arrays) keys += (keys.empty() ? "'" : ", '") + name + "'";
    throw InputError(fmt::format("{}: no array '{}' (HaMeR's output; the file has {})",
                                 file.string(), key, keys.empty() ? "none" : keys));
  }
  return *std::move(values);
}

Eigen::Matrix3d Matrix3At(const std::vector<double>& values, size_t offset) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = values[offset + 3 * r + c];
  return m;
}

// M R M with M = diag(−1, 1, 1): a right hand's rotation seen in the mirror.
Eigen::Matrix3d Mirrored(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d M = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  return M * R * M;
}

// HaMeR's 6-D head gives orthonormal matrices, but a float32 dump only to
// ~1e-7, and bundles are checked to 1e-6: snap to the nearest rotation.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& R, const fs::path& file,
                                std::vector<std::string>& notes) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (error > 1e-3 || R.determinant() <= 0) {
    throw InputError(
        fmt::format("{}: 'global_orient' is not a rotation (|RᵀR − I| = {:.3g}, det {:.3g})",
                    file.string(), error, R.determinant()));
  }
  if (error <= 1e-9) return R;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (error > 1e-6) {
    notes.push_back(fmt::format(
        "global_orient was {:.2g} from orthonormal; snapped to the nearest rotation", error));
  }
  return svd.matrixU() * svd.matrixV().transpose();
}

std::optional<int> FrameIndexOf(const fs::path& file) {
  const std::string stem = file.stem().string();
  if (stem.empty() || stem.size() > 9 ||
      !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(stem);
}

void CheckUnits(const std::string& units) {
  if (units != "relative-disparity" && units != "metres") {
    throw InputError(fmt::format(
        "depth units '{}': expected 'relative-disparity' (Video-Depth-Anything's relative "
        "models) or 'metres' (its metric models)",
        units));
  }
}

cv::Mat ReadImage(const fs::path& file, int flags) {
  cv::Mat image;
  try {
    image = cv::imread(file.string(), flags);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: OpenCV cannot decode it: {}", file.string(), e.what()));
  }
  return image;
}

VideoDepth ReadExrFrames(const fs::path& dir) {
  VideoDepth depth;
  for (int t = 0;; ++t) {
    const fs::path file = dir / fmt::format("frame_{:05d}.exr", t);
    if (!fs::exists(file)) break;
    const std::string npz_hint =
        "(OpenCV needs OpenEXR for .exr files; Video-Depth-Anything can write the same depths as "
        "*_depths.npz, which is read without it)";
    if (!cv::haveImageReader(file.string())) {
      throw InputError(
          fmt::format("{}: this OpenCV has no EXR reader {}", file.string(), npz_hint));
    }
    const cv::Mat image = ReadImage(file, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    if (image.empty()) {
      throw InputError(fmt::format("{}: OpenCV cannot read it {}", file.string(), npz_hint));
    }
    if (image.channels() != 1) {
      throw InputError(
          fmt::format("{}: {} channels; expected one (Z)", file.string(), image.channels()));
    }
    if (t == 0) {
      depth.width = image.cols;
      depth.height = image.rows;
    } else if (image.cols != depth.width || image.rows != depth.height) {
      throw InputError(fmt::format("{}: {}×{}; frame_00000.exr is {}×{}", file.string(), image.cols,
                                   image.rows, depth.width, depth.height));
    }
    cv::Mat frame;
    image.convertTo(frame, CV_32F);
    for (int y = 0; y < frame.rows; ++y) {
      const float* row = frame.ptr<float>(y);
      depth.depths.insert(depth.depths.end(), row, row + frame.cols);
    }
    depth.frame_count = t + 1;
  }
  if (depth.frame_count == 0) {
    throw InputError(fmt::format(
        "{}: no frame_00000.exr (Video-Depth-Anything's per-frame EXR output)", dir.string()));
  }
  return depth;
}

VideoDepth ReadDepthNpz(const fs::path& file) {
  const NdArray array = ReadNpzArray(file, "depths");
  const char kind = array.dtype.size() > 1 ? array.dtype[1] : '?';
  if (kind != 'f' || (array.ItemSize() != 4 && array.ItemSize() != 8)) {
    throw InputError(
        fmt::format("{}: 'depths' has dtype {}; expected float32", file.string(), array.dtype));
  }
  if (array.shape.size() != 3 || array.size() == 0) {
    throw InputError(fmt::format("{}: 'depths' has shape {}; expected (T, H, W), none empty",
                                 file.string(), array.ShapeString()));
  }
  VideoDepth depth;
  depth.frame_count = static_cast<int>(array.shape[0]);
  depth.height = static_cast<int>(array.shape[1]);
  depth.width = static_cast<int>(array.shape[2]);
  const std::vector<double> values = array.ToDoubles();
  depth.depths.assign(values.begin(), values.end());
  return depth;
}

}  // namespace

HamerFrame ReadHamerFrame(const fs::path& npz) {
  const std::map<std::string, NdArray> arrays = ReadNpz(npz);
  const std::vector<double> keypoints = Values(arrays, npz, "pred_keypoints_3d", {21, 3});
  const std::vector<double> cam = Values(arrays, npz, "pred_cam", {3});
  const auto cam_t = FindValues(arrays, npz, "pred_cam_t", {3});
  const std::vector<double> global_orient = Values(arrays, npz, "global_orient", {1, 3, 3});
  const auto hand_pose = FindValues(arrays, npz, "hand_pose", {15, 3, 3});
  const auto betas = FindValues(arrays, npz, "betas", {10});
  const auto vertices = FindValues(arrays, npz, "pred_vertices", {778, 3});
  const std::vector<double> box_center = Values(arrays, npz, "box_center", {2});
  const double box_size = Values(arrays, npz, "box_size", {})[0];
  const std::vector<double> img_size = Values(arrays, npz, "img_size", {2}, true);
  const double right = Values(arrays, npz, "right", {}, true)[0];

  HamerFrame out;
  if (right != 0 && right != 1) {
    throw InputError(
        fmt::format("{}: 'right' is {}; expected 1 (right hand) or 0 (left)", npz.string(), right));
  }
  out.right = right == 1;
  // A side past this is no camera's, and would not fit the bundle's ints.
  constexpr double kMaxImageSide = 32768;
  for (const double n : img_size) {
    if (!(n >= 1 && n <= kMaxImageSide) || n != std::round(n)) {
      throw InputError(
          fmt::format("{}: 'img_size' is [{}, {}]; expected [W, H] in whole pixels, each 1 to {:g}",
                      npz.string(), img_size[0], img_size[1], kMaxImageSide));
    }
  }
  const double s = cam[0];
  if (s <= 0 || box_size <= 0) {
    throw InputError(fmt::format("{}: pred_cam's scale {} and box_size {} must be positive",
                                 npz.string(), s, box_size));
  }

  double tx = cam[1];
  const double ty = cam[2];
  if (cam_t) {
    const double tz = 2 * kHamerFocal / (kHamerCropSize * s + 1e-9);
    const bool flipped = !out.right && Close((*cam_t)[0], -tx) && !Close((*cam_t)[0], tx);
    if (!(Close((*cam_t)[0], tx) || flipped) || !Close((*cam_t)[1], ty) ||
        !Close((*cam_t)[2], tz)) {
      throw InputError(fmt::format(
          "{}: 'pred_cam_t' [{}, {}, {}] does not match 'pred_cam' [{}, {}, {}] (expected [tx, "
          "ty, 2·5000/(256·s)] = [{}, {}, {}])",
          npz.string(), (*cam_t)[0], (*cam_t)[1], (*cam_t)[2], s, tx, ty, tx, ty, tz));
    }
    if (flipped) {
      out.notes.push_back(
          "pred_cam's tx was already flipped for the left hand (it is minus pred_cam_t's, as "
          "after demo.py's in-place flip); not flipped again");
      tx = -tx;
    }
  } else if (!out.right) {
    out.notes.push_back(
        "left hand without pred_cam_t: pred_cam taken as the model returns it (tx not yet "
        "flipped)");
  }
  const double mirror = out.right ? 1 : -1;
  tx *= mirror;

  const double width = img_size[0], height = img_size[1];
  const double focal = kHamerFocal / kHamerCropSize * std::max(width, height);
  out.camera = {.width = static_cast<int>(width),
                .height = static_cast<int>(height),
                .fx = focal,
                .fy = focal,
                .cx = width / 2,
                .cy = height / 2};
  const double b = box_size * s;
  const Eigen::Vector3d t_full(2 * (box_center[0] - width / 2) / b + tx,
                               2 * (box_center[1] - height / 2) / b + ty, 2 * focal / b);
  // The return type is explicit: an Eigen expression would outlive its temporary.
  const auto to_camera = [&](const std::vector<double>& points, size_t i) -> Eigen::Vector3d {
    return Eigen::Vector3d(mirror * points[3 * i], points[3 * i + 1], points[3 * i + 2]) + t_full;
  };

  DemoFrame& frame = out.frame;
  for (size_t i = 0; i < frame.keypoints_C.size(); ++i)
    frame.keypoints_C[i] = to_camera(keypoints, i);
  Eigen::Matrix3d R_CW = Matrix3At(global_orient, 0);
  if (!out.right) R_CW = Mirrored(R_CW);
  frame.X_CW.linear() = NearestRotation(R_CW, npz, out.notes);
  frame.X_CW.translation() = frame.keypoints_C[0];

  if (hand_pose && betas && vertices) {
    DemoFrame::Mano& mano = frame.mano.emplace();
    mano.global_orient = frame.X_CW.linear();
    for (size_t j = 0; j < mano.hand_pose.size(); ++j) {
      const Eigen::Matrix3d R = Matrix3At(*hand_pose, 9 * j);
      mano.hand_pose[j] = out.right ? R : Mirrored(R);
    }
    for (int k = 0; k < 10; ++k) mano.betas[k] = (*betas)[k];
    for (int v = 0; v < 778; ++v) mano.vertices_C.col(v) = to_camera(*vertices, v);
  } else if (hand_pose || betas || vertices) {
    out.notes.push_back(
        "MANO dropped: a bundle's MANO needs hand_pose, betas and pred_vertices together");
  }
  return out;
}

HamerSequence ReadHamerFolder(const fs::path& dir, int frame_count) {
  if (!fs::is_directory(dir)) {
    throw InputError(fmt::format("{}: not a folder of HaMeR .npz files", dir.string()));
  }
  std::map<int, fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".npz") continue;
    const std::optional<int> index = FrameIndexOf(entry.path());
    if (!index) {
      throw InputError(fmt::format("{}: not named by a frame index (00000.npz, 00001.npz, ...)",
                                   entry.path().string()));
    }
    const auto [it, inserted] = files.emplace(*index, entry.path());
    if (!inserted) {
      throw InputError(fmt::format("{} and {}: both are frame {}", it->second.string(),
                                   entry.path().string(), *index));
    }
  }
  if (files.empty()) throw InputError(fmt::format("{}: no HaMeR .npz files", dir.string()));
  if (frame_count < 0) frame_count = files.rbegin()->first + 1;
  if (files.rbegin()->first >= frame_count) {
    throw InputError(fmt::format("{}: frame {}, but the demonstration has {} frames",
                                 files.rbegin()->second.string(), files.rbegin()->first,
                                 frame_count));
  }

  HamerSequence out;
  out.frames.resize(frame_count);
  for (DemoFrame& frame : out.frames) frame.hand_valid = false;
  std::map<std::string, std::vector<std::string>> files_by_note;
  int with_mano = 0;
  bool first = true;
  for (const auto& [index, file] : files) {
    HamerFrame hamer = ReadHamerFrame(file);
    const std::string side = hamer.right ? "right" : "left";
    const CameraIntrinsics& c = hamer.camera;
    if (first) {
      out.camera = c;
      out.hand_side = side;
      first = false;
    } else if (side != out.hand_side) {
      throw InputError(fmt::format("{}: a {} hand; {} has a {} hand (a bundle holds one hand)",
                                   file.string(), side, files.begin()->second.string(),
                                   out.hand_side));
    } else if (c.width != out.camera.width || c.height != out.camera.height) {
      throw InputError(fmt::format("{}: img_size {}×{}; {} has {}×{}", file.string(), c.width,
                                   c.height, files.begin()->second.string(), out.camera.width,
                                   out.camera.height));
    }
    for (const std::string& note : hamer.notes) {
      files_by_note[note].push_back(file.filename().string());
    }
    with_mano += hamer.frame.mano.has_value();
    out.frames[index] = std::move(hamer.frame);
    out.frames[index].hand_valid = true;
  }
  for (const auto& [note, names] : files_by_note) {
    out.notes.push_back(names.size() == 1
                            ? fmt::format("{}: {}", names[0], note)
                            : fmt::format("{} files (first {}): {}", names.size(), names[0], note));
  }
  if (with_mano > 0 && with_mano < static_cast<int>(files.size())) {
    for (DemoFrame& frame : out.frames) frame.mano.reset();
    out.notes.push_back(fmt::format(
        "MANO dropped: {} of {} HaMeR files have it, and a bundle's MANO is all or none", with_mano,
        files.size()));
  }
  if (static_cast<int>(files.size()) < frame_count) {
    out.notes.push_back(fmt::format("{} of {} frames have no HaMeR file: hand_valid = false",
                                    frame_count - static_cast<int>(files.size()), frame_count));
  }
  return out;
}

VideoDepth ReadVideoDepth(const fs::path& path, const std::string& units) {
  CheckUnits(units);
  const bool is_folder = fs::is_directory(path);
  VideoDepth depth = is_folder ? ReadExrFrames(path) : ReadDepthNpz(path);
  depth.units = units;
  const size_t frame_size = static_cast<size_t>(depth.width) * depth.height;
  for (size_t i = 0; i < depth.depths.size(); ++i) {
    const float d = depth.depths[i];
    if (std::isfinite(d) && d >= 0) continue;
    const int t = static_cast<int>(i / frame_size);
    const int y = static_cast<int>(i % frame_size) / depth.width;
    const int x = static_cast<int>(i % frame_size) % depth.width;
    const std::string where = is_folder ? (path / fmt::format("frame_{:05d}.exr", t)).string()
                                        : fmt::format("{}: 'depths' frame {}", path.string(), t);
    throw InputError(
        fmt::format("{}: pixel (x {}, y {}) is {}; depths must be finite and ≥ 0", where, x, y, d));
  }
  return depth;
}

void WriteDemoDepth(const VideoDepth& depth, const fs::path& bundle_dir) {
  std::error_code error;
  fs::create_directories(bundle_dir, error);
  if (error) {
    throw InputError(fmt::format("{}: cannot create: {}", bundle_dir.string(), error.message()));
  }
  WriteNpz(bundle_dir / "depth.npz",
           {{"depths", EncodeNpy("<f4", {depth.frame_count, depth.height, depth.width},
                                 depth.depths.data())}},
           true);
}

VideoFrames ListVideoFrames(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw InputError(fmt::format(
        "{}: not a folder of frames (video files need OpenCV's videoio, which this build lacks: "
        "extract them as images first)",
        dir.string()));
  }
  VideoFrames frames;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    std::string extension = entry.path().extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (entry.is_regular_file() &&
        (extension == ".png" || extension == ".jpg" || extension == ".jpeg")) {
      frames.files.push_back(entry.path());
    }
  }
  if (frames.files.empty()) {
    throw InputError(fmt::format("{}: no .png or .jpg frames", dir.string()));
  }
  std::sort(frames.files.begin(), frames.files.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  for (const fs::path& file : frames.files) {
    const cv::Mat image = ReadImage(file, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(fmt::format("{}: cannot decode the image", file.string()));
    if (file == frames.files.front()) {
      frames.width = image.cols;
      frames.height = image.rows;
    } else if (image.cols != frames.width || image.rows != frames.height) {
      throw InputError(fmt::format("{}: {}×{}; {} is {}×{}", file.string(), image.cols, image.rows,
                                   frames.files.front().filename().string(), frames.width,
                                   frames.height));
    }
  }
  return frames;
}

void WriteDemoRgb(const VideoFrames& frames, const fs::path& bundle_dir) {
  std::error_code error;
  fs::create_directories(bundle_dir / "rgb", error);
  if (error) {
    throw InputError(
        fmt::format("{}: cannot create: {}", (bundle_dir / "rgb").string(), error.message()));
  }
  for (int i = 0; i < frames.frame_count(); ++i) {
    const cv::Mat image = ReadImage(frames.files[i], cv::IMREAD_COLOR);
    if (image.empty()) {
      throw InputError(fmt::format("{}: cannot decode the image", frames.files[i].string()));
    }
    const fs::path out = DemoImagePath(bundle_dir, DemoImage::kRgb, i);
    bool written = false;
    try {
      written = cv::imwrite(out.string(), image);
    } catch (const cv::Exception& e) {
      throw InputError(fmt::format("{}: cannot write: {}", out.string(), e.what()));
    }
    if (!written) throw InputError(fmt::format("{}: cannot write", out.string()));
  }
}

DemoImportResult ImportDemo(const DemoImportRequest& request) {
  DemoImportResult result;
  if (request.depth) result.depth = ReadVideoDepth(*request.depth, request.depth_units);
  if (request.frames_dir) result.frames = ListVideoFrames(*request.frames_dir);
  int frame_count = -1;
  if (result.frames) frame_count = result.frames->frame_count();
  if (result.depth) {
    if (frame_count >= 0 && result.depth->frame_count != frame_count) {
      throw InputError(fmt::format("{}: {} depth frames; {} has {} frames", request.depth->string(),
                                   result.depth->frame_count, request.frames_dir->string(),
                                   frame_count));
    }
    frame_count = result.depth->frame_count;
  }
  HamerSequence hamer = ReadHamerFolder(request.hamer_dir, frame_count);
  const CameraIntrinsics& camera = hamer.camera;
  if (result.frames &&
      (result.frames->width != camera.width || result.frames->height != camera.height)) {
    throw InputError(fmt::format("{}: frames are {}×{}; HaMeR's img_size in {} is {}×{}",
                                 result.frames->files.front().string(), result.frames->width,
                                 result.frames->height, request.hamer_dir.string(), camera.width,
                                 camera.height));
  }
  if (result.depth &&
      (result.depth->width != camera.width || result.depth->height != camera.height)) {
    throw InputError(
        fmt::format("{}: depths are {}×{}; HaMeR's img_size in {} is {}×{} (Video-Depth-Anything "
                    "downscales frames past max_res; resize the depths to the frames)",
                    request.depth->string(), result.depth->width, result.depth->height,
                    request.hamer_dir.string(), camera.width, camera.height));
  }
  const int count = static_cast<int>(hamer.frames.size());
  if (request.grasp_frame < 0 || request.grasp_frame >= count) {
    throw InputError(fmt::format("grasp frame {}: out of range; the demonstration has {} frames",
                                 request.grasp_frame, count));
  }
  if (!hamer.frames[request.grasp_frame].hand_valid) {
    throw InputError(fmt::format("grasp frame {}: {} has no {:05d}.npz (no hand there)",
                                 request.grasp_frame, request.hamer_dir.string(),
                                 request.grasp_frame));
  }

  result.notes = std::move(hamer.notes);
  if (result.depth) {
    result.notes.push_back(fmt::format(
        "depth units '{}' as requested (the depth file does not say)", request.depth_units));
  }
  DemoBundle& bundle = result.bundle;
  bundle.instruction = request.instruction;
  bundle.task = request.task;
  bundle.object = request.object;
  bundle.part = request.part;
  bundle.generator = request.generator;
  bundle.prompt = request.prompt;
  bundle.hand_side = hamer.hand_side;
  bundle.camera = camera;
  bundle.frame_count = count;
  bundle.grasp_frame = request.grasp_frame;
  if (result.depth) bundle.depth_units = request.depth_units;
  bundle.has_rgb = result.frames.has_value();
  bundle.has_depth = result.depth.has_value();
  bundle.frames = std::move(hamer.frames);
  bundle.notes = "imported from HaMeR outputs in " + request.hamer_dir.string();
  for (const std::string& note : result.notes) bundle.notes += "; " + note;
  return result;
}

}  // namespace gd::assets

#include "assets/observation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"
#include "assets/io.h"

namespace gd::assets {

std::vector<Eigen::Vector3d> Observation::ObjectCloud_C(int stride) const {
  std::vector<Eigen::Vector3d> cloud;
  for (int v = 0; v < camera.height; v += stride) {
    for (int u = 0; u < camera.width; u += stride) {
      const double z = DepthAt(u, v);
      if (z <= 0 || !MaskAt(u, v)) continue;
      cloud.emplace_back((u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z);
    }
  }
  return cloud;
}

std::vector<const Observation*> Observation::Views() const {
  std::vector<const Observation*> views = {this};
  for (const Observation& view : other_views) views.push_back(&view);
  return views;
}

namespace {

cv::Mat ReadPngOfSize(const std::filesystem::path& path, int flags, int type, int w, int h,
                      bool required) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (!required) return cv::Mat();
    throw InputError(fmt::format("{}: missing", path.string()));
  }
  const cv::Mat image = cv::imread(path.string(), flags);
  if (image.empty() || image.cols != w || image.rows != h || image.type() != type) {
    throw InputError(fmt::format(
        "{}: expected a {}×{} {} PNG, found {}", path.string(), w, h,
        type == CV_16UC1  ? "16-bit grey"
        : type == CV_8UC1 ? "8-bit grey"
                          : "colour",
        image.empty() ? "no readable image"
                      : fmt::format("{}×{} of type {}", image.cols, image.rows, image.type())));
  }
  return image;
}

Observation ReadOneView(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "observation.json";
  const nlohmann::json j = ReadJsonFile(file);
  if (!HasSchema(j, 1))
    throw InputError(fmt::format("{}: key 'schema': expected 1", file.string()));
  auto number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number())
      throw InputError(fmt::format("{}: key '{}': expected a number, found {}", file.string(), key,
                                   j.contains(key) ? j[key].dump() : "nothing"));
    return j[key].get<double>();
  };
  Observation out;
  out.camera.width = static_cast<int>(number("width"));
  out.camera.height = static_cast<int>(number("height"));
  out.camera.fx = number("fx");
  out.camera.fy = number("fy");
  out.camera.cx = number("cx");
  out.camera.cy = number("cy");
  if (out.camera.width < 1 || out.camera.height < 1 || !(out.camera.fx > 0) || !(out.camera.fy > 0))
    throw InputError(fmt::format("{}: keys 'width', 'height', 'fx', 'fy': expected positive values",
                                 file.string()));
  if (!j.contains("X_WC") || !j["X_WC"].is_array() || j["X_WC"].size() != 16)
    throw InputError(
        fmt::format("{}: key 'X_WC': expected 16 numbers (4×4, row-major)", file.string()));
  Eigen::Matrix4d X;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X(r, c) = j["X_WC"][4 * r + c].get<double>();
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  if (!X.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9) ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw InputError(fmt::format(
        "{}: key 'X_WC': expected a rigid transform (orthonormal rotation, last row 0 0 0 1)",
        file.string()));
  out.X_WC.matrix() = X;
  if (j.contains("perception") && !j["perception"].is_string())
    throw InputError(fmt::format("{}: key 'perception': expected a string, found {}", file.string(),
                                 j["perception"].dump()));
  out.perception = j.value("perception", "provided");
  out.source = "capture:" + dir.string();
  const int w = out.camera.width, h = out.camera.height;
  auto read = [&](const char* name, int flags, int type, bool required) {
    return ReadPngOfSize(dir / name, flags, type, w, h, required);
  };
  const cv::Mat depth = read("depth.png", cv::IMREAD_UNCHANGED, CV_16UC1, true);
  const cv::Mat mask = read("mask.png", cv::IMREAD_GRAYSCALE, CV_8UC1, true);
  const cv::Mat rgb = read("rgb.png", cv::IMREAD_COLOR, CV_8UC3, false);
  out.depth.resize(static_cast<size_t>(w) * h);
  out.object_mask.resize(out.depth.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      out.depth[i] = depth.at<uint16_t>(v, u) * 1e-3f;
      out.object_mask[i] = mask.at<uint8_t>(v, u) != 0;
    }
  }
  if (!rgb.empty()) {
    out.rgb.resize(3 * out.depth.size());
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        for (int k = 0; k < 3; ++k)  // OpenCV's BGR to RGB
          out.rgb[3 * (static_cast<size_t>(v) * w + u) + k] = rgb.at<cv::Vec3b>(v, u)[2 - k];
  }
  return out;
}

void WriteOneView(const std::filesystem::path& dir, const Observation& o) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
  const int w = o.camera.width, h = o.camera.height;
  nlohmann::ordered_json j = {{"schema", 1},       {"width", w},        {"height", h},
                              {"fx", o.camera.fx}, {"fy", o.camera.fy}, {"cx", o.camera.cx},
                              {"cy", o.camera.cy}};
  nlohmann::json X = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X.push_back(o.X_WC.matrix()(r, c));
  j["X_WC"] = X;
  j["perception"] = o.perception;
  {
    std::ofstream file(dir / "observation.json");
    file << j.dump(2) << "\n";
    if (!file)
      throw InputError(fmt::format("{}: cannot write", (dir / "observation.json").string()));
  }
  cv::Mat depth(h, w, CV_16UC1), mask(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double mm = std::round(o.DepthAt(u, v) * 1e3);
      depth.at<uint16_t>(v, u) = static_cast<uint16_t>(std::clamp(mm, 0.0, 65535.0));
      mask.at<uint8_t>(v, u) = o.MaskAt(u, v) ? 255 : 0;
    }
  }
  auto write = [&](const char* name, const cv::Mat& image) {
    const std::filesystem::path path = dir / name;
    if (!cv::imwrite(path.string(), image))
      throw InputError(fmt::format("{}: cannot write", path.string()));
  };
  write("depth.png", depth);
  write("mask.png", mask);
  if (!o.rgb.empty()) {
    cv::Mat rgb(h, w, CV_8UC3);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        for (int k = 0; k < 3; ++k)
          rgb.at<cv::Vec3b>(v, u)[2 - k] = o.rgb[3 * (static_cast<size_t>(v) * w + u) + k];
    write("rgb.png", rgb);
  }
}

}  // namespace

Observation ReadObservationCapture(const std::filesystem::path& dir) {
  Observation out = ReadOneView(dir);
  const std::filesystem::path views = dir / "views";
  std::error_code ec;
  if (std::filesystem::is_directory(views, ec)) {
    std::vector<std::filesystem::path> names;
    for (const auto& entry : std::filesystem::directory_iterator(views))
      if (entry.is_directory()) names.push_back(entry.path());
    std::sort(names.begin(), names.end());
    for (const std::filesystem::path& view : names) out.other_views.push_back(ReadOneView(view));
  }
  return out;
}

void WriteObservationCapture(const std::filesystem::path& dir, const Observation& observation) {
  WriteOneView(dir, observation);
  for (size_t i = 0; i < observation.other_views.size(); ++i)
    WriteOneView(dir / "views" / fmt::format("{:02d}", i + 1), observation.other_views[i]);
}

std::vector<uint8_t> ReadMaskPng(const std::filesystem::path& path, int width, int height) {
  const cv::Mat mask = ReadPngOfSize(path, cv::IMREAD_UNCHANGED, CV_8UC1, width, height, true);
  std::vector<uint8_t> out(static_cast<size_t>(width) * height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      out[static_cast<size_t>(v) * width + u] = mask.at<uint8_t>(v, u) != 0;
  return out;
}

}  // namespace gd::assets

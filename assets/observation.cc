#include "assets/observation.h"

#include <fmt/format.h>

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

Observation ReadObservationCapture(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "observation.json";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileBytes(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed JSON: {}", file.string(), e.what()));
  }
  if (!j.is_object() || j.value("schema", 0) != 1)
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
  out.perception = j.value("perception", "provided");
  out.source = "capture:" + dir.string();
  const int w = out.camera.width, h = out.camera.height;
  auto read = [&](const char* name, int flags, int type, bool required) {
    const std::filesystem::path path = dir / name;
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

}  // namespace gd::assets

#include "render/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "assets/error.h"

namespace gd::render {
namespace {

cv::Mat ToMat(const RaycastImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const size_t i = 3 * (size_t(v) * image.width + u);
      mat.at<cv::Vec3b>(v, u) = {image.rgb[i + 2], image.rgb[i + 1], image.rgb[i]};  // BGR
    }
  }
  return mat;
}

RaycastImage FromMat(const cv::Mat& mat) {
  RaycastImage image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.rgb.resize(3 * size_t(mat.cols) * mat.rows);
  for (int v = 0; v < mat.rows; ++v) {
    for (int u = 0; u < mat.cols; ++u) {
      const cv::Vec3b p = mat.at<cv::Vec3b>(v, u);
      const size_t i = 3 * (size_t(v) * mat.cols + u);
      image.rgb[i] = p[2];
      image.rgb[i + 1] = p[1];
      image.rgb[i + 2] = p[0];
    }
  }
  return image;
}

uint32_t Crc32(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string Be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }

std::string Chunk(const std::string& type, const std::string& data) {
  return Be32(static_cast<uint32_t>(data.size())) + type + data + Be32(Crc32(type + data));
}

struct PngChunk {
  std::string type, data;
};

// The chunks of a PNG file that OpenCV encoded.
std::vector<PngChunk> Chunks(const std::vector<uchar>& png) {
  std::vector<PngChunk> out;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t n = (uint32_t(png[at]) << 24) | (uint32_t(png[at + 1]) << 16) |
                       (uint32_t(png[at + 2]) << 8) | uint32_t(png[at + 3]);
    out.push_back({std::string(png.begin() + at + 4, png.begin() + at + 8),
                   std::string(png.begin() + at + 8, png.begin() + at + 8 + n)});
    at += 12 + n;
  }
  return out;
}

}  // namespace

Eigen::Vector3d FigureTint(int index) {
  // Okabe–Ito colours: distinct under the common colour-vision deficiencies.
  static const std::array<Eigen::Vector3d, 8> tints = {
      Eigen::Vector3d(0.00, 0.45, 0.70), Eigen::Vector3d(0.90, 0.62, 0.00),
      Eigen::Vector3d(0.00, 0.62, 0.45), Eigen::Vector3d(0.80, 0.47, 0.65),
      Eigen::Vector3d(0.34, 0.71, 0.91), Eigen::Vector3d(0.84, 0.37, 0.00),
      Eigen::Vector3d(0.94, 0.89, 0.26), Eigen::Vector3d(0.30, 0.30, 0.30)};
  return tints[static_cast<size_t>(index) % tints.size()];
}

Eigen::Vector3d PartColour(int index) {
  // Okabe and Ito's hues, in the order the part figures have used.
  static const std::array<Eigen::Vector3d, 7> colours = {
      Eigen::Vector3d(230, 159, 0) / 255.0,  Eigen::Vector3d(86, 180, 233) / 255.0,
      Eigen::Vector3d(0, 158, 115) / 255.0,  Eigen::Vector3d(240, 228, 66) / 255.0,
      Eigen::Vector3d(0, 114, 178) / 255.0,  Eigen::Vector3d(213, 94, 0) / 255.0,
      Eigen::Vector3d(204, 121, 167) / 255.0};
  return colours[static_cast<size_t>(index) % colours.size()];
}

std::vector<Eigen::Vector3d> TaskGraspFigureTints() {
  return {Eigen::Vector3d(0.10, 0.30, 0.90), Eigen::Vector3d(0.10, 0.65, 0.20),
          Eigen::Vector3d(0.55, 0.33, 0.12), Eigen::Vector3d(0.85, 0.10, 0.10)};
}

void DrawPoints(RaycastImage& image, const RigCamera& camera, const Eigen::Matrix3Xd& points_W,
                const Eigen::Matrix3Xd& rgb, int radius_px) {
  if (rgb.cols() != points_W.cols())
    throw InputError(fmt::format("DrawPoints: expected a colour per point, found {} for {}",
                                 rgb.cols(), points_W.cols()));
  const size_t n_pixels = size_t(image.width) * image.height;
  if (image.depth.size() != n_pixels) image.depth.assign(n_pixels, 0);
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  const assets::CameraIntrinsics& k = camera.intrinsics;
  std::vector<std::pair<double, int>> order;  // (depth, point), far first
  for (int i = 0; i < points_W.cols(); ++i) {
    const double z = (X_CW * points_W.col(i)).z();
    if (z > 1e-6) order.emplace_back(-z, i);
  }
  std::sort(order.begin(), order.end());
  const int r2 = radius_px * radius_px;
  for (const auto& [negative_z, i] : order) {
    const Eigen::Vector3d p_C = X_CW * points_W.col(i);
    const double z = -negative_z;
    const int u0 = static_cast<int>(std::floor(k.fx * p_C.x() / z + k.cx));
    const int v0 = static_cast<int>(std::floor(k.fy * p_C.y() / z + k.cy));
    for (int dv = -radius_px; dv <= radius_px; ++dv) {
      for (int du = -radius_px; du <= radius_px; ++du) {
        const int u = u0 + du, v = v0 + dv;
        if (du * du + dv * dv > r2 || u < 0 || v < 0 || u >= image.width || v >= image.height)
          continue;
        const size_t p = size_t(v) * image.width + u;
        if (image.depth[p] > 0 && image.depth[p] < z - 0.002) continue;
        image.depth[p] = static_cast<float>(z);
        for (int c = 0; c < 3; ++c)
          image.rgb[3 * p + c] =
              static_cast<uint8_t>(std::lround(255 * std::clamp(rgb(c, i), 0.0, 1.0)));
      }
    }
  }
}

void DrawMarkers(RaycastImage& image, const RigCamera& camera,
                 const std::vector<Eigen::Vector3d>& points_W, const Eigen::Vector3d& rgb,
                 int radius_px) {
  if (points_W.empty()) return;
  cv::Mat mat = ToMat(image);
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  const assets::CameraIntrinsics& k = camera.intrinsics;
  const cv::Scalar fill(255 * rgb[2], 255 * rgb[1], 255 * rgb[0]);  // BGR
  for (const Eigen::Vector3d& p_W : points_W) {
    const Eigen::Vector3d p_C = X_CW * p_W;
    if (p_C.z() <= 1e-6) continue;
    const cv::Point at(static_cast<int>(std::lround(k.fx * p_C.x() / p_C.z() + k.cx - 0.5)),
                       static_cast<int>(std::lround(k.fy * p_C.y() / p_C.z() + k.cy - 0.5)));
    cv::circle(mat, at, radius_px + 1, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::circle(mat, at, radius_px, fill, cv::FILLED, cv::LINE_AA);
  }
  RaycastImage drawn = FromMat(mat);
  image.rgb = std::move(drawn.rgb);
}

RaycastImage ComposeByDepth(const std::vector<RaycastImage>& layers) {
  if (layers.empty()) throw InputError("ComposeByDepth: expected at least one layer, found none");
  RaycastImage out = layers.front();
  const size_t n = size_t(out.width) * out.height;
  for (const RaycastImage& layer : layers) {
    if (layer.width != out.width || layer.height != out.height || layer.depth.size() != n) {
      throw InputError(fmt::format(
          "ComposeByDepth: expected layers of {}×{} with depth, found {}×{} with {} depths",
          out.width, out.height, layer.width, layer.height, layer.depth.size()));
    }
  }
  for (size_t l = 1; l < layers.size(); ++l) {
    const RaycastImage& layer = layers[l];
    for (size_t i = 0; i < n; ++i) {
      const float z = layer.depth[i];
      if (!(z > 0) || (out.depth[i] > 0 && out.depth[i] <= z)) continue;
      out.depth[i] = z;
      std::copy_n(layer.rgb.begin() + 3 * i, 3, out.rgb.begin() + 3 * i);
      if (!layer.label.empty() && !out.label.empty()) out.label[i] = layer.label[i];
    }
  }
  return out;
}

RaycastImage RenderGraspsFigure(MujocoRenderer& renderer, const assets::CompiledScene& scene,
                                const std::vector<assets::HandState>& grasps,
                                const RigCamera& camera, mjData* d,
                                std::vector<Eigen::Vector3d> tints, const FigureDecor* decor) {
  if (grasps.empty())
    throw InputError("RenderGraspsFigure: expected at least one grasp, found none");
  for (size_t i = tints.size(); i < grasps.size(); ++i) tints.push_back(FigureTint(int(i)));
  const std::vector<int> labels = GeomLabels(scene);
  std::vector<RaycastImage> layers;
  for (size_t i = 0; i < grasps.size(); ++i) {
    assets::SetHandState(scene, grasps[i], d);
    layers.push_back(renderer.Render(d, camera, &labels, {{kLabelHand, tints[i]}}, decor));
  }
  return ComposeByDepth(layers);
}

RaycastImage ComposeGrid(const std::vector<RaycastImage>& tiles,
                         const std::vector<std::string>& captions, int columns) {
  if (tiles.empty() || columns < 1) {
    throw InputError(fmt::format("ComposeGrid: expected tiles and columns >= 1, found {} and {}",
                                 tiles.size(), columns));
  }
  int cell_w = 0, cell_h = 0;
  for (const RaycastImage& t : tiles) {
    cell_w = std::max(cell_w, t.width);
    cell_h = std::max(cell_h, t.height);
  }
  const double font_scale = std::max(0.4, cell_w / 640.0);
  const int band = static_cast<int>(std::lround(28 * font_scale));
  const int cols = std::min<int>(columns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat grid(rows * (cell_h + band), cols * cell_w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int x = static_cast<int>(i % cols) * cell_w,
              y = static_cast<int>(i / cols) * (cell_h + band);
    ToMat(tiles[i]).copyTo(grid(cv::Rect(x, y + band, tiles[i].width, tiles[i].height)));
    if (i < captions.size()) {
      cv::putText(grid, captions[i], cv::Point(x + 4, y + band - band / 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.7 * font_scale, cv::Scalar(0, 0, 0),
                  std::max(1, static_cast<int>(std::lround(1.5 * font_scale))), cv::LINE_AA);
    }
  }
  return FromMat(grid);
}

void WriteAnimation(const std::filesystem::path& dir, const std::vector<RaycastImage>& frames,
                    double frames_per_second) {
  if (frames.empty() || !(frames_per_second > 0)) {
    throw InputError(fmt::format("{}: expected frames and a positive frame rate, found {} at {}",
                                 dir.string(), frames.size(), frames_per_second));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  // APNG (the PNG extension browsers play): the first frame's IHDR, an acTL,
  // then per frame an fcTL and its image data (IDAT for the first, fdAT with
  // a sequence number after), each frame's data taken from its own PNG.
  const uint16_t delay_den = 1000;
  const uint16_t delay_num = static_cast<uint16_t>(std::lround(1000 / frames_per_second));
  std::string apng = "\x89PNG\r\n\x1a\n";
  uint32_t sequence = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const RaycastImage& frame = frames[f];
    if (frame.width != frames[0].width || frame.height != frames[0].height) {
      throw InputError(fmt::format("{}: frame {} is {}×{}, expected {}×{} like frame 0",
                                   dir.string(), f, frame.width, frame.height, frames[0].width,
                                   frames[0].height));
    }
    WriteRgbPng(dir / fmt::format("frame_{:04d}.png", f), frame);
    std::vector<uchar> png;
    cv::imencode(".png", ToMat(frame), png);
    const std::vector<PngChunk> chunks = Chunks(png);
    if (f == 0) {
      apng += Chunk("IHDR", chunks.at(0).data);
      apng += Chunk("acTL", Be32(static_cast<uint32_t>(frames.size())) + Be32(0));  // loop forever
    }
    std::string fctl =
        Be32(sequence++) + Be32(frame.width) + Be32(frame.height) + Be32(0) + Be32(0);
    fctl += {char(delay_num >> 8), char(delay_num), char(delay_den >> 8), char(delay_den)};
    fctl += {char(0), char(0)};  // dispose none, blend source
    apng += Chunk("fcTL", fctl);
    for (const PngChunk& c : chunks) {
      if (c.type != "IDAT") continue;
      apng += f == 0 ? Chunk("IDAT", c.data) : Chunk("fdAT", Be32(sequence++) + c.data);
    }
  }
  apng += Chunk("IEND", "");
  const std::filesystem::path path = dir / "animation.png";
  std::ofstream out(path, std::ios::binary);
  out.write(apng.data(), static_cast<std::streamsize>(apng.size()));
  if (!out) throw InputError(fmt::format("{}: cannot write the animation", path.string()));
}

}  // namespace gd::render

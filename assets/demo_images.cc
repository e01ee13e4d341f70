#include "assets/demo_images.h"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "assets/demo_import.h"
#include "assets/error.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

cv::Mat ReadPng(const fs::path& file, int depth, const DemoBundle& bundle) {
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: OpenCV cannot decode it: {}", file.string(), e.what()));
  }
  if (image.empty()) throw InputError(fmt::format("{}: missing or not an image", file.string()));
  if (image.cols != bundle.camera.width || image.rows != bundle.camera.height ||
      image.channels() != 1 || image.depth() != depth) {
    throw InputError(fmt::format(
        "{}: {}×{}, {} channel(s) of {} bits; expected {}×{}, one channel of {} bits",
        file.string(), image.cols, image.rows, image.channels(), image.depth() == CV_16U ? 16 : 8,
        bundle.camera.width, bundle.camera.height, depth == CV_16U ? 16 : 8));
  }
  return image;
}

std::vector<uint8_t> ReadMask(const fs::path& file, const DemoBundle& bundle) {
  const cv::Mat image = ReadPng(file, CV_8U, bundle);
  std::vector<uint8_t> mask(static_cast<size_t>(image.rows) * image.cols);
  for (int v = 0; v < image.rows; ++v)
    for (int u = 0; u < image.cols; ++u)
      mask[static_cast<size_t>(v) * image.cols + u] = image.at<uint8_t>(v, u) != 0;
  return mask;
}

}  // namespace

DemoImages ReadDemoImages(const fs::path& dir, const DemoBundle& bundle) {
  DemoImages images;
  images.width = bundle.camera.width;
  images.height = bundle.camera.height;
  const size_t pixels = static_cast<size_t>(images.width) * images.height;
  if (bundle.has_depth) {
    if (fs::exists(dir / "depth.npz")) {
      const bool disparity = bundle.depth_units == "relative-disparity";
      const VideoDepth video =
          ReadVideoDepth(dir / "depth.npz", disparity ? "relative-disparity" : "metres");
      if (video.frame_count != bundle.frame_count || video.width != images.width ||
          video.height != images.height) {
        throw InputError(
            fmt::format("{}: depths {}×{}×{}; expected {}×{}×{} (frames × height × width)",
                        (dir / "depth.npz").string(), video.frame_count, video.height, video.width,
                        bundle.frame_count, images.height, images.width));
      }
      const double unit = bundle.depth_units == "millimetres" ? 1e-3 : 1.0;
      for (int t = 0; t < video.frame_count; ++t) {
        std::vector<float> frame(video.depths.begin() + t * pixels,
                                 video.depths.begin() + (t + 1) * pixels);
        for (float& d : frame)
          d = disparity ? (d > 0 ? 1.0f / d : 0.0f) : static_cast<float>(d * unit);
        images.depth.push_back(std::move(frame));
      }
    } else {
      for (int t = 0; t < bundle.frame_count; ++t) {
        const cv::Mat image = ReadPng(DemoImagePath(dir, DemoImage::kDepth, t), CV_16U, bundle);
        std::vector<float> frame(pixels);
        for (int v = 0; v < image.rows; ++v)
          for (int u = 0; u < image.cols; ++u)
            frame[static_cast<size_t>(v) * image.cols + u] = 1e-3f * image.at<uint16_t>(v, u);
        images.depth.push_back(std::move(frame));
      }
    }
  }
  for (int t = 0; t < bundle.frame_count; ++t) {
    if (bundle.has_hand_mask)
      images.hand_mask.push_back(ReadMask(DemoImagePath(dir, DemoImage::kHandMask, t), bundle));
    if (bundle.has_object_mask)
      images.object_mask.push_back(ReadMask(DemoImagePath(dir, DemoImage::kObjectMask, t), bundle));
  }
  return images;
}

}  // namespace gd::assets

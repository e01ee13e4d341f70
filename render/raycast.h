#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "assets/demo_bundle.h"
#include "assets/mesh.h"

namespace gd::render {

// One surface of a ray-cast scene: triangles in the world frame W, metres,
// with a flat colour and a label (masks: the hand, the object, its parts).
struct RaycastSurface {
  assets::TriangleMesh mesh_W;
  Eigen::Vector3d rgb{0.7, 0.7, 0.7};  // in [0, 1]
  int label = 0;                       // >= 0
};

// An image from a pinhole camera, one value per pixel, row-major from the
// top-left corner.
struct RaycastImage {
  int width = 0, height = 0;
  std::vector<float> depth;  // m along the camera's +z (not along the ray); 0 where nothing is hit
  std::vector<uint8_t> rgb;  // 3 per pixel; `background` where nothing is hit
  std::vector<int> label;    // the surface's label; -1 where nothing is hit
};

struct RaycastOptions {
  Eigen::Vector3d background{1, 1, 1};  // in [0, 1]
  // Lambertian shading under a light at the camera, plus this ambient share,
  // so that shapes read in RGB without a light rig.
  double ambient = 0.35;
};

// Surfaces put into Embree's BVH once, then rendered from any camera. CPU
// only: depth and masks for synthetic RGB-D frames need no GPU.
class RaycastScene {
 public:
  explicit RaycastScene(std::vector<RaycastSurface> surfaces);
  ~RaycastScene();
  RaycastScene(const RaycastScene&) = delete;
  RaycastScene& operator=(const RaycastScene&) = delete;

  // The view of a camera at X_WC, OpenCV convention (x right, y down, z
  // forward), with `camera`'s intrinsics; rays through pixel centres.
  RaycastImage Render(const assets::CameraIntrinsics& camera, const Eigen::Isometry3d& X_WC,
                      const RaycastOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The pose X_WC of an OpenCV camera at `eye_W` looking at `target_W`, its
// image up along +z of W (x along +x of W when it looks straight down).
Eigen::Isometry3d CameraLookingAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W);

// PNG writers for demo bundles (OpenCV). Depth: 16-bit millimetres, rounded,
// 0 where there is no depth; a depth beyond 65.535 m is an error. Mask: 255
// where the label is one of `labels`, else 0. Throw gd::InputError naming the
// path when it cannot be written.
void WriteRgbPng(const std::filesystem::path& path, const RaycastImage& image);
// An 8-bit colour PNG (as WriteRgbPng writes) as an RGB-only image. Throws
// gd::InputError naming the path when it is missing or not a colour image.
RaycastImage ReadRgbPng(const std::filesystem::path& path);
void WriteDepthPng(const std::filesystem::path& path, const RaycastImage& image);
void WriteMaskPng(const std::filesystem::path& path, const RaycastImage& image,
                  const std::vector<int>& labels);

}  // namespace gd::render

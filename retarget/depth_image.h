#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "assets/demo_bundle.h"

namespace gd::retarget {

// A depth image: metres along the camera's +z per pixel, row-major from the
// top-left, 0 where there is none; camera C in OpenCV convention.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;
  float At(int u, int v) const { return depth[static_cast<size_t>(v) * width + u]; }
};

// A mask of the same size: nonzero = in.
struct MaskImage {
  int width = 0, height = 0;
  std::vector<uint8_t> in;
  bool At(int u, int v) const { return in[static_cast<size_t>(v) * width + u] != 0; }
};

// The camera-frame point seen at pixel (u, v) (its centre) at depth z.
inline Eigen::Vector3d BackProject(const assets::CameraIntrinsics& k, double u, double v,
                                   double z) {
  return {(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z};
}

}  // namespace gd::retarget

#include "assets/observation.h"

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

}  // namespace gd::assets

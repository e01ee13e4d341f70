#include "render/depth_noise.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <random>

#include "assets/error.h"

namespace gd::render {

std::vector<std::string> DepthNoiseModelNames() { return {"none", "structured-light"}; }

std::vector<float> ApplyDepthNoise(const DepthNoiseOptions& options,
                                   const assets::CameraIntrinsics& camera,
                                   const std::vector<float>& depth, uint64_t seed) {
  if (options.model == "none") return depth;
  if (options.model != "structured-light") {
    throw InputError(fmt::format("depth noise model '{}': expected one of {}", options.model,
                                 fmt::join(DepthNoiseModelNames(), ", ")));
  }
  auto check = [](const char* name, double value, bool ok) {
    if (!ok) throw InputError(fmt::format("depth noise {}: out of range, found {}", name, value));
  };
  check("relative_sigma", options.relative_sigma, options.relative_sigma >= 0);
  check("baseline", options.baseline, options.baseline > 0);
  check("disparity_step", options.disparity_step, options.disparity_step >= 0);
  check("edge_jump", options.edge_jump, options.edge_jump > 0);
  check("edge_dropout", options.edge_dropout,
        options.edge_dropout >= 0 && options.edge_dropout <= 1);
  const int w = camera.width, h = camera.height;
  if (depth.size() != static_cast<size_t>(w) * h)
    throw InputError("depth noise: the image does not have the camera's size");
  // mt19937_64's sequence is fixed by the standard; the draws below are made
  // from it directly so that a seed gives one image on every platform.
  std::mt19937_64 engine(seed ^ 0xd1b54a32d192ed03ull);
  auto uniform = [&] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  auto normal = [&] {
    const double u = 1 - uniform(), v = uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
  };
  std::vector<float> out = depth;
  auto at = [&](int u, int v) { return depth[static_cast<size_t>(v) * w + u]; };
  const double fb = camera.fx * options.baseline;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = at(u, v);
      // Draw for every pixel so that one pixel's fate does not shift the others'.
      const double drop = uniform(), n = normal();
      if (z <= 0) continue;
      bool edge = false;
      const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const double zn = at(uu, vv);
        edge |= zn <= 0 || std::abs(zn - z) > options.edge_jump;
      }
      float& value = out[static_cast<size_t>(v) * w + u];
      if (edge && drop < options.edge_dropout) {
        value = 0;
        continue;
      }
      double noisy = z + options.relative_sigma * z * n;
      if (options.disparity_step > 0 && noisy > 0) {
        const double disparity = fb / noisy;
        const double steps = std::max(1.0, std::round(disparity / options.disparity_step));
        noisy = fb / (steps * options.disparity_step);
      }
      value = static_cast<float>(std::max(0.0, noisy));
    }
  }
  return out;
}

}  // namespace gd::render

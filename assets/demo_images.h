#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "assets/demo_bundle.h"

namespace gd::assets {

// A bundle's depth and masks as arrays, one per frame (empty when the bundle
// has none), row-major from the top-left, the camera's size.
struct DemoImages {
  int width = 0, height = 0;
  // Metres along the camera's +z, 0 = none. depth.npz in "relative-disparity"
  // is turned into 1 / disparity (0 where the disparity is 0): a depth up to
  // an unknown scale and shift, which depth calibration then fits.
  std::vector<std::vector<float>> depth;
  std::vector<std::vector<uint8_t>> hand_mask, object_mask;  // 1 = in
};

// Reads what `bundle` (read from `dir`) flags: depth/ PNGs (millimetres) or
// depth.npz, hand_mask/ and object_mask/ PNGs. Throws gd::InputError naming
// the file that is missing or has the wrong size or type.
DemoImages ReadDemoImages(const std::filesystem::path& dir, const DemoBundle& bundle);

}  // namespace gd::assets

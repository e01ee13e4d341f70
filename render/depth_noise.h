#pragma once

// A depth sensor's errors, applied to a clean depth image (metres along the
// camera's +z, 0 where there is none).

#include <cstdint>
#include <string>
#include <vector>

#include "assets/demo_bundle.h"

namespace gd::render {

// "none", or "structured-light": an active stereo sensor's three main
// errors, in this order:
//  1. Edge drop-outs: a pixel whose 4-neighbour differs in depth by more than
//     edge_jump is lost (0) with probability edge_dropout, as the projector's
//     pattern is occluded for one of the two views at depth edges.
//  2. Distance-proportional noise: z + N(0, (relative_sigma · z)²).
//  3. Quantisation: the depth a disparity of f · baseline / z, rounded to
//     disparity_step pixels, gives back.
// The defaults are chosen for a short-range sensor at about half a metre
// (a 50 mm baseline and 1/8-pixel disparity steps make the step 1.7 mm at
// 0.6 m for f = 320 px); they are not fitted to a named sensor.
struct DepthNoiseOptions {
  std::string model = "none";
  double relative_sigma = 0.002;  // σ / z
  double baseline = 0.05;         // m
  double disparity_step = 0.125;  // px
  double edge_jump = 0.01;        // m
  double edge_dropout = 0.5;      // probability
};

std::vector<std::string> DepthNoiseModelNames();

// The noisy image; deterministic in `seed`. Throws gd::InputError for an
// unknown model or a parameter out of range (naming it).
std::vector<float> ApplyDepthNoise(const DepthNoiseOptions& options,
                                   const assets::CameraIntrinsics& camera,
                                   const std::vector<float>& depth, uint64_t seed);

}  // namespace gd::render

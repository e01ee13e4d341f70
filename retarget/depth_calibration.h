#pragma once

#include "retarget/depth_image.h"
#include "retarget/umeyama.h"

namespace gd::retarget {

struct DepthCalibrationOptions {
  int stride = 2;      // use every stride-th pixel in x and y
  bool robust = true;  // Tukey reweighting (umeyama.h); off: one weighted fit
  RobustFitOptions fit;
};

struct DepthCalibrationResult {
  bool calibrated = false;
  std::string reason;                // why not, when not
  Similarity predicted_to_observed;  // camera frame C, m
  int num_points = 0, num_inliers = 0;
  double rms_before = 0, rms_after = 0;  // m, over the inliers
  double seconds = 0;
};

// Stage 1: the similarity that takes the demonstration's predicted depth of
// the target object (back-projected on the object mask) onto its real depth
// in the observation at the same pixels, by a weighted Umeyama fit with
// outliers (the hand over the object, edges, wrong depth) down-weighted.
// Generated videos start from the observed image, so frame 0 and the
// observation share the camera. Both images must have the camera's size.
DepthCalibrationResult CalibrateDepth(const DepthCalibrationOptions& options,
                                      const assets::CameraIntrinsics& camera,
                                      const DepthImage& predicted, const MaskImage& object_mask,
                                      const DepthImage& observed);

// Applies it to a frame: each pixel's back-projected point is mapped by
// `transform` and projected back into the camera, the nearest point winning a
// pixel; the masks move with their pixels (a pixel without depth keeps none).
DepthImage ApplyDepthCalibration(const Similarity& transform,
                                 const assets::CameraIntrinsics& camera, const DepthImage& depth,
                                 const std::vector<MaskImage*>& masks = {});

}  // namespace gd::retarget

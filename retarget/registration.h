#pragma once

#include <string>

#include "retarget/depth_calibration.h"

namespace gd::retarget {

struct RegistrationOptions {
  DepthCalibrationOptions initial;  // the same-pixel fit that starts it
  int stride = 2;                   // every stride-th predicted pixel in x and y
  int iterations = 60;              // closest-point rounds at most
  double max_pair_distance = 0.02;  // m: farther closest points are not pairs
  double tolerance = 1e-6;          // m: stop when no point moves more than this
};

struct RegistrationResult {
  bool registered = false;
  std::string reason;                 // why not, when not
  Similarity video_to_observation;    // camera frame C, m
  int num_points = 0, num_pairs = 0;  // predicted object points; pairs in the last round
  int iterations = 0;
  // m: the same-pixel distance before any fit; the closest-point distance
  // over the last round's pairs.
  double rms_before = 0, rms_after = 0;
};

// Stage 1: the similarity that takes the demonstration's frame 0 (its
// predicted depth back-projected on its object mask) onto the observation's
// object cloud. Generated videos start from the observation image, so frame
// 0 and the observation share the camera and the pixels; the generator may
// still have moved and rescaled the object by a little, and monocular depth
// has no metric scale. A robust same-pixel fit (CalibrateDepth) starts it;
// closest-point rounds (each a weighted Umeyama fit, pairs beyond 3 × the
// median distance or max_pair_distance dropped) then let it slide to where
// the surfaces agree. All images must have the camera's size.
RegistrationResult RegisterToObservation(const RegistrationOptions& options,
                                         const assets::CameraIntrinsics& camera,
                                         const DepthImage& predicted,
                                         const MaskImage& predicted_mask,
                                         const DepthImage& observed,
                                         const MaskImage& observed_mask);

}  // namespace gd::retarget

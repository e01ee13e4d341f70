#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "retarget/depth_image.h"
#include "retarget/human_hand.h"

namespace gd::retarget {

struct HandTrajectoryOptions {
  double huber_delta = 0.005;   // m, on point-to-plane and depth residuals
  double depth_weight = 1.0;    // of the depth-rendering term against the ICP term
  double miss_residual = 0.02;  // m charged at a hand pixel the skin does not cover
  // T_t near identity: w_r ‖ω‖² + w_t ‖t‖² (ω the rotation vector, rad; t in m),
  // on the same per-point scale as the data terms.
  double rotation_prior = 1e-4;
  double translation_prior = 1e-2;
  int icp_iterations = 6;               // correspondence rounds
  int evaluations_per_iteration = 150;  // BOBYQA evaluations per round
  int max_points = 400;                 // observed hand points used (evenly subsampled)
  int max_depth_pixels = 300;           // hand-mask pixels ray-cast per evaluation
  double scale_lower = 0.2, scale_upper = 5.0;
};

// The correction of one frame: the estimated keypoints k become
// T(σ k) = R σ k + t in the camera frame C. σ scales about the camera's
// centre, which keeps the hand's image where it was (generated videos and
// monocular estimators get depth and size wrong together); T is a small
// rigid correction.
struct HandFrameCorrection {
  bool optimised = false;
  std::string reason;  // why not, when not
  double scale = 1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int num_points = 0, num_depth_pixels = 0;
  double icp_rms_before = 0, icp_rms_after = 0;      // m, point-to-skin distances
  double depth_rms_before = 0, depth_rms_after = 0;  // m, on covered hand pixels
  double objective_after = 0;                        // the last round's, at its correspondences
  int evaluations = 0;
  double seconds = 0;

  Eigen::Vector3d Apply(const Eigen::Vector3d& p_C) const { return T * (scale * p_C); }
};

// Stage 2 for one frame: σ and T minimising
//   (1/N) Σ_j Huber(n_j · (q_j − p_j(σ, T)))              point-to-plane ICP
//   + w_d (1/M) Σ_u Huber(d_skin(u; σ, T) − d_obs(u))     depth rendering
//   + w_r ‖ω‖² + w_t ‖t‖²
// over the observed hand points q_j (the hand mask's depth, back-projected),
// with correspondences p_j, n_j on the keypoint skin (human_hand.h)
// re-found each round, and the skin ray-cast with Embree at hand-mask
// pixels. Each round is solved by NLopt's BOBYQA over (log σ, ω, t); σ
// starts from the median ratio of observed to skin depth, or from
// `previous` (the last frame's correction) when that fits better.
HandFrameCorrection OptimiseHandFrame(const HandTrajectoryOptions& options,
                                      const assets::CameraIntrinsics& camera,
                                      const HandKeypoints& keypoints_C, const DepthImage& depth,
                                      const MaskImage& hand_mask,
                                      const HandFrameCorrection* previous = nullptr);

}  // namespace gd::retarget

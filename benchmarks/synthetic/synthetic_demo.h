#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/demo_bundle.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_grasp.h"
#include "render/raycast.h"

namespace gd::benchmarks::synthetic {

// What generated and estimated demonstrations get wrong, applied to a clean
// synthetic one. `strength` scales each (0: no effect):
//  - "clean": nothing.
//  - "scale-drift": the hand's camera-frame positions (keypoints, wrist) are
//    multiplied by s(t) = 1 + strength · (0.5 + 0.5 · t / (T − 1)): the hand
//    projects to the same pixels but sits at the wrong depth and size, more
//    so as the video goes on, as generated videos lack metric scale.
//  - "noisy": per frame, keypoints jitter by N(0, (5 mm · strength)²) per axis
//    and the wrist turns by N(0, (3° · strength)²) about a random axis; the
//    wrist keypoint stays X_CW's origin.
//  - "depth-affine": depth d becomes a · d + b, a = 1 + 0.5 · strength · u,
//    b = 0.1 m · strength · v, u, v uniform in [−1, 1]: monocular depth's
//    unknown scale and shift.
//  - "single-frame": only the grasp frame is kept (an image, not a video).
//  - "hallucinating": with probability strength the hand grasps another part
//    of the object than the task's, while demo.json still names the task's.
//  - "generator-drift": the video's scene (object and hand) is moved against
//    the observation it started from, by 5 mm · strength along a random
//    direction and 3° · strength about a random axis through the object's
//    centre, then scaled by 1 ± 0.03 · strength about the camera centre
//    (the image keeps its pixels, depth and 3-D positions scale).
//  - "video-depth": a relative video depth model: depth d becomes a · d + b
//    per video, a = 1 ± 0.3 · strength, b = ±5 cm · strength (uniform),
//    and per frame a · (1 + N(0, (0.02 · strength)²)), b + N(0, (5 mm ·
//    strength)²): temporal flicker.
//  - "hand-estimator": a monocular hand estimator, right in the image and
//    wrong in depth: the hand scaled about the camera centre by 1 ± 0.15 ·
//    strength per video, slid along its rays by N(0, (1 cm · strength)²)
//    per frame, each keypoint moved N(0, (2 px · strength)²) in the image.
//  - "implausible-motion": the object's motion after the grasp turns, a
//    third of the way along it, toward 5 cm · strength below where it
//    rested, through what it rests on or in (a table, a box, a vase): the
//    long-horizon hallucination of generated videos. The grasp is unchanged.
//  - "segmentation": per frame the hand and object masks grown or shrunk by
//    up to 2 px · strength (uniform, rounded), with round(3 · strength)
//    holes of radius 3 px (the label image is changed; depth is kept).
// The sizes are chosen, not fitted to a named tool's published errors.
// The rendered hand is the demonstrator's own surface (elliptic tubes and a
// palm slab), not the capsules the hand optimiser fits.
// Draws come from the demo's seed, so a (profile, strength, seed) is one demo.
struct CorruptionProfile {
  std::string name = "clean";
  double strength = 1.0;
};
std::vector<std::string> CorruptionProfileNames();

struct SyntheticDemoOptions {
  uint64_t seed = 0;
  int num_frames = 24;
  int grasp_frame = 16;
  double lift_height = 0.05;  // m, after the grasp, when `object_motion` is empty
  // The object's motion after the grasp (a manipulation task's): its
  // origin's displacements in the object frame, reached in order by the last
  // frame (TrajectoryOptions::path_O).
  std::vector<Eigen::Vector3d> object_motion;
  // What the hand keeps out of besides the object (fixtures, the table), in
  // the object frame (SynthesisTarget::obstacles_O).
  std::vector<assets::TriangleMesh> obstacles;
  // The camera: OpenCV convention, looking at the object's bounding-box
  // centre from `camera_distance` along `view_direction_O` (from the object
  // toward the camera, object frame), image up along +z_O.
  int width = 320, height = 240;
  double focal = 320;  // px, fx = fy; principal point at the image centre
  double camera_distance = 0.6;
  Eigen::Vector3d view_direction_O{1.0, -1.2, 0.9};
  // The camera in the object's frame, when frame 0 must be a given view (the
  // observation's); it replaces camera_distance and view_direction_O.
  std::optional<Eigen::Isometry3d> X_OC;
  bool render = true;  // RGB, depth and masks; off: poses and keypoints only
  CorruptionProfile corruption;
};

// What the generator knows and a real demonstration would not tell: for
// tests and for scoring verification, written beside the bundle as
// synthetic_truth.json, never read by the pipeline.
struct SyntheticDemoTruth {
  std::string grasped_part;  // the part the hand holds (≠ bundle.part when hallucinating)
  bool hallucinated = false;
  GraspType grasp_type = GraspType::kMediumWrap;
  std::string grasp_status;                 // ToString(GraspStatus), with the reason when not ok
  std::vector<double> hand_scale;           // per bundle frame, s(t) of scale-drift (1 otherwise)
  double depth_scale = 1, depth_shift = 0;  // depth-affine's a and b (m)
  Eigen::Isometry3d X_OC = Eigen::Isometry3d::Identity();  // the camera in the object's rest frame
  // generator-drift: a point p of the observation's scene (camera frame) is
  // at drift_scale · X_drift · p in the video.
  Eigen::Isometry3d X_drift = Eigen::Isometry3d::Identity();
  double drift_scale = 1;
};

// Labels in SyntheticDemo::images: object pieces 1 + their part's index in
// MiniObject::parts, the hand this.
inline constexpr int kSyntheticHandLabel = 100;

struct SyntheticDemo {
  assets::DemoBundle bundle;
  SyntheticDemoTruth truth;
  std::vector<render::RaycastImage> images;  // one per bundle frame when rendering
};

// A synthetic demonstration of `task` on `object` (the mini suite's): the
// synthetic hand's functional grasp of the task part (synthetic_grasp.h),
// approached, held and lifted, seen by a fixed camera, then corrupted.
// Deterministic. Throws gd::InputError for an unknown profile or a task
// part the object lacks.
SyntheticDemo MakeSyntheticDemo(const MiniObject& object, const MiniTask& task,
                                const SyntheticDemoOptions& options = {});

// The bundle (WriteDemoBundle), its images as PNGs (16-bit millimetre
// depth; masks: hand and object) and synthetic_truth.json.
void WriteSyntheticDemo(const std::filesystem::path& dir, const SyntheticDemo& demo);

}  // namespace gd::benchmarks::synthetic

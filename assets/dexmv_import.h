#pragma once

// A DexMV recording (yzqin/dexmv-sim's retargeting source sequences) as a
// demonstration bundle (docs/demonstrations.md, "DexMV recordings"):
//
//   hand_pose/joints_<i>.npy          float32 21×3, metres, hand camera H
//   hand_pose/results_global_<i>.npy  float32 16×4×4, MANO joints' poses in H
//   object_pose/<i>.npy               0-d object array: {"<ycb id>": float64 3×4
//                                     [R | t], the YCB model frame in the object camera}
//
// i from 1; hand frame i pairs with object frame i (the last object frame
// has none). Hand and object were estimated in two cameras; X_OH ("hand cam
// to object cam" in dexmv's examples/visualize_retargeting.py) is the pose of
// the hand camera in the object camera, so the object in the bundle's camera
// C = H is X_CO = X_OH⁻¹ · [R | t]. The object poses are the recording's
// estimates and the bundle says so (object_poses "estimate:<tool>"). The
// recording has no images and states no intrinsics: the bundle's camera is
// all zero ("unknown"), which a bundle without images may be.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "assets/demo_bundle.h"

namespace gd::assets {

struct DexmvImportRequest {
  std::filesystem::path sequence;  // holds hand_pose/ and object_pose/
  std::string object, task, part, instruction;
  // The object_pose dicts' key; empty: their only key.
  std::string object_key;
  // X_OH; default: the transform dexmv hard-codes for its example sequences.
  Eigen::Isometry3d X_OH = DexmvExampleCameraTransform();
  // < 0: found from the recording (DexmvGraspFrame).
  int grasp_frame = -1;
  std::string pose_tool = "dexmv";  // object_poses becomes "estimate:<pose_tool>"

  static Eigen::Isometry3d DexmvExampleCameraTransform();
};

// The frame where the hand holds: among the frames before the object starts
// to move (its estimated position more than 5 cm from its median over the
// first 10 frames), the one whose five fingertips are nearest, on average,
// to the object's origin. Uses the estimates only. Throws gd::InputError when
// no frame precedes the motion.
int DexmvGraspFrame(const DemoBundle& bundle);

// Throws gd::InputError naming the file and what is wrong: a missing frame,
// a shape or dtype other than the above, a dict without the key, a
// non-finite value, a rotation that is not nearly one (|RᵀR − I| > 0.02).
DemoBundle ImportDexmvSequence(const DexmvImportRequest& request);

}  // namespace gd::assets

#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gd::assets {

// A human demonstration: what the neural stages (video generator, depth
// model, hand estimator) hand over, or what the synthetic generator makes.
// One folder per (object, task, generator, sample):
//
//   demo.json        schema 1: the fields of DemoBundle below except frames
//   frames.npz       per-frame arrays, T = frame_count, C order, stored (not
//                    deflated), float64 unless noted:
//                      X_CW          T×4×4  the wrist in the camera frame
//                      keypoints_C   T×21×3 OpenPose order, camera frame, metres
//                      hand_valid    T      uint8: 1 when the hand was found
//                      X_CO          T×4×4  the object in the camera frame (optional)
//                      mano_global_orient T×3×3, mano_hand_pose T×15×3×3,
//                      mano_betas T×10, mano_vertices_C T×778×3 (optional,
//                      all or none)
//   rgb/00000.png    optional, 8-bit RGB, one per frame
//   depth/00000.png  optional, 16-bit depth in millimetres (0 = no depth), or
//   depth.npz        key "depths", float32 T×H×W, in `depth_units` (used
//                    instead of depth/ when both are there)
//   hand_mask/00000.png, object_mask/00000.png   optional, 8-bit, nonzero = in
//
// Frames: C is the camera, OpenCV convention (x right, y down, z forward);
// W the wrist (MANO's root joint, axes of global_orient); O the object frame
// of the benchmark's asset. Units: metres, radians.
struct CameraIntrinsics {
  int width = 0, height = 0;  // pixels
  double fx = 0, fy = 0;      // pixels
  double cx = 0, cy = 0;      // pixels
};

// MANO (HaMeR's parameterisation: rotation matrices relative to the flat hand).
// Outside DemoFrame so that std::optional<DemoFrame::Mano> sees a complete
// type with its initialisers (clang insists).
struct ManoFrame {
  Eigen::Matrix3d global_orient = Eigen::Matrix3d::Identity();
  std::array<Eigen::Matrix3d, 15> hand_pose{};
  Eigen::Matrix<double, 10, 1> betas = Eigen::Matrix<double, 10, 1>::Zero();
  Eigen::Matrix<double, 3, 778> vertices_C = Eigen::Matrix<double, 3, 778>::Zero();
};

struct DemoFrame {
  Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 21> keypoints_C{};  // OpenPose order
  bool hand_valid = true;
  std::optional<Eigen::Isometry3d> X_CO;
  using Mano = ManoFrame;
  std::optional<Mano> mano;
};

struct DemoBundle {
  int schema = 1;
  std::string instruction;          // "Pick up the mug to drink from it."
  std::string task;                 // "drink"
  std::string object;               // the benchmark's object code
  std::string part;                 // the task part the demonstration should grasp
  std::string generator;            // "synthetic", "veo-2", ... (synthetic bundles say so)
  std::string prompt;               // what the generator was asked, verbatim
  std::string hand_side = "right";  // "right" or "left"
  CameraIntrinsics camera;
  int frame_count = 0;
  int grasp_frame = -1;  // the frame where the hand holds the object
  // "metres" | "millimetres" | "relative-disparity" (Video-Depth-Anything's
  // affine-invariant output) for depth.npz; PNG depth is always millimetres.
  std::string depth_units = "metres";
  bool has_rgb = false, has_depth = false, has_hand_mask = false, has_object_mask = false;
  // Whose object poses X_CO are: "none" (the bundle has none), "truth" (the
  // synthetic generator's own: diagnostics, never read by a method) or
  // "estimate:<tool>" (a pose estimator run on the video, e.g.
  // "estimate:foundationpose"; a method variant that uses them says so).
  // Optional in demo.json (absent: "none"); must agree with frames.npz.
  std::string object_poses = "none";
  std::string notes;              // free text: corruption profile, importer, ...
  std::vector<DemoFrame> frames;  // frame_count entries
  // Images are files beside demo.json (DemoImagePath), written by whoever
  // makes them (render/, importers) and checked, not held, here.
};

enum class DemoImage { kRgb, kDepth, kHandMask, kObjectMask };

// `<dir>/rgb/00042.png` and so on.
std::filesystem::path DemoImagePath(const std::filesystem::path& dir, DemoImage image, int frame);

// Writes demo.json and frames.npz (creating `dir`); the images must be there
// already or be written after. Round-trips exactly through ReadDemoBundle.
// Values are written as they are (CheckDemoBundle judges them), but the
// structure must fit the format: schema 1, frame_count ≥ 1 and as many
// frames, X_CO and MANO in every frame or none. Throws gd::InputError naming
// the path that cannot be written or the field and frame that does not fit.
void WriteDemoBundle(const std::filesystem::path& dir, const DemoBundle& bundle);

// Reads demo.json and frames.npz. Strict: demo.json holds exactly the keys
// above with their JSON types (integers for ints), hand_side and depth_units
// from their lists; frames.npz holds only the arrays above, with their shapes
// and dtypes (hand_valid may also be NumPy bool), each value 0 or 1. Throws
// gd::InputError "<dir>/<file>: <field>: [frame <t>: ]..." for the first
// thing wrong.
DemoBundle ReadDemoBundle(const std::filesystem::path& dir);

// What `gdbench demo check` reports: every problem found, in reading order
// (file, field, frame), each a full sentence starting with the path; empty
// when the bundle is sound. When ReadDemoBundle throws, its message is the
// one problem. Beyond ReadDemoBundle's checks: poses are finite with bottom
// row [0 0 0 1] and rotations (X_CW, X_CO, MANO's) orthonormal with det +1
// (1e-6), keypoints finite and the wrist keypoint at X_CW's origin (1 mm),
// MANO betas and vertices finite, the camera's size and focal lengths
// positive, grasp_frame in [0, T), every flagged image present for every
// frame with the camera's size and the expected PNG type, read from the
// signature and IHDR (rgb 8-bit colour type 2; depth 16-bit grey; masks
// 8-bit grey), or depth.npz float32 T×H×W. Frames with hand_valid false hold
// whatever the estimator left there: their hand values (X_CW, keypoints,
// MANO) are not judged.
struct DemoCheckResult {
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
};
DemoCheckResult CheckDemoBundle(const std::filesystem::path& dir);

}  // namespace gd::assets

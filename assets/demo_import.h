#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/demo_bundle.h"

namespace gd::assets {

// Importers that turn the neural stages' raw outputs (HaMeR hand estimates,
// Video-Depth-Anything depths, the generated video's frames) into a
// DemoBundle. Frames, units and conventions are those of demo_bundle.h: C is
// the full-image OpenCV camera (x right, y down, z forward), W the wrist;
// metres and radians.

// ---------------------------------------------------------------------------
// HaMeR. There is no official file format: these are the tensors of HaMeR's
// `out` dict (and of the `batch` it was run on), one frame per np.savez file,
// float32 or float64, each with or without a leading batch dimension of 1:
//
//   pred_keypoints_3d  21×3    OpenPose order, MANO frame (zero translation), m
//   pred_cam           3       [s, tx, ty], the crop camera, as the model
//                              returns it (tx not yet flipped for left hands)
//   pred_cam_t         3       optional: [tx, ty, 2f/(S·s)] as the model
//                              returns it; when present it is checked against
//                              pred_cam, and it tells a pred_cam whose tx was
//                              already flipped (demo.py flips it in place)
//   global_orient      1×3×3   rotation matrix, the wrist relative to the flat hand
//   hand_pose          15×3×3  optional, with betas and pred_vertices: MANO
//   betas              10      optional
//   pred_vertices      778×3   optional, MANO frame, m
//   box_center         2       the crop's centre in the full image, px
//   box_size           ()      the crop's side, px
//   img_size           2       [W, H] of the full image, px (integers allowed)
//   right              ()      1 for a right hand, 0 for a left (integer or bool allowed)
//
// The crop camera becomes the full-image camera as HaMeR's cam_crop_to_full
// does: f' = 5000/256·max(W, H), principal point at the image centre, and
// t_full = [2(c_x − W/2)/b + tx, 2(c_y − H/2)/b + ty, 2f'/b], b = box_size·s.
// A left hand was predicted as a mirrored right hand: its tx, keypoint and
// vertex x are negated and its rotations mirrored (M R M, M = diag(−1, 1, 1)),
// so that MANO parameters are the left model's.
struct HamerFrame {
  DemoFrame frame;  // X_CW: global_orient at the wrist keypoint; keypoints_C
  CameraIntrinsics camera;
  bool right = true;
  std::vector<std::string> notes;  // what was assumed or repaired, one sentence each
};
// Throws gd::InputError naming the file and the key for the first thing wrong.
HamerFrame ReadHamerFrame(const std::filesystem::path& npz);

// A folder of per-frame files named by frame index, `00000.npz`,
// `00001.npz`, ... with gaps where HaMeR found no hand (those frames get
// hand_valid = false). Every file must agree on img_size and on `right`.
// MANO parameters are kept only when every file has them all.
struct HamerSequence {
  std::vector<DemoFrame> frames;  // frame_count entries
  CameraIntrinsics camera;
  std::string hand_side;  // "right" or "left"
  std::vector<std::string> notes;
};
// `frame_count` < 0 means one past the last file's index. Throws
// gd::InputError naming the folder or file: no files, a name that is not a
// frame index, a file past frame_count, files that disagree.
HamerSequence ReadHamerFolder(const std::filesystem::path& dir, int frame_count = -1);

// ---------------------------------------------------------------------------
// Video-Depth-Anything. Its relative models output affine-invariant
// disparity, its metric models metres; the files do not say which, so the
// caller does: `units` is "relative-disparity" or "metres".
struct VideoDepth {
  int frame_count = 0, width = 0, height = 0;  // T, W, H (px)
  std::string units;
  std::vector<float> depths;  // T×H×W, row-major: depths[(t·H + y)·W + x]
  float At(int t, int y, int x) const {
    return depths[(static_cast<size_t>(t) * height + y) * width + x];
  }
};
// `path` is either a `*_depths.npz` (key "depths", float32 or float64,
// T×H×W) or a folder of `frame_00000.exr`, `frame_00001.exr`, ... (channel Z,
// read through OpenCV, which must have been built with OpenEXR). Every value
// must be finite and ≥ 0. Throws gd::InputError naming the file.
VideoDepth ReadVideoDepth(const std::filesystem::path& path, const std::string& units);

// Writes `<bundle_dir>/depth.npz` (key "depths", float32 T×H×W), creating the
// folder. Throws gd::InputError naming the path that cannot be written.
void WriteDemoDepth(const VideoDepth& depth, const std::filesystem::path& bundle_dir);

// ---------------------------------------------------------------------------
// Video frames: an image folder (*.png, *.jpg, *.jpeg, in name order), read
// through OpenCV's imgcodecs. Video files are not read: this build's OpenCV
// has no videoio; extract the frames first (ffmpeg -i in.mp4 %05d.png).
struct VideoFrames {
  std::vector<std::filesystem::path> files;  // one per frame, in order
  int width = 0, height = 0;                 // px, the same for every frame
  int frame_count() const { return static_cast<int>(files.size()); }
};
// Decodes every image to check it. Throws gd::InputError naming the folder
// (no images) or the file (unreadable, or a size other than the first's).
VideoFrames ListVideoFrames(const std::filesystem::path& dir);

// Writes the frames as 8-bit RGB PNGs `<bundle_dir>/rgb/00000.png`, ...
// (creating the folders). Throws gd::InputError naming the file.
void WriteDemoRgb(const VideoFrames& frames, const std::filesystem::path& bundle_dir);

// ---------------------------------------------------------------------------
struct DemoImportRequest {
  std::filesystem::path hamer_dir;             // ReadHamerFolder
  std::optional<std::filesystem::path> depth;  // ReadVideoDepth: npz or EXR folder
  std::string depth_units = "relative-disparity";
  std::optional<std::filesystem::path> frames_dir;  // ListVideoFrames
  std::string instruction, task, object, part, generator, prompt;
  int grasp_frame = 0;  // must have a hand
};

struct DemoImportResult {
  DemoBundle bundle;  // has_rgb / has_depth say what WriteDemoRgb / WriteDemoDepth should write
  std::optional<VideoDepth> depth;
  std::optional<VideoFrames> frames;
  std::vector<std::string> notes;  // also in bundle.notes
};

// The frame count is the frames folder's, else the depth's, else one past the
// last HaMeR file; the camera is HaMeR's full-image camera. Throws
// gd::InputError naming the files that disagree: frame counts, image or depth
// sizes against HaMeR's img_size, a grasp frame out of range or without a hand.
DemoImportResult ImportDemo(const DemoImportRequest& request);

}  // namespace gd::assets

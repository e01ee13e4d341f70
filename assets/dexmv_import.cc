#include "assets/dexmv_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "assets/error.h"
#include "assets/npy.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

// A numeric array of `shape`, as doubles in C order.
std::vector<double> ReadNumeric(const fs::path& path, const std::vector<int64_t>& shape) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: missing", path.string()));
  const NdArray array = ReadNpy(path);
  if (array.IsObject() || array.shape != shape) {
    NdArray expected;
    expected.shape = shape;
    throw InputError(
        fmt::format("{}: expected a numeric array of shape {}, found dtype {} shape {}",
                    path.string(), expected.ShapeString(), array.dtype, array.ShapeString()));
  }
  std::vector<double> values = array.ToDoubles();
  for (double v : values)
    if (!std::isfinite(v))
      throw InputError(fmt::format("{}: holds a non-finite value", path.string()));
  return values;
}

// The object pose [R | t] of one object_pose/<i>.npy, R made orthonormal.
Eigen::Isometry3d ReadObjectPose(const fs::path& path, const std::string& key) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: missing", path.string()));
  const NdArray array = ReadNpy(path);
  if (!array.IsObject() || array.objects.size() != 1 ||
      array.objects[0].kind() != PyValue::Kind::kDict) {
    throw InputError(
        fmt::format("{}: expected a 0-d object array holding a dict, found dtype {} shape {}",
                    path.string(), array.dtype, array.ShapeString()));
  }
  const PyValue& dict = array.objects[0];
  const PyValue* pose = nullptr;
  std::string used = key;
  if (key.empty()) {
    if (dict.Entries().size() != 1) {
      throw InputError(fmt::format("{}: the dict has {} keys; name the object's with --object-key",
                                   path.string(), dict.Entries().size()));
    }
    pose = &dict.Entries()[0].second;
    used = dict.Entries()[0].first.DebugString();
  } else {
    pose = dict.Find(key);
    if (!pose) throw InputError(fmt::format("{}: the dict has no key '{}'", path.string(), key));
  }
  if (pose->kind() != PyValue::Kind::kNdArray ||
      pose->AsNdArray().shape != std::vector<int64_t>{3, 4}) {
    throw InputError(fmt::format("{}: key {}: expected a 3×4 [R | t] array, found {}",
                                 path.string(), used, pose->DebugString()));
  }
  const std::vector<double> v = pose->AsNdArray().ToDoubles();
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = v[4 * r + c];
    t[r] = v[4 * r + 3];
  }
  if (!R.allFinite() || !t.allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 0.02 || R.determinant() < 0) {
    throw InputError(fmt::format(
        "{}: key {}: R is not a rotation (|RᵀR − I| = {:.4f}, det {:.4f})", path.string(), used,
        (R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), R.determinant()));
  }
  // The estimator's R is slightly off a rotation: the nearest one.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = t;
  return X;
}

}  // namespace

Eigen::Isometry3d DexmvImportRequest::DexmvExampleCameraTransform() {
  Eigen::Matrix4d m;
  m << -0.0178, -0.7087, -0.7053, 0.4976,  //
      0.7386, 0.4662, -0.4870, 0.3935,     //
      0.6739, -0.5296, 0.5151, 0.3154,     //
      0, 0, 0, 1;
  Eigen::Isometry3d X(m);
  // Printed to four decimals: the nearest rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(X.linear(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  return X;
}

int DexmvGraspFrame(const DemoBundle& bundle) {
  const int T = bundle.frame_count;
  std::vector<Eigen::Vector3d> p_CO;
  for (const DemoFrame& f : bundle.frames) p_CO.push_back(f.X_CO->translation());
  const int head = std::min(T, 10);
  Eigen::Vector3d start;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (int t = 0; t < head; ++t) v.push_back(p_CO[t][k]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    start[k] = v[v.size() / 2];
  }
  int moves = T;
  for (int t = 0; t < T; ++t) {
    if ((p_CO[t] - start).norm() > 0.05) {
      moves = t;
      break;
    }
  }
  int best = -1;
  double nearest = INFINITY;
  for (int t = 0; t < moves; ++t) {
    if (!bundle.frames[t].hand_valid) continue;
    double mean = 0;
    for (int tip : {4, 8, 12, 16, 20})
      mean += (bundle.frames[t].keypoints_C[tip] - p_CO[t]).norm() / 5;
    if (mean < nearest) {
      nearest = mean;
      best = t;
    }
  }
  if (best < 0)
    throw InputError("no frame with a hand precedes the object's motion: give --grasp-frame");
  return best;
}

DemoBundle ImportDexmvSequence(const DexmvImportRequest& request) {
  const fs::path hands = request.sequence / "hand_pose", objects = request.sequence / "object_pose";
  std::error_code ec;
  if (!fs::is_directory(hands, ec) || !fs::is_directory(objects, ec)) {
    throw InputError(
        fmt::format("{}: expected the folders hand_pose/ and object_pose/ of a DexMV sequence",
                    request.sequence.string()));
  }
  int count = 0;
  while (fs::is_regular_file(hands / fmt::format("joints_{}.npy", count + 1), ec)) ++count;
  if (count == 0) throw InputError(fmt::format("{}: no joints_1.npy", hands.string()));
  DemoBundle bundle;
  bundle.instruction = request.instruction;
  bundle.task = request.task;
  bundle.object = request.object;
  bundle.part = request.part;
  bundle.generator = "dexmv-recording";
  bundle.prompt = "";
  bundle.frame_count = count;
  bundle.object_poses = "estimate:" + request.pose_tool;
  const Eigen::Isometry3d X_HO_cam = request.X_OH.inverse();
  for (int i = 1; i <= count; ++i) {
    const std::vector<double> joints =
        ReadNumeric(hands / fmt::format("joints_{}.npy", i), {21, 3});
    const std::vector<double> global =
        ReadNumeric(hands / fmt::format("results_global_{}.npy", i), {16, 4, 4});
    DemoFrame frame;
    for (int k = 0; k < 21; ++k)
      frame.keypoints_C[k] = Eigen::Vector3d(joints[3 * k], joints[3 * k + 1], joints[3 * k + 2]);
    // MANO's root joint: the wrist, its axes those of the global orientation.
    Eigen::Matrix4d root;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) root(r, c) = global[4 * r + c];
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(root.topLeftCorner<3, 3>(),
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    frame.X_CW.linear() = svd.matrixU() * svd.matrixV().transpose();
    frame.X_CW.translation() = root.topRightCorner<3, 1>();
    frame.X_CO = X_HO_cam * ReadObjectPose(objects / fmt::format("{}.npy", i), request.object_key);
    bundle.frames.push_back(frame);
  }
  bundle.grasp_frame = request.grasp_frame >= 0 ? request.grasp_frame : DexmvGraspFrame(bundle);
  if (bundle.grasp_frame >= count) {
    throw InputError(fmt::format("grasp frame {} is outside the recording's {} frames",
                                 bundle.grasp_frame, count));
  }
  bundle.notes = fmt::format(
      "imported from the DexMV recording {} ({} frames; object poses: the recording's estimates in "
      "its object camera, brought into the hand camera by X_OH; no MANO vertices, images or "
      "intrinsics in the recording; grasp frame {})",
      request.sequence.filename().string(), count,
      request.grasp_frame >= 0
          ? fmt::format("{}, given", bundle.grasp_frame)
          : fmt::format("{}, found: nearest fingertips before the object moves",
                        bundle.grasp_frame));
  return bundle;
}

}  // namespace gd::assets

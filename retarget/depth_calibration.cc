#include "retarget/depth_calibration.h"

#include <chrono>
#include <cmath>

namespace gd::retarget {

DepthCalibrationResult CalibrateDepth(const DepthCalibrationOptions& options,
                                      const assets::CameraIntrinsics& camera,
                                      const DepthImage& predicted, const MaskImage& object_mask,
                                      const DepthImage& observed) {
  const auto start = std::chrono::steady_clock::now();
  DepthCalibrationResult result;
  if (predicted.width != camera.width || observed.width != camera.width ||
      object_mask.width != camera.width || predicted.height != camera.height ||
      observed.height != camera.height || object_mask.height != camera.height) {
    result.reason = "the predicted depth, the object mask and the observed depth differ in size";
    return result;
  }
  std::vector<Eigen::Vector3d> from, to;
  for (int v = 0; v < camera.height; v += options.stride) {
    for (int u = 0; u < camera.width; u += options.stride) {
      if (!object_mask.At(u, v)) continue;
      const double zp = predicted.At(u, v), zo = observed.At(u, v);
      if (zp <= 0 || zo <= 0) continue;
      from.push_back(BackProject(camera, u, v, zp));
      to.push_back(BackProject(camera, u, v, zo));
    }
  }
  result.num_points = static_cast<int>(from.size());
  if (from.size() < 10) {
    result.reason = "fewer than 10 object pixels with both depths";
    return result;
  }
  Eigen::Matrix3Xd x(3, from.size()), y(3, to.size());
  for (size_t i = 0; i < from.size(); ++i) {
    x.col(i) = from[i];
    y.col(i) = to[i];
  }
  RobustFitOptions fit = options.fit;
  if (!options.robust) fit.iterations = 0;
  const RobustFitResult robust = FitSimilarityRobust(x, y, fit);
  result.predicted_to_observed = robust.transform;
  result.num_inliers = robust.num_inliers;
  double before = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (robust.weights(i) > 0.5) before += (y.col(i) - x.col(i)).squaredNorm();
  result.rms_before = robust.num_inliers > 0 ? std::sqrt(before / robust.num_inliers) : 0;
  result.rms_after = robust.rms_inliers;
  result.calibrated = true;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

DepthImage ApplyDepthCalibration(const Similarity& transform,
                                 const assets::CameraIntrinsics& camera, const DepthImage& depth,
                                 const std::vector<MaskImage*>& masks) {
  DepthImage out{depth.width, depth.height, std::vector<float>(depth.depth.size(), 0.0f)};
  std::vector<MaskImage> moved;
  for (const MaskImage* mask : masks)
    moved.push_back({mask->width, mask->height, std::vector<uint8_t>(mask->in.size(), 0)});
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const float z = depth.At(u, v);
      if (z <= 0) continue;
      const Eigen::Vector3d p = transform(BackProject(camera, u, v, z));
      if (p.z() <= 0) continue;
      const long uu = std::lround(camera.fx * p.x() / p.z() + camera.cx);
      const long vv = std::lround(camera.fy * p.y() / p.z() + camera.cy);
      if (uu < 0 || vv < 0 || uu >= depth.width || vv >= depth.height) continue;
      const size_t to = static_cast<size_t>(vv) * depth.width + uu;
      if (out.depth[to] > 0 && out.depth[to] <= p.z()) continue;
      out.depth[to] = static_cast<float>(p.z());
      const size_t from = static_cast<size_t>(v) * depth.width + u;
      for (size_t k = 0; k < masks.size(); ++k) moved[k].in[to] = masks[k]->in[from];
    }
  }
  for (size_t k = 0; k < masks.size(); ++k) *masks[k] = std::move(moved[k]);
  return out;
}

}  // namespace gd::retarget

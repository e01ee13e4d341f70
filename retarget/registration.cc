#include "retarget/registration.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace gd::retarget {
namespace {

using Eigen::Vector3d;

// Points in cubic cells of side `cell`, for closest-point queries within it.
class PointGrid {
 public:
  PointGrid(const std::vector<Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (size_t i = 0; i < points.size(); ++i) cells_[Key(Cell(points[i]))].push_back(i);
  }

  // The closest point within one cell of p's, or −1.
  int Closest(const Vector3d& p, double* distance) const {
    const Eigen::Vector3i c = Cell(p);
    int best = -1;
    double best_d2 = cell_ * cell_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (size_t i : it->second) {
            const double d2 = (points_[i] - p).squaredNorm();
            if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(i);
          }
        }
    *distance = std::sqrt(best_d2);
    return best;
  }

 private:
  Eigen::Vector3i Cell(const Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)),
            static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x() & 0x1fffff) << 42) |
           (static_cast<int64_t>(c.y() & 0x1fffff) << 21) | static_cast<int64_t>(c.z() & 0x1fffff);
  }
  const std::vector<Vector3d>& points_;
  double cell_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

std::vector<Vector3d> Cloud(const assets::CameraIntrinsics& camera, const DepthImage& depth,
                            const MaskImage& mask, int stride) {
  std::vector<Vector3d> cloud;
  for (int v = 0; v < camera.height; v += stride)
    for (int u = 0; u < camera.width; u += stride)
      if (mask.At(u, v) && depth.At(u, v) > 0)
        cloud.push_back(BackProject(camera, u, v, depth.At(u, v)));
  return cloud;
}

}  // namespace

RegistrationResult RegisterToObservation(const RegistrationOptions& options,
                                         const assets::CameraIntrinsics& camera,
                                         const DepthImage& predicted,
                                         const MaskImage& predicted_mask,
                                         const DepthImage& observed,
                                         const MaskImage& observed_mask) {
  RegistrationResult result;
  for (const auto* size :
       {&predicted.width, &observed.width, &predicted_mask.width, &observed_mask.width}) {
    if (*size != camera.width) {
      result.reason = "the demonstration's frame 0 and the observation differ in size";
      return result;
    }
  }
  if (predicted.height != camera.height || observed.height != camera.height ||
      predicted_mask.height != camera.height || observed_mask.height != camera.height) {
    result.reason = "the demonstration's frame 0 and the observation differ in size";
    return result;
  }
  // The same-pixel start, on the pixels both masks hold.
  MaskImage both = predicted_mask;
  for (size_t i = 0; i < both.in.size(); ++i) both.in[i] = both.in[i] && observed_mask.in[i];
  const DepthCalibrationResult start =
      CalibrateDepth(options.initial, camera, predicted, both, observed);
  if (!start.calibrated) {
    result.reason = "frame 0 and the observation share too few object pixels: " + start.reason;
    return result;
  }
  const std::vector<Vector3d> source = Cloud(camera, predicted, predicted_mask, options.stride);
  const std::vector<Vector3d> target = Cloud(camera, observed, observed_mask, 1);
  result.num_points = static_cast<int>(source.size());
  result.rms_before = start.rms_before;
  const PointGrid grid(target, options.max_pair_distance);
  Similarity S = start.predicted_to_observed;
  std::vector<double> distances(source.size());
  std::vector<int> closest(source.size());
  for (int round = 0; round < options.iterations; ++round) {
    std::vector<double> found;
    for (size_t i = 0; i < source.size(); ++i) {
      closest[i] = grid.Closest(S(source[i]), &distances[i]);
      if (closest[i] >= 0) found.push_back(distances[i]);
    }
    if (found.size() < 10) {
      result.reason = "fewer than 10 closest-point pairs within max_pair_distance";
      return result;
    }
    std::nth_element(found.begin(), found.begin() + found.size() / 2, found.end());
    const double limit = std::max(3 * found[found.size() / 2], 1e-4);
    Eigen::Matrix3Xd x(3, source.size()), y(3, source.size());
    Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(source.size()));
    double sum = 0;
    int pairs = 0;
    for (size_t i = 0; i < source.size(); ++i) {
      x.col(i) = source[i];
      y.col(i) = closest[i] >= 0 ? target[closest[i]] : Vector3d(S(source[i]));
      if (closest[i] >= 0 && distances[i] <= limit) {
        w(i) = 1;
        sum += distances[i] * distances[i];
        ++pairs;
      }
    }
    const double rms = std::sqrt(sum / std::max(1, pairs));
    result.rms_after = rms;
    result.num_pairs = pairs;
    result.iterations = round + 1;
    const Similarity next = FitSimilarity(x, y, w, options.initial.fit.with_scale);
    double moved = 0;
    for (const Vector3d& p : source) moved = std::max(moved, (next(p) - S(p)).norm());
    S = next;
    if (moved < options.tolerance) break;
  }
  result.video_to_observation = S;
  result.registered = true;
  return result;
}

}  // namespace gd::retarget

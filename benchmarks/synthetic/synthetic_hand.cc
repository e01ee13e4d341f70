#include "benchmarks/synthetic/synthetic_hand.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "assets/error.h"

namespace gd::benchmarks::synthetic {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180;

// Per digit at Scale 1 (m): where its first keypoint lies in W on the flat
// hand (the thumb's CMC, a finger's MCP), its three phalanx-like segments in
// order (for the thumb: metacarpal, proximal, distal to the tip), and the skin
// radius of its four bones (base bone inside the palm first). Typical adult
// values: phalanges in the proportions of a 19 cm hand, finger thickness
// 15-20 mm at the proximal phalanx, thinner toward the tip.
struct DigitGeometry {
  Vector3d p_W_base;
  std::array<double, 3> lengths;
  std::array<double, 4> radii;
};

const std::array<DigitGeometry, kNumDigits> kDigits = {{
    {{0.030, 0.020, -0.012}, {0.046, 0.032, 0.026}, {0.013, 0.012, 0.0105, 0.0095}},  // thumb
    {{0.092, 0.024, 0.0}, {0.041, 0.024, 0.021}, {0.011, 0.0095, 0.0085, 0.0075}},    // index
    {{0.095, 0.0, 0.0}, {0.045, 0.028, 0.023}, {0.011, 0.0098, 0.0088, 0.0078}},      // middle
    {{0.089, -0.019, 0.0}, {0.042, 0.027, 0.023}, {0.011, 0.0092, 0.0083, 0.0073}},   // ring
    {{0.081, -0.036, 0.0}, {0.033, 0.019, 0.020}, {0.010, 0.0082, 0.0074, 0.0066}},   // pinky
}};

// The flat thumb's direction: in the palm plane, 40 degrees from +x to +y.
constexpr double kThumbRestAngle = 40 * kDeg;
// The thumb's MCP and IP flex about an axis turned 45 degrees about the
// thumb's long axis, so its pad curls toward the finger pads: a fixed stand-in
// for the pronation the CMC joint couples to opposition.
constexpr double kThumbPronation = -45 * kDeg;

constexpr double kPadFraction = 0.6;  // along the distal capsule's axis
constexpr double kPalmAlong = 0.060;  // m along the middle metacarpal, Scale 1

Matrix3d Rx(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// Segment frames of one digit in W: the rotation each of its three segments
// has (x along the segment, flexion about y, flexing toward -z).
std::array<Matrix3d, 3> DigitFrames(int d, const HandJoints& q) {
  const auto j = [&](int k) { return q[4 * d + k]; };
  std::array<Matrix3d, 3> frames;
  if (d == 0) {
    frames[0] = Rz(kThumbRestAngle) * Rz(-j(0)) * Ry(j(1)) * Rx(kThumbPronation);
    frames[1] = frames[0] * Ry(j(2));
    frames[2] = frames[1] * Ry(j(3));
  } else {
    frames[0] = Rz(j(0)) * Ry(j(1));
    frames[1] = frames[0] * Ry(j(2));
    frames[2] = frames[1] * Ry(j(3));
  }
  return frames;
}

}  // namespace

SyntheticHand::SyntheticHand(double scale) : scale_(scale) {
  if (!(scale >= 0.5 && scale <= 2)) {
    throw InputError(fmt::format("synthetic hand: scale {} is outside [0.5, 2]", scale));
  }
  lower_.setZero();
  upper_.setZero();
  lower_.segment<4>(0) << -20 * kDeg, 0, -10 * kDeg, -15 * kDeg;
  upper_.segment<4>(0) << 50 * kDeg, 70 * kDeg, 55 * kDeg, 80 * kDeg;
  for (int d = 1; d < kNumDigits; ++d) {
    lower_.segment<4>(4 * d) << -20 * kDeg, -20 * kDeg, 0, 0;
    upper_.segment<4>(4 * d) << 20 * kDeg, 90 * kDeg, 100 * kDeg, 80 * kDeg;
  }
}

double SyntheticHand::BoneLength(int k) const {
  if (k < 1 || k >= kNumKeypoints) {
    throw InputError(fmt::format("synthetic hand: no bone {} (bones are 1..20)", k));
  }
  const DigitGeometry& digit = kDigits[(k - 1) / 4];
  const int segment = (k - 1) % 4;
  return scale_ * (segment == 0 ? digit.p_W_base.norm() : digit.lengths[segment - 1]);
}

HandJoints SyntheticHand::Clamp(const HandJoints& q) const {
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

Keypoints SyntheticHand::ForwardKinematics(const Eigen::Isometry3d& X_OW,
                                           const HandJoints& q) const {
  return Pose(X_OW, q).keypoints;
}

HandShape SyntheticHand::Pose(const Eigen::Isometry3d& X_OW, const HandJoints& q_raw) const {
  const HandJoints q = Clamp(q_raw);
  const Matrix3d R_OW = X_OW.linear();
  HandShape shape;
  shape.keypoints[0] = X_OW.translation();
  for (int d = 0; d < kNumDigits; ++d) {
    const DigitGeometry& digit = kDigits[d];
    const std::array<Matrix3d, 3> R_W = DigitFrames(d, q);
    const int k0 = 4 * d + 1;
    Vector3d p_W = scale_ * digit.p_W_base;
    shape.keypoints[k0] = X_OW * p_W;
    for (int s = 0; s < 3; ++s) {
      p_W += scale_ * digit.lengths[s] * R_W[s].col(0);
      shape.keypoints[k0 + s + 1] = X_OW * p_W;
    }
    for (int s = 0; s < 4; ++s) {
      const int bone = k0 + s;
      Capsule& capsule = shape.capsules[bone - 1];
      capsule.bone = bone;
      capsule.radius = scale_ * digit.radii[s];
      capsule.p_start = shape.keypoints[ParentKeypoint(bone)];
      capsule.p_end = shape.keypoints[bone];
    }
    // The tip keypoint is the end of the skin, so the distal capsule's axis
    // stops one radius short of it.
    Capsule& distal = shape.capsules[k0 + 2];
    const Vector3d x_O = R_OW * R_W[2].col(0);
    distal.p_end -= distal.radius * x_O;
    const Vector3d n_O = -(R_OW * R_W[2].col(2));
    shape.pad_normals[d] = n_O;
    shape.pads[d] =
        distal.p_start + kPadFraction * (distal.p_end - distal.p_start) + distal.radius * n_O;
  }
  const double palm_radius = scale_ * kDigits[2].radii[0];
  shape.palm = X_OW * Vector3d(scale_ * kPalmAlong, 0, -palm_radius);
  shape.palm_normal = -R_OW.col(2);
  return shape;
}

double CapsuleSignedDistance(const Capsule& capsule, const metrics::ObjectDistance& object,
                             double spacing) {
  if (!(spacing > 0)) {
    throw InputError(fmt::format("capsule distance: spacing {} must be positive", spacing));
  }
  const double length = (capsule.p_end - capsule.p_start).norm();
  const int n = static_cast<int>(std::ceil(length / spacing)) + 1;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    const Vector3d p = capsule.p_start + t * (capsule.p_end - capsule.p_start);
    best = std::min(best, object.SignedDistance(p) - capsule.radius);
  }
  return best;
}

double SkinSignedDistance(const HandShape& hand, const metrics::ObjectDistance& object,
                          double spacing) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& capsule : hand.capsules) {
    best = std::min(best, CapsuleSignedDistance(capsule, object, spacing));
  }
  return best;
}

}  // namespace gd::benchmarks::synthetic

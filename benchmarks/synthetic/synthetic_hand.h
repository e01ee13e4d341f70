#pragma once

#include <Eigen/Geometry>
#include <array>

#include "metrics/object_distance.h"

namespace gd::benchmarks::synthetic {

// A synthetic right human hand: a 21-keypoint skeleton in OpenPose order
// (0 wrist; thumb 1 CMC, 2 MCP, 3 IP, 4 tip; index 5 MCP, 6 PIP, 7 DIP, 8 tip;
// middle 9-12; ring 13-16; pinky 17-20), 20 joint angles, and a skin of one
// capsule per bone. It stands in for a hand estimator's output in synthetic
// demonstrations; it is not MANO.
//
// Wrist frame W (right-handed), origin at the wrist keypoint:
//   +x from the wrist toward the middle finger's MCP (distal),
//   +y toward the thumb (radial),
//   +z out of the back of the hand (dorsal); the palm faces -z.
// At zero angles the hand is flat: the four fingers point along +x in the
// z = 0 plane, the thumb lies in the palm plane at 40 degrees from +x toward
// +y. Flexion curls a digit toward the palm (-z).
//
// Sizes: typical adult values for a hand about 19 cm long (wrist to middle
// fingertip) and 8 cm across the knuckles, at Scale 1; every length and radius
// scales with Scale. Units: metres, radians.

inline constexpr int kNumKeypoints = 21;
inline constexpr int kNumJoints = 20;
inline constexpr int kNumDigits = 5;
inline constexpr int kNumBones = kNumKeypoints - 1;

enum class Digit { kThumb = 0, kIndex, kMiddle, kRing, kPinky };

// Four joints per digit, digit d's at 4*d:
//   thumb:   CMC flexion (in the palm plane, toward the fingers), CMC
//            abduction (out of the palm plane, to the palm side), MCP flexion,
//            IP flexion;
//   fingers: MCP abduction (positive toward the thumb), MCP flexion, PIP
//            flexion, DIP flexion.
using HandJoints = Eigen::Matrix<double, kNumJoints, 1>;

constexpr int JointIndex(Digit digit, int k) { return 4 * static_cast<int>(digit) + k; }

// The keypoint a digit's tip is (4, 8, 12, 16, 20).
constexpr int TipKeypoint(Digit digit) { return 4 * static_cast<int>(digit) + 4; }

// The parent of keypoint k (1..20) in the skeleton: 0 for the first keypoint
// of each digit, k - 1 otherwise. Bone k joins ParentKeypoint(k) to k.
constexpr int ParentKeypoint(int k) { return (k - 1) % 4 == 0 ? 0 : k - 1; }

using Keypoints = std::array<Eigen::Vector3d, kNumKeypoints>;

// The skin around bone `bone` (1..20, named by its child keypoint): the points
// within `radius` of the segment p_start..p_end.
struct Capsule {
  Eigen::Vector3d p_start = Eigen::Vector3d::Zero(), p_end = Eigen::Vector3d::Zero();
  double radius = 0;
  int bone = 0;
};

// A posed hand, all in the frame of the X_OW it was posed at (O: the object).
struct HandShape {
  Keypoints keypoints;
  std::array<Capsule, kNumBones> capsules;  // capsules[k - 1] skins bone k
  // Each digit's fingertip pad: on the distal capsule's surface, 60 % of the
  // way from its base, on the side the digit flexes toward.
  std::array<Eigen::Vector3d, kNumDigits> pads;
  std::array<Eigen::Vector3d, kNumDigits> pad_normals;  // unit, out of the skin
  // The centre of the palm on its surface, over the middle metacarpal.
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();
  Eigen::Vector3d palm_normal = Eigen::Vector3d::Zero();  // -z_W
};

class SyntheticHand {
 public:
  // Throws gd::InputError unless 0.5 <= scale <= 2.
  explicit SyntheticHand(double scale = 1.0);

  double scale() const { return scale_; }

  // The length of bone k (1..20) at this scale, m: the wrist-to-CMC and
  // wrist-to-MCP bones are rigid (the carpals and metacarpals inside the
  // palm), the others are phalanges.
  double BoneLength(int k) const;

  // Anatomical ranges of active motion, typical adult values (rad):
  //   finger MCP abduction [-20, 20] deg, MCP flexion [-20 (hyperextension),
  //   90], PIP [0, 100], DIP [0, 80];
  //   thumb CMC flexion [-20, 50], CMC abduction [0, 70], MCP [-10, 55],
  //   IP [-15, 80].
  const HandJoints& lower_limits() const { return lower_; }
  const HandJoints& upper_limits() const { return upper_; }
  HandJoints Clamp(const HandJoints& q) const;

  // Forward kinematics: keypoints in O for the wrist at X_OW and joints q,
  // clamped to the limits first.
  Keypoints ForwardKinematics(const Eigen::Isometry3d& X_OW, const HandJoints& q) const;

  // Keypoints, capsules, pads and palm point in O (q clamped first).
  HandShape Pose(const Eigen::Isometry3d& X_OW, const HandJoints& q) const;

 private:
  double scale_;
  HandJoints lower_, upper_;
};

// The signed distance (m) from a capsule's surface to the object: > 0 the gap,
// < 0 the deepest penetration, taken over points along the axis at most
// `spacing` apart (so exact to about spacing^2 / (8 * radius)).
double CapsuleSignedDistance(const Capsule& capsule, const metrics::ObjectDistance& object,
                             double spacing = 0.002);

// The least CapsuleSignedDistance over the hand's skin.
double SkinSignedDistance(const HandShape& hand, const metrics::ObjectDistance& object,
                          double spacing = 0.002);

}  // namespace gd::benchmarks::synthetic

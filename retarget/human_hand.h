#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "assets/mesh.h"

namespace gd::retarget {

// 21 hand keypoints in OpenPose order (0 wrist; thumb 1-4; index 5-8;
// middle 9-12; ring 13-16; little 17-20), in any frame, metres.
using HandKeypoints = std::array<Eigen::Vector3d, 21>;

// The keypoint a bone ends at is its index k (1..20); it starts at this one.
constexpr int BoneParent(int k) { return (k - 1) % 4 == 0 ? 0 : k - 1; }

// A skin around the keypoint skeleton, for fitting keypoints to observed
// hand depth: one capsule per bone, radius a typical adult value for that
// bone (metacarpals 11 mm, proximal 10, middle 9, distal 8; thumb 2 mm more)
// times the hand's size relative to a typical hand (wrist to middle MCP
// 9.5 cm). It is not MANO: estimators that give vertices could use those.
struct KeypointSkin {
  std::array<Eigen::Vector3d, 20> start, end;  // bone k at index k − 1
  std::array<double, 20> radius;
};
KeypointSkin MakeKeypointSkin(const HandKeypoints& keypoints);
// The skin as one triangle mesh (capsules), for ray casting.
assets::TriangleMesh SkinMesh(const KeypointSkin& skin, int segments = 8);

// The palm frame P of a right hand, from the keypoints alone (so it does
// not depend on an estimator's wrist convention): origin at the palm's
// centre (half-way from the wrist to the four finger MCPs' mean, pushed
// 1 cm × hand size out of the palm), +x from the wrist toward the middle
// MCP, +z the palm normal (out of the palm, toward what it holds), +y = z × x.
// It plays the robot grasp frame G's part. A left hand gets the mirror
// image's normal (`right_hand` false).
Eigen::Isometry3d PalmFrame(const HandKeypoints& keypoints, bool right_hand = true);

}  // namespace gd::retarget

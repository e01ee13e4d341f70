#include "retarget/human_hand.h"

namespace gd::retarget {

namespace {
double HandSize(const HandKeypoints& k) { return (k[9] - k[0]).norm() / 0.095; }
}  // namespace

KeypointSkin MakeKeypointSkin(const HandKeypoints& keypoints) {
  KeypointSkin skin;
  const double size = HandSize(keypoints);
  for (int k = 1; k <= 20; ++k) {
    const int segment = (k - 1) % 4;  // 0 metacarpal … 3 distal
    const double base = segment == 0 ? 0.011 : segment == 1 ? 0.010 : segment == 2 ? 0.009 : 0.008;
    const double thumb = k <= 4 ? 0.002 : 0.0;
    skin.start[k - 1] = keypoints[BoneParent(k)];
    skin.end[k - 1] = keypoints[k];
    skin.radius[k - 1] = size * (base + thumb);
  }
  return skin;
}

assets::TriangleMesh SkinMesh(const KeypointSkin& skin, int segments) {
  assets::TriangleMesh mesh;
  for (int b = 0; b < 20; ++b) {
    const assets::TriangleMesh capsule =
        assets::CapsuleMesh(skin.start[b], skin.end[b], skin.radius[b], segments);
    const int offset = static_cast<int>(mesh.vertices.cols());
    mesh.vertices.conservativeResize(3, offset + capsule.vertices.cols());
    mesh.vertices.rightCols(capsule.vertices.cols()) = capsule.vertices;
    const int faces = static_cast<int>(mesh.faces.cols());
    mesh.faces.conservativeResize(3, faces + capsule.faces.cols());
    mesh.faces.rightCols(capsule.faces.cols()) = capsule.faces.array() + offset;
  }
  return mesh;
}

Eigen::Isometry3d PalmFrame(const HandKeypoints& k, bool right_hand) {
  const Eigen::Vector3d mcp_mean = (k[5] + k[9] + k[13] + k[17]) / 4;
  Eigen::Vector3d x = (k[9] - k[0]).normalized();
  // Index MCP minus little MCP points to the thumb's side; for a right hand
  // (that side) × (distal) is the palm normal.
  Eigen::Vector3d z = (k[5] - k[17]).cross(x);
  if (!right_hand) z = -z;
  z = (z - z.dot(x) * x).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = 0.5 * (k[0] + mcp_mean) + 0.01 * HandSize(k) * z;
  return X;
}

}  // namespace gd::retarget

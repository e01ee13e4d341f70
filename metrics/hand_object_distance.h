#pragma once

#include <mujoco/mujoco.h>

#include <vector>

#include "assets/scene.h"
#include "metrics/object_distance.h"

namespace gd::metrics {

// The object's pose in the world, from the scene's object body in `d`.
Eigen::Isometry3d ObjectPose(const assets::CompiledScene& scene, const mjData* d);

// Signed distance (m) of a hand body's colliding geoms to the object: the
// smallest over its geoms, so a negative value is the deepest penetration.
double BodySignedDistance(const assets::CompiledScene& scene, const mjData* d, int body,
                          const ObjectDistance& object);

// BodySignedDistance for each of the hand's fingertip bodies, in
// HandModel::fingertips order.
std::vector<double> FingertipSignedDistances(const assets::CompiledScene& scene, const mjData* d,
                                             const ObjectDistance& object);

}  // namespace gd::metrics

#include "metrics/hand_object_distance.h"

#include <algorithm>
#include <limits>

namespace gd::metrics {

Eigen::Isometry3d ObjectPose(const assets::CompiledScene& scene, const mjData* d) {
  const int b = scene.layout.object_body;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() << d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2];
  X_WO.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * b);
  return X_WO;
}

double BodySignedDistance(const assets::CompiledScene& scene, const mjData* d, int body,
                          const ObjectDistance& object) {
  const mjModel* m = scene.model.get();
  const Eigen::Isometry3d X_OW = ObjectPose(scene, d).inverse();
  double distance = std::numeric_limits<double>::infinity();
  for (int g : scene.layout.hand_geoms) {
    if (m->geom_bodyid[g] == body)
      distance = std::min(distance, object.GeomSignedDistance(m, d, g, X_OW));
  }
  return distance;
}

std::vector<double> FingertipSignedDistances(const assets::CompiledScene& scene, const mjData* d,
                                             const ObjectDistance& object) {
  std::vector<double> distances;
  for (int body : scene.layout.fingertip_body)
    distances.push_back(BodySignedDistance(scene, d, body, object));
  return distances;
}

}  // namespace gd::metrics

#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "assets/mujoco_util.h"
#include "render/mujoco_renderer.h"

namespace gd::testing {

// A known scene: the object is the box |x| ≤ 0.05, |y| ≤ 0.04, |z| ≤ 0.03 m
// at the origin, made of two boxes split at y = 0 (the +y one is the "task
// part"); the "hand" is a sphere of radius 0.02 m at (0, 0, 0.06). The model's
// own off-screen buffer is 64×48, smaller than the tests' images, so the
// renderer must size it.
struct BoxScene {
  assets::ModelPtr model;
  assets::DataPtr data;
  int object_body = -1, hand_body = -1, part_geom = -1;
  std::vector<int> labels;  // hand / object, no part

  BoxScene() {
    assets::InstallMujocoHandlers();
    model = assets::CompileMjcf(R"(
<mujoco>
  <visual><global offwidth="64" offheight="48"/></visual>
  <worldbody>
    <body name="object">
      <geom name="object_a" type="box" size="0.05 0.02 0.03" pos="0 -0.02 0" rgba="0.8 0.6 0.4 1"/>
      <geom name="object_part" type="box" size="0.05 0.02 0.03" pos="0 0.02 0" rgba="0.9 0.3 0.2 1"/>
    </body>
    <body name="hand" pos="0 0 0.06">
      <geom name="palm" type="sphere" size="0.02" rgba="0.3 0.5 0.9 1"/>
    </body>
  </worldbody>
</mujoco>)",
                                {}, "render test scene");
    data.reset(mj_makeData(model.get()));
    mj_forward(model.get(), data.get());
    object_body = assets::BodyId(model.get(), "object");
    hand_body = assets::BodyId(model.get(), "hand");
    part_geom = mj_name2id(model.get(), mjOBJ_GEOM, "object_part");
    labels = render::GeomLabels(model.get(), hand_body, object_body);
  }

  // A camera on +X at `distance` from the origin, looking at it, image up +Z.
  static Eigen::Isometry3d LookFromFront(double distance) {
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear().col(0) = Eigen::Vector3d::UnitY();   // right
    X_WC.linear().col(1) = -Eigen::Vector3d::UnitZ();  // down
    X_WC.linear().col(2) = -Eigen::Vector3d::UnitX();  // forward
    X_WC.translation() = Eigen::Vector3d(distance, 0, 0);
    return X_WC;
  }
};

}  // namespace gd::testing

#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "assets/hand_model.h"
#include "assets/mesh.h"

namespace gd::assets {

// A rigid object's own mass properties: mass (kg), the centre of mass p_OC
// (m, frame O) and the inertia tensor about it with axes parallel to O
// (kg m², off-diagonal terms −∫xy dm, as MuJoCo's fullinertia takes them).
struct MassProperties {
  double mass_kg = 0;
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();

  MassProperties Scaled(double scale) const;  // the object made `scale` times larger, same density
};

// A rigid object as MuJoCo sees it: convex pieces in the object frame O, in
// metres (already scaled). MuJoCo collides with each piece's convex hull.
struct SceneObject {
  std::string name = "object";
  std::vector<TriangleMesh> pieces;
  double mass_kg = 0.1;  // spread over the pieces by volume, unless `inertia` is set
  std::optional<MassProperties> inertia;  // the object's own (mass_kg is then ignored)
  double friction = 1.0;                  // sliding; rolling 0.0001
  double torsional_friction = 0.005;
  double solref_timeconst = 0.02;  // s, MuJoCo solref[0] (damping ratio 1)
  double solimp_dmin = 0.9;        // MuJoCo solimp[0] (dmax 0.95, width 1 mm)
};

// Contact parameters for every colliding hand geom, each applied where > 0
// (else as the hand's file has them): sliding and torsional friction,
// solref[0] (s, damping ratio 1), solimp (dmin, dmax, width in m).
struct HandContact {
  double friction = 0, torsional_friction = 0, solref_timeconst = 0;
  double solimp_dmin = 0, solimp_dmax = 0, solimp_width = 0;
};

enum class HandMount {
  kFree,   // a free joint at the root, moved by forces or by setting qpos
  kMocap,  // a free joint welded to a mocap body, which the protocol moves
};

// Physics and composition settings; every field is echoed into the run config.
struct SceneOptions {
  double timestep = 0.002;           // s
  Eigen::Vector3d gravity{0, 0, 0};  // m/s², in the world frame (= object frame at rest)
  std::string integrator = "implicit";
  std::string cone = "elliptic";
  double impratio = 1.0;
  int noslip_iterations = 0;
  int solver_iterations = 100;
  HandMount mount = HandMount::kMocap;
  // The mocap weld's solref[0] (s, damping ratio 1) and solimp (dmin, dmax,
  // width m; 0: MuJoCo's defaults).
  double mount_solref_timeconst = 0.01;
  double mount_solimp_dmin = 0, mount_solimp_dmax = 0, mount_solimp_width = 0;
  bool position_actuators = true;  // one position actuator per hand joint, gains from `control`
  HandControl control;
  HandContact hand_contact;
  bool object_free = true;  // a free joint on the object; fixed in the world otherwise
  // A slide instead of the free joint (a tissue in its box's slot): along the
  // unit axis_W through the object's rest pose, from 0 to range m, with dry
  // friction (MuJoCo's frictionloss, N) resisting the motion.
  struct ObjectSlide {
    Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();
    double range = 0.3;
    double frictionloss = 0;
  };
  std::optional<ObjectSlide> object_slide;
  // Static convex pieces in the world frame (a vase, a pot, a tissue box),
  // colliding with the object and the hand, with the object's contact
  // parameters, as the support does.
  std::vector<TriangleMesh> fixtures;
  // A support surface: the plane z = support_z of the world (a table under
  // the object), with the object's friction, colliding with the object and
  // the hand; none when unset.
  std::optional<double> support_z;
  // 2.2.2 sizes its buffers up front, some quadratic in njmax (2000 rows make
  // every mjData cost 0.1 s); a full buffer raises mjWARN_CNSTRFULL/CONTACTFULL.
  int njmax = 600;      // constraint rows
  int nconmax = 200;    // contacts
  int nstack = 500000;  // mjtNums (4 MB)
};

// Indices into the compiled scene, found once.
struct SceneLayout {
  int hand_root_body = -1;
  int hand_root_qpos = -1;  // 7 numbers: position, then quaternion (w, x, y, z)
  int hand_root_dof = -1;
  int hand_mocap = -1;               // mocap index, or -1
  std::vector<int> hand_joint_qpos;  // per HandModel::joints
  std::vector<int> hand_joint_dof;
  std::vector<int> hand_actuator;  // per HandModel::joints, -1 when unactuated
  int object_body = -1;
  int object_qpos = -1;  // -1 when the object is fixed
  int object_dof = -1;
  bool object_slides = false;  // object_qpos is a slide's one number, not a free joint's 7
  std::vector<int> object_geoms;
  std::vector<int> hand_geoms;      // colliding hand geoms
  std::vector<int> fingertip_body;  // per HandModel::fingertips
  int support_geom = -1;            // the support plane, or -1
  std::vector<int> fixture_geoms;   // SceneOptions::fixtures, in order
};

// A compiled (hand, object, options) model, shared read-only between threads.
struct CompiledScene {
  ModelPtr model;
  SceneLayout layout;
  std::string mjcf;  // the generated document, for debugging and provenance
};

// Generates the scene MJCF and the files it refers to.
std::string ComposeSceneMjcf(const HandModel& hand, const SceneObject& object,
                             const SceneOptions& options,
                             std::map<std::string, std::string>& files);

// Composes and compiles. Throws gd::InputError when the hand, the object or
// their combination does not compile.
std::shared_ptr<const CompiledScene> CompileScene(const HandModel& hand, const SceneObject& object,
                                                  const SceneOptions& options);

// The hand alone, free-mounted, for kinematics against geometry that is not
// simulated (point clouds). CompileScene needs an object: this one is a fixed
// 1 cm cube 10 m below the origin, which nothing reaches.
std::shared_ptr<const CompiledScene> CompileHandOnlyScene(const HandModel& hand);

// A hand configuration: the root pose in the world frame and joint values in
// HandModel::joints order.
struct HandState {
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  std::vector<double> q;
};

// Writes a hand state into qpos (and the mocap pose), object at the identity,
// velocities zero, actuator targets = q; then runs forward kinematics (poses
// of bodies and geoms only: call mj_forward before reading contacts). The rest
// of `d` is left alone: mj_resetData first to start a simulation afresh.
void SetHandState(const CompiledScene& scene, const HandState& state, mjData* d);

// Volume of a closed triangle mesh (m³); positive when faces wind outward.
double MeshVolume(const TriangleMesh& mesh);

}  // namespace gd::assets

#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "assets/mujoco_util.h"

namespace gd::assets {

// One actuated-or-not degree of freedom of the hand, in the hand's qpos order.
struct HandJoint {
  std::string name;
  bool is_slide = false;  // hinge (rad) otherwise; slide in metres
  double lower = 0, upper = 0;
  bool limited = true;
};

// A fingertip: a point on the distal link where the finger pad meets an object.
struct Fingertip {
  std::string finger;             // thumb, index, middle, ring, little, left, right, or finger_<i>
  std::string body;               // the distal body
  Eigen::Vector3d p_BT{0, 0, 0};  // the tip point in the body frame (m)
};

// A candidate contact point on a link's surface (DexGraspNet's contact_points.json).
struct ContactCandidate {
  std::string body;
  Eigen::Vector3d p_B{0, 0, 0};  // in the body frame (m)
};

// Position-control defaults; a suite or hand config may override them.
struct HandControl {
  double kp = 5.0;           // N·m/rad (N/m for slides)
  double kv = 0.1;           // N·m·s/rad
  double force_limit = 1.0;  // N·m
};

// Where to find files a hand refers to.
struct HandLoadOptions {
  // Extra folders searched for `package://PKG/REST` URIs (as PKG/REST, then
  // REST) and for relative mesh paths; the hand file's own folder and its
  // parent are always searched last.
  std::vector<std::filesystem::path> search_paths;
  // Re-roots an MJCF's mesh and texture files: when set, `file` attributes are
  // resolved against this folder instead of the file's folder + meshdir (for
  // files such as DexGraspNet's, whose meshdir is relative to another tree).
  std::filesystem::path asset_root;
};

// A robot hand, whatever it was written in (URDF, MJCF, built-in), as one
// standalone MJCF document plus what the harness needs to know about it.
// Frames: R is the root body (the pose a dataset's wrist/palm pose refers to),
// G the grasp frame (origin at the palm centre, +z out of the palm toward the
// object, +x along the fingers; jaws: origin at the pinch point, +y closing).
struct HandModel {
  std::string name;
  std::string source;  // the file, or "builtin:<name>"

  // MJCF whose worldbody holds exactly one top-level body, `root_body`, with no
  // joint to the world. Meshes and textures are referenced by the keys of `files`.
  std::string mjcf;
  std::map<std::string, std::string> files;
  // For an MJCF source: the line of `source` each line of `mjcf` came from
  // (index = mjcf line - 1; 0 for what the loader wrote), so that MuJoCo's
  // errors name the user's line. Empty for a URDF's conversion.
  std::vector<int> mjcf_source_lines;

  std::string root_body;
  Eigen::Isometry3d X_RG = Eigen::Isometry3d::Identity();
  std::vector<HandJoint> joints;
  std::vector<Fingertip> fingertips;  // thumb first when there is one
  std::vector<ContactCandidate> contact_candidates;
  // A dataset's joint names -> this model's, per dataset ("dexgraspnet", ...).
  std::map<std::string, std::map<std::string, std::string>> joint_aliases;
  HandControl control;
  // What loading had to repair (dropped references, inferred fingertips, ...).
  std::vector<std::string> notes;

  int JointIndex(const std::string& name) const;  // -1 when absent
  // The open hand: every joint at the end of its range nearest 0.
  std::vector<double> OpenJoints() const;
  double TotalMass() const;  // kg, from the compiled hand

  // Joint angles in model order from a dataset's name -> value pairs, through
  // `joint_aliases[dataset]` and exact names. Joints the record does not name
  // stay at 0 clamped into range. Throws gd::InputError naming a key that maps
  // to no joint.
  std::vector<double> JointsFromNamed(const std::vector<std::pair<std::string, double>>& named,
                                      const std::string& dataset) const;
};

// Built-in hand names: allegro, shadow, robotiq-2f85.
std::vector<std::string> BuiltinHandNames();

// Loads a built-in hand by name, or a URDF (.urdf) or MJCF (.xml) file. A
// sidecar `<file>.gdhand.yaml` (see assets/hands/README.md), when present,
// names the root, grasp frame, fingertips, joint aliases and control; what it
// does not say is inferred from the kinematic tree. Throws gd::InputError
// naming the file and what is wrong.
HandModel LoadHand(const std::string& name_or_path, const HandLoadOptions& options = {});

// Compiles the hand alone (root welded to the world at the identity).
ModelPtr CompileHandAlone(const HandModel& hand);

// The root body's pose in its file's world frame F, as written (`pos` and
// `quat`, defaults 0 and identity): where a dataset that poses the file's
// world, not the root body (DexGraspBench's qpos), puts the root:
// X_WR = X_WF X_FR. Throws gd::InputError for another orientation attribute
// (euler, axisangle, xyaxes, zaxis) on the root body.
Eigen::Isometry3d RootPoseInFile(const HandModel& hand);

}  // namespace gd::assets

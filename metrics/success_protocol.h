#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "assets/scene.h"
#include "metrics/object_distance.h"

namespace gd::metrics {

// A simulated success test: a named, versioned preset whose every parameter
// is here (and so in the run's config.resolved.yaml). Presets:
//  - "dexgraspnet" (version 4; after DexGraspNet's Isaac validator, with a
//    motion bound): the fingers are squeezed toward the object from the grasp
//    pose, then each of six tests pulls the object with its weight along ±x,
//    ±y, ±z of the object frame; a test passes when hand and object still
//    touch at its end and the object never moved more than max_translation
//    nor turned more than max_rotation_deg relative to the hand, measured
//    from the grasp as given (so the squeeze's shove counts).
//  - "dexgraspnet-isaac" (version 1): DexGraspNet's own rule, contact at the
//    end of each pull however far the object went (its validator is known to
//    pass loose grasps); motion is recorded, not judged.
//  - "dexgraspbench" (after DexGraspBench's MuJoCo protocol): pre-grasp →
//    grasp → squeeze, then a force of mass × 10 m/s² along each direction for
//    2 s; a test passes when the object moved < 5 cm and turned < 15°; a start
//    that penetrates more than 1 cm fails up front.
//  - "jaw-lift-shake" (for parallel jaws, after the lift-and-shake tests of
//    TaskGrasp-style evaluations): the jaws close, then under gravity the hand
//    lifts the object 10 cm and shakes it ±2 cm along x, then along y, at 2 Hz;
//    passes when the object still touches both pads at the end (it stays
//    between them) and stayed within the motion bound.
//  - "postgrasp" (version 1, for manipulation tasks): the fingers close and
//    squeeze as in "dexgraspnet" (with
//    the least-norm squeeze), under gravity on a support, then the hand
//    follows the plan's post-grasp waypoints (GraspToTest::postgrasp). The
//    grasp stage passes when, once the wrist has travelled
//    grasp_check_distance along them, the object still touches the hand and
//    stayed within the motion bound; the verdict is that stage. Where the
//    object ends up (SuccessResult::postgrasp) is for the benchmark's goal.
// The hand is held at its root by a weld to a mocap body; gravity is off and
// the pull is an external force on the object, which is equivalent for a
// fixed hand and needs no rotation of the scene. Object motion is measured in
// the hand's root frame, so a lifted object that moves with the hand is still.
// A scene with a support surface (SceneOptions::support_z: a table under the
// object) gives the object its weight from the start, so it rests on the
// table while the hand closes, and lifts it clear (lift_height over
// lift_time) before the pulls.
struct SuccessProtocol {
  std::string name = "dexgraspnet";
  int version = 4;

  // Physics. The object's mass is object_mass_kg when > 0, else density × volume.
  double timestep = 0.002;              // s
  std::string integrator = "implicit";  // MuJoCo 2.2.2's: Euler, RK4, implicit
  double object_density = 500;          // kg/m³ (DexGraspNet)
  double object_mass_kg = 0;
  double friction =
      3.0;  // sliding friction of the object's geoms; MuJoCo takes the max with the hand's
  double contact_solref_timeconst = 0.005;  // s; object geoms' solref[0]
  double contact_solimp_dmin = 0.9;         // object geoms' solimp[0]
  double torsional_friction = 0.005;        // of the object's geoms
  // The hand's geoms, where > 0 (else as the hand's file has them): sliding
  // and torsional friction, solref[0] (s), solimp (dmin, dmax, width in m).
  // MuJoCo mixes a contact's parameters from both geoms.
  double hand_friction = 0, hand_torsional_friction = 0, hand_solref_timeconst = 0;
  double hand_solimp_dmin = 0, hand_solimp_dmax = 0, hand_solimp_width = 0;
  int solver_iterations = 100;
  int noslip_iterations = 2;
  double impratio = 10;  // stiff friction cones: at 1, grasps slide out under a squeeze
  // The weld that holds the hand's root to its mocap body: solref[0] (s) and
  // solimp (dmin, dmax, width m; 0: MuJoCo's defaults).
  double mount_solref_timeconst = 0.01;
  double mount_solimp_dmin = 0, mount_solimp_dmax = 0, mount_solimp_width = 0;

  // Motion before the test.
  double pregrasp_open_fraction = 0;  // > 0: start this fraction more open and close to the grasp
  double approach_time = 0;           // s, pre-grasp → grasp
  // 0: the targets move every step from one posture to the next; N > 0: in
  // N equal jumps, each held for its share of the phase's steps
  // (DexGraspBench: 10 targets of 10 steps for pre-grasp → grasp and for
  // grasp → squeeze).
  int interpolation_targets = 0;
  // The protocol's squeeze, for a grasp that brings none (GraspToTest::squeeze).
  // Rows: one per hand link within squeeze_contact_distance of the object
  // (its geom nearest it), each the object's outward normal n (W) times the
  // link point's Jacobian J over the hand's joints; a link whose row could
  // not move it squeeze_depth past its gap within squeeze_max_joint_delta
  // cannot move toward the object and gets no row.
  //  - "force" (dexgraspnet version 4): each
  //    link closes its gap (its row's own least-norm motion), then presses
  //    with squeeze_force along -n, realised as joint targets Δq = Jᵀ(-n f)/kp
  //    with the hand's position gains kp; every joint's change clamped to
  //    ±squeeze_max_joint_delta.
  //  - "bounded": the rows' targets n·(J Δq) = -(gap + squeeze_depth) solved
  //    Levenberg–Marquardt style, damping squeeze_damping × the rows' mean
  //    squared norm, clamped as above.
  //  - "least-norm" (dexgraspnet-isaac, dexgraspbench, jaw-lift-shake, postgrasp; dexgraspnet up to
  //    version 3): one row per near geom, no reach test, the least-norm
  //    solve of the targets with damping 1e-6, unbounded: on the DexGraspNet
  //    sample it asks a median largest change of 2.6 rad; and, as up to
  //    version 3, its rows of links already touching point out of the
  //    object (a sign error kept so these presets do not move).
  // scripts/squeeze_sweep.sh measured the choice (docs/protocols.md).
  std::string squeeze = "force";
  double squeeze_depth =
      0.01;  // m: contact points pushed this far into the object along its normal
  double squeeze_contact_distance = 0.005;  // m: links nearer than this to the object are squeezed
  double squeeze_max_joint_delta = 0.3;     // rad (m for slides); 0: no cap
  double squeeze_damping = 0.1;             // "bounded": relative to the rows' mean squared norm
  double squeeze_force = 2.0;               // N per link, squeeze "force"
  double squeeze_time = 0.1;                // s, grasp → squeeze targets
  double settle_time = 0.3;                 // s, holding the squeeze before the pull begins

  // The test. "pull": six tests, each pulling the object along one of ±x, ±y,
  // ±z of the object frame for test_time with the hand still; "lift-shake":
  // one test pulling along −z (gravity) while the hand lifts and shakes, for
  // lift_time + 2 × shake_cycles / shake_frequency (test_time is unused).
  // "postgrasp": the plan's post-grasp waypoints, each reached over
  // waypoint_time, the grasp judged after grasp_check_distance of wrist
  // travel, then settle_time of holding still before the object's end pose.
  std::string test_motion = "pull";
  double waypoint_time = 0.1;          // s per post-grasp waypoint
  double grasp_check_distance = 0.02;  // m of wrist travel
  double pull_acceleration = 9.8;      // m/s²: the pull is object mass × this
  double test_time = 100.0 / 60;       // s per direction (DexGraspNet: 100 steps of 1/60 s)
  double lift_height = 0.1;            // m, along the world +z, eased in and out over lift_time
  double lift_time = 1.0;              // s
  double shake_amplitude = 0.02;       // m, a sine along world x, then along world y
  double shake_frequency = 2;          // Hz
  int shake_cycles = 2;                // per axis
  // Terms joined by '+', all of which must hold for each test:
  // "contact": hand and object touch at its end (DexGraspNet's rule, which
  // also passes an object caught loosely between the fingers); "pose": the
  // object's largest translation and rotation relative to the hand, from the
  // grasp as given through the squeeze and the test, stay within
  // max_translation / max_rotation_deg; "fingers": at least min_fingers
  // fingers (the subtrees of HandModel::fingertips' bodies) touch the object
  // at its end: for a parallel jaw, the object stays between the pads.
  std::string success_rule = "contact+pose";
  int min_fingers = 2;
  // DexGraspBench's bounds (5 cm, 15°), as the largest motion from the grasp.
  double max_translation = 0.05;  // m
  double max_rotation_deg = 15;   // degrees
  // Which frame the object's motion is measured in: "hand" (the hand's root,
  // so a carried object is still) or "world" (its world pose against the
  // pose it was given in: DexGraspBench's, for a hand that stays put).
  std::string motion_frame = "hand";
  // 0: the pose rule judges the largest motion over every step from the
  // grasp on, the squeeze included; N > 0: the motion at every N-th step of
  // each test and at its end (DexGraspBench checks every 50 steps).
  int pose_check_steps = 0;
  // m; > 0: fail up front when deeper. DexGraspNet calls a grasp valid only
  // when it also has a small penetration energy; 5 mm is our reading of that.
  // A hand that starts inside the support (the table) fails the same way.
  double max_start_penetration = 0.005;
  // Where the start is judged: "grasp" (the hand's deepest point inside the
  // object at the grasp, exact distances on its triangles) or "pregrasp"
  // (MuJoCo's deepest hand–object or hand–hand contact at the pre-grasp:
  // DexGraspBench's check).
  std::string start_check = "grasp";
  // End the closing once the pose rule has failed (the object already moved
  // past the bound: no test can pass), and each direction once its outcome is
  // decided. On the DexGraspNet sample's 1,398 trials: the full-length
  // verdict on all but one (scripts/protocol_speed.sh, docs/protocols.md).
  bool stop_when_decided = true;
  double settled_speed = 0.002;  // m/s; with stop_when_decided: a held object this slow for
  // s counts as held (0.2 up to version 2: the same verdicts on the sample, 14 % more steps)
  double settled_time = 0.1;
  double part_contact_distance = 0.003;  // m: a hand geom this near a piece touches it (PIA)
  double timeout = 120;  // s of wall time for one grasp; past it the trial is an error

  // Visits every field with its name, for config I/O: f(name, field&).
  template <typename F>
  void ForEachField(F&& f) {
    f("name", name);
    f("version", version);
    f("timestep", timestep);
    f("integrator", integrator);
    f("object_density", object_density);
    f("object_mass_kg", object_mass_kg);
    f("friction", friction);
    f("contact_solref_timeconst", contact_solref_timeconst);
    f("contact_solimp_dmin", contact_solimp_dmin);
    f("torsional_friction", torsional_friction);
    f("hand_friction", hand_friction);
    f("hand_torsional_friction", hand_torsional_friction);
    f("hand_solref_timeconst", hand_solref_timeconst);
    f("hand_solimp_dmin", hand_solimp_dmin);
    f("hand_solimp_dmax", hand_solimp_dmax);
    f("hand_solimp_width", hand_solimp_width);
    f("solver_iterations", solver_iterations);
    f("noslip_iterations", noslip_iterations);
    f("impratio", impratio);
    f("mount_solref_timeconst", mount_solref_timeconst);
    f("mount_solimp_dmin", mount_solimp_dmin);
    f("mount_solimp_dmax", mount_solimp_dmax);
    f("mount_solimp_width", mount_solimp_width);
    f("pregrasp_open_fraction", pregrasp_open_fraction);
    f("approach_time", approach_time);
    f("interpolation_targets", interpolation_targets);
    f("squeeze", squeeze);
    f("squeeze_depth", squeeze_depth);
    f("squeeze_contact_distance", squeeze_contact_distance);
    f("squeeze_max_joint_delta", squeeze_max_joint_delta);
    f("squeeze_damping", squeeze_damping);
    f("squeeze_force", squeeze_force);
    f("squeeze_time", squeeze_time);
    f("settle_time", settle_time);
    f("test_motion", test_motion);
    f("waypoint_time", waypoint_time);
    f("grasp_check_distance", grasp_check_distance);
    f("pull_acceleration", pull_acceleration);
    f("test_time", test_time);
    f("lift_height", lift_height);
    f("lift_time", lift_time);
    f("shake_amplitude", shake_amplitude);
    f("shake_frequency", shake_frequency);
    f("shake_cycles", shake_cycles);
    f("success_rule", success_rule);
    f("min_fingers", min_fingers);
    f("max_translation", max_translation);
    f("max_rotation_deg", max_rotation_deg);
    f("motion_frame", motion_frame);
    f("pose_check_steps", pose_check_steps);
    f("max_start_penetration", max_start_penetration);
    f("start_check", start_check);
    f("stop_when_decided", stop_when_decided);
    f("settled_speed", settled_speed);
    f("settled_time", settled_time);
    f("part_contact_distance", part_contact_distance);
    f("timeout", timeout);
  }
};

// The named preset; throws gd::InputError for an unknown name, listing the known ones.
SuccessProtocol SuccessProtocolPreset(const std::string& name);
std::vector<std::string> SuccessProtocolNames();

// The first setting a run could only fail on in its trials, as (field,
// what is wrong), or nullopt: the enumerations (success_rule, test_motion,
// motion_frame, start_check, integrator) and the ranges: 0 < timestep <=
// 0.05 s; every number finite and >= 0; each *_time <= 600 s; counts
// (iterations, cycles, targets) <= 1e5. Suites check it when read.
std::optional<std::pair<std::string, std::string>> ProtocolProblem(const SuccessProtocol& protocol);

// The scene settings the protocol needs (time step, solver, object contact).
assets::SceneOptions SceneOptionsFor(const SuccessProtocol& protocol,
                                     const assets::HandControl& control);
// The object as the protocol weighs it and lets it touch.
void ApplyToObject(const SuccessProtocol& protocol, assets::SceneObject& object);

// What to test: the grasp, in the world frame with the object at the identity.
struct GraspToTest {
  assets::HandState grasp;
  std::optional<assets::HandState> pregrasp;  // default: opened by pregrasp_open_fraction
  // The grasp's own squeeze (root and joints, DexGraspBench's squeeze_qpos);
  // default: the protocol's, pushing the near-contact links into the object.
  std::optional<assets::HandState> squeeze;
  // The plan's waypoints after the grasp (test_motion "postgrasp"), in W:
  // each moves the wrist by its pose relative to `grasp` and the joints by
  // its joints' difference from the grasp's (none when its q is empty).
  std::vector<assets::HandState> postgrasp;
  bool contacts_per_piece = false;  // measure SuccessResult::contacts_per_piece (for PIA)
  // Called after every mj_step (a trial's video records states here).
  std::function<void(const mjData&)> on_step = nullptr;
};

// The object's pose in the protocol's motion frame (the hand's root, or the
// world): position (m), then the unit quaternion (w, x, y, z).
using PoseVector = std::array<double, 7>;

// Translation (m) and rotation (rad) between two object poses.
std::pair<double, double> MotionBetween(const PoseVector& a, const PoseVector& b);

struct DirectionOutcome {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, object frame
  bool held = false;
  // In the motion frame, from the grasp as given (SuccessResult::reference):
  double translation = 0;  // m, at the end of the test
  double rotation = 0;     // rad
  double max_translation =
      0;                    // m, the largest the pose rule saw (SuccessProtocol::pose_check_steps)
  double max_rotation = 0;  // rad
  PoseVector end{}, farthest{}, most_turned{};  // where those were reached
  bool contact_at_end = false;
  int fingers_at_end = 0;                 // fingers touching the object at the end
  std::vector<std::string> links_at_end;  // hand bodies touching the object at the end
  double duration = 0;  // simulated s (less than the full test when stopped early)
};

enum class GraspVerdict { kHeld, kFailed, kError };

// Where a post-grasp motion left the object (test_motion "postgrasp").
struct PostgraspOutcome {
  bool grasp_held = false;  // the grasp stage: touching and in bound at the check
  std::string grasp_reason;
  double check_travel = 0;  // m of wrist travel when the grasp was judged
  double path_length = 0;   // m of wrist travel over all the waypoints
  int waypoints = 0;
  Eigen::Isometry3d X_WO_end = Eigen::Isometry3d::Identity();  // the object at the end, in W
  bool contact_at_end = false;
  int fingers_at_end = 0;
  double duration = 0;  // simulated s of the post-grasp motion and the hold after it
};

struct SuccessResult {
  GraspVerdict verdict = GraspVerdict::kError;
  std::string outcome;  // held | slipped | dropped | penetrating_start | diverged | buffer_full |
                        // timeout | invalid_input
  std::string reason;
  std::vector<DirectionOutcome> directions;   // in test order; fewer when a failure ended the test
  std::optional<PostgraspOutcome> postgrasp;  // test_motion "postgrasp" past the closing
  // The object in the motion frame at the grasp as given (object at rest,
  // hand at GraspToTest::grasp): the reference of every motion.
  PoseVector reference{};
  // Where the approach, the squeeze, the hold (and, on a support, the lift)
  // left the object before the tests, and the most it moved on the way, m and rad.
  double squeeze_translation = 0, squeeze_rotation = 0;
  double squeeze_max_translation = 0, squeeze_max_rotation = 0;
  // Diagnostics at the grasp pose.
  double penetration_max = 0;  // m, deepest hand–object penetration (FCL, against the triangles)
  double support_penetration =
      0;                         // m, the hand's deepest point in the support or a fixture (MuJoCo)
  double start_penetration = 0;  // m, what SuccessProtocol::start_check judged
  bool self_collision = false;
  int n_contacts = 0;  // MuJoCo hand–object contacts
  std::map<std::string, int> contacts_per_link;
  // With GraspToTest::contacts_per_piece: for each of the object's pieces
  // (SceneLayout::object_geoms order), the hand geoms within
  // part_contact_distance of it at the grasp pose.
  std::vector<int> contacts_per_piece;
  // rad (m for slides): the change of each hand joint's target the squeeze
  // commanded, the protocol's or the grasp's own (HandModel::joints order).
  std::vector<double> squeeze_delta;
  // Where a failed grasp failed: "start" (penetrating), "approach" (the wrist
  // moving from the pre-grasp), "closing" (the fingers closing at the grasp
  // pose), "squeeze" (the squeeze and the hold after it), "lift", the pull's
  // axis ("pull +x", ... in the object frame), "lift-shake", "postgrasp";
  // "" when held or not simulated.
  std::string failed_phase;
  int64_t steps = 0;
  double sim_seconds = 0;   // wall time of the simulated phase
  double step_seconds = 0;  // of which inside mj_step: the baseline for the harness's overhead
};

// Part identification for a grasp on an object with a part label per piece:
// 1 when the hand touches the object and at least half of its (hand geom,
// piece) contacts at the grasp are on pieces labelled `part`, else 0.
double PartIdentification(const std::vector<int>& contacts_per_piece,
                          const std::vector<std::string>& piece_labels, const std::string& part);

// Runs the protocol on one grasp. `d` is scratch data for `scene` (reset here).
// Never throws for what a grasp can do (diverge, fill buffers): those are
// kError results with a reason; throws only for inconsistent inputs.
SuccessResult EvaluateSuccess(const SuccessProtocol& protocol, const assets::CompiledScene& scene,
                              const assets::HandModel& hand, const GraspToTest& grasp,
                              const ObjectDistance& object_distance, mjData* d);

}  // namespace gd::metrics

#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "benchmarks/synthetic/synthetic_hand.h"

namespace gd::benchmarks::synthetic {

// Feix et al. (2016) grasp types the synthesis makes (their numbers in the
// taxonomy), and the digits each must put on the task part.
enum class GraspType {
  kLargeDiameter,     // #1, power, palm opposition: thumb, index, middle + palm
  kSmallDiameter,     // #2, power, palm opposition: thumb, index, middle + palm
  kMediumWrap,        // #3, power, palm opposition: thumb, index, middle + palm
  kPrismatic2Finger,  // #8, precision, pad opposition: thumb vs index, middle
  kTripod,            // #14, precision, pad opposition: thumb vs index, middle
};

const char* ToString(GraspType type);

// What to grasp: an object as convex pieces in its frame O (z up as it rests;
// metres) with a part label per piece, the task and the part it names.
struct SynthesisTarget {
  std::vector<assets::TriangleMesh> pieces_O;
  std::vector<std::string> piece_labels;  // one per piece
  std::string task;                       // e.g. "drink"
  std::string part;                       // one of piece_labels
  // What else the hand must keep out of (a vase around a flower, the
  // table), in O; they are not grasped.
  std::vector<assets::TriangleMesh> obstacles_O;
};

// The grasp type for a target, from the task part's shape: its extents
// l1 >= l2 >= l3 along its principal axes (of its pieces' vertices).
//
//   1. a plate, l3 <= 6 mm (knife blade)              -> Prismatic 2 Finger
//   2. to wrap, l1 >= 2.5 l2 or l2 > 5 cm, and
//        l2 <= 2.5 cm (knife handle)                   -> Small Diameter
//        l2 <= 4.5 cm (hammer, screwdriver, pan)       -> Medium Wrap
//        l2 >  4.5 cm (mug or bottle body)             -> Large Diameter
//   3. small and compact, l1 <= 4 cm (bottle cap)     -> Tripod
//   4. anything else (a mug's D handle, pinched)      -> Prismatic 2 Finger
//
// The rows apply in order. The task enters through its part: the mini
// suite's tasks name the part to hold (a handover holds the part the
// receiver does not take). Throws gd::InputError when no piece carries the part.
GraspType ChooseGraspType(const SynthesisTarget& target);

// The digits a grasp type must put on the task part (thumb first).
std::vector<Digit> RequiredDigits(GraspType type);

struct GraspOptions {
  uint64_t seed = 0;               // turns the approach directions by a drawn fraction of a step
  int num_approaches = 8;          // directions around the part's opposition axis
  int coarse_evaluations = 400;    // per start, before the best few go on
  int num_refined = 3;             // starts refined further
  int fine_evaluations = 2500;     // per refined start
  double touch_distance = 0.005;   // m: a fingertip this near the part touches it
  double max_penetration = 0.005;  // m: deeper skin counts as penetrating
  double other_part_clearance = 0.01;  // m kept between required pads and other parts
  // The pre-grasp: the hand backed off this far against the approach, the
  // thumb's joints and the fingers' flexions at open_fraction of the grasp's
  // (the fingers' spread kept): an opened hand.
  double pregrasp_distance = 0.09;  // m
  double open_fraction = 0.1;
  // m: a start whose pre-grasp skin comes nearer the object than this is
  // ranked after every clear one (the hand could not have come that way).
  double min_pregrasp_clearance = 0.05;
};

enum class GraspStatus {
  kOk,             // every required digit touches the task part, no deep penetration
  kMissedContact,  // some required digit is further than touch_distance
  kPenetrating,    // the skin sinks deeper than max_penetration
};

const char* ToString(GraspStatus status);

// Per digit, in Digit order, with exact distances (metrics::ObjectDistance).
struct DigitReport {
  // The distal phalanx's skin to the task part, m (< 0: inside by that much).
  double distance_to_part = 0;
  // The same to the object's other parts; +inf when it has none.
  double distance_to_other_parts = 0;
  bool required = false;
  bool touches = false;  // distance_to_part <= touch_distance
};

struct SyntheticGrasp {
  GraspStatus status = GraspStatus::kMissedContact;
  std::string reason;  // why status is not kOk; empty otherwise
  GraspType type = GraspType::kMediumWrap;
  std::string part;

  Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();  // the wrist in O
  HandJoints q = HandJoints::Zero();                       // within the hand's limits
  // Unit, from the hand toward the part: the grasp's palm normal (-z_W).
  Eigen::Vector3d approach_O = Eigen::Vector3d::Zero();
  // The opened hand, pregrasp_distance back along -approach_O.
  Eigen::Isometry3d X_OW_pregrasp = Eigen::Isometry3d::Identity();
  HandJoints q_pregrasp = HandJoints::Zero();
  double pregrasp_clearance = 0;  // m, its skin's exact distance to the object

  std::array<DigitReport, kNumDigits> digits;
  double palm_distance_to_part = 0;  // m, the palm point's signed distance
  double penetration = 0;            // m, the skin's deepest point inside the object (>= 0)
  int num_starts = 0;                // optimisations started
  int chosen_start = -1;
  int num_evaluations = 0;  // objective evaluations over all starts
};

// A human-like grasp of target.part by `hand`, deterministic for a seed (the
// same inputs give bit-identical results).
//
// The part's principal axes give an opposition axis e (wraps: the longest
// axis, which the fingers curl around and the palm's y lies along; Tripod:
// the longest; Prismatic 2 Finger: the thinnest, which the pads pinch
// across). Starts: num_approaches palm normals around e (the first the most
// downward, rotated by a seed-drawn fraction of a step), each with the thumb
// on either side, the hand in the type's preshape and its contact centre
// (mean of the required pads and, for wraps, the palm) on the part's centre.
// Each start minimises, with NLopt's BOBYQA over the wrist pose and 14 joint
// angles (the DIPs follow 2/3 of their PIPs, the usual human coupling):
//   sum over required pads (and the palm) of their distance to the part^2
//   + 0.3 x the same for the other fingers of a wrap
//   + 100 x the skin's penetration^2 (capsule axis points vs every piece)
//   + the required pads' intrusion into other_part_clearance of other parts^2
//   + 1e-4 x the joints' squared departure from the preshape,
// with the pieces' face planes standing in for exact distances (exact inside
// a convex piece, zero exactly on its surface). All starts run
// coarse_evaluations; the num_refined best (clear pre-grasps first, then by
// objective) go on to fine_evaluations, and the best of those by (clear
// pre-grasp, fewest required misses, no deep penetration, objective) is
// reported with exact FCL distances.
// Throws gd::InputError when the labels do not match the pieces or no piece
// carries target.part.
SyntheticGrasp SynthesizeGrasp(const SyntheticHand& hand, const SynthesisTarget& target,
                               const GraspOptions& options = {});

// The point a fraction s in [0, 1] of the way along the polyline `path` (by
// length; its first point at 0, its last at 1).
Eigen::Vector3d PointAlongPath(const std::vector<Eigen::Vector3d>& path, double s);

struct TrajectoryOptions {
  int num_frames = 40;
  int grasp_frame = 28;       // frames before it approach, after it lift
  double lift_height = 0.05;  // m up (+z_O) at the last frame, when `path_O` is empty
  // The object's motion after the grasp: displacements of its origin (O),
  // reached in order along straight legs at a smoothstep over the path's
  // length by the last frame. Empty: the lift.
  std::vector<Eigen::Vector3d> path_O;
};

// One demonstration frame. O is the object's rest frame (fixed to the table);
// M the object as it moves: identity until the grasp, then carried by the hand.
struct TrajectoryFrame {
  Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();
  HandJoints q = HandJoints::Zero();
  Keypoints keypoints_O;  // the 21 keypoints in O, OpenPose order
  Eigen::Isometry3d X_OM = Eigen::Isometry3d::Identity();
};

struct SyntheticTrajectory {
  int grasp_frame = 0;
  std::vector<TrajectoryFrame> frames;
};

// Frame 0 at the grasp's pre-grasp, a straight approach whose fingers close
// over its second half, the grasp at
// grasp_frame, then a vertical lift (or TrajectoryOptions::path_O) of hand
// and object together; positions
// and flexions ease in and out (smoothstep). Throws gd::InputError unless
// 0 < grasp_frame < num_frames - 1.
SyntheticTrajectory MakeTrajectory(const SyntheticHand& hand, const SyntheticGrasp& grasp,
                                   const TrajectoryOptions& options = {});

}  // namespace gd::benchmarks::synthetic

#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "assets/demo_bundle.h"
#include "assets/hand_model.h"
#include "assets/mesh.h"
#include "assets/observation.h"
#include "retarget/affordance.h"
#include "retarget/contact_refinement.h"
#include "retarget/depth_calibration.h"
#include "retarget/hand_trajectory.h"
#include "retarget/kinematic_retarget.h"
#include "retarget/object_geometry.h"
#include "retarget/registration.h"

namespace gd::retarget {

// The GraspDreamer method after its neural models (design.md, "The
// GraspDreamer method"). The three switches are the seed paper's ablations;
// object_geometry and part_source say what it knows of the object.
//
// Frames: C is the observation's camera (OpenCV), which frame 0 of a
// generated video shares; W the robot's world, X_WC its camera calibration.
// The pipeline registers the demonstration in C and plans in W.
struct PipelineOptions {
  bool hand_opt = true;  // stage 2 (off: the estimator's keypoints as they are)
  bool taxonomy = true;  // stage 3's grasp type weights the vectors (off: all 1)
  bool contact = true;   // stage 5 (off: the retargeted grasp as it is)
  // "observation": the observed views' pieces (ObservePieces); "mesh": the
  // benchmark's mesh (an oracle: PipelineOracle).
  std::string object_geometry = "observation";
  // Where the task part is: "demo" (what the demonstrated hand touches at the
  // grasp frame), "provider" (PipelineInput::part_masks, a part segmenter's
  // answer on the observation), "oracle" (the benchmark's part labels).
  std::string part_source = "demo";
  // How the demonstration reaches the scene: "observation" (stage 1: its
  // depth registered to the observation's; without depth, frame 0's camera
  // taken as the observation's) or "object_poses" (each frame through the
  // bundle's estimated object pose X_CO onto PipelineInput::X_WO; needs
  // object_poses "estimate:<tool>").
  std::string registration_source = "observation";
  RegistrationOptions registration;
  ObservedGeometryOptions observed;
  HandTrajectoryOptions hand;
  RetargetOptions retarget;
  ContactRefinementOptions contact_refinement;
  AntipodalOptions antipodal;
  // m: a human fingertip this near the task part at the grasp frame is a
  // contact the robot's mapped fingertip is pulled onto.
  double contact_distance = 0.02;
  double initial_scale = 1.2;  // the global scale's start (robot hands are larger)
};

// What the method sees: the observation, the demonstration as the tools
// made it (its object poses are read only when a pose estimator made them and
// registration_source says so) and provider outputs.
struct PipelineInput {
  const assets::DemoBundle* bundle = nullptr;
  // Per bundle frame, or empty when the bundle has none; the bundle's image size.
  std::vector<DepthImage> depth;  // metres (demo units converted)
  std::vector<MaskImage> hand_mask, object_mask;
  // What the robot's camera saw before the trial (C, X_WC). Required.
  const assets::Observation* observation = nullptr;
  std::string task, object_category, part;
  // The object's pose in W, for registration_source "object_poses": a pose
  // estimator's on the observation, or (an oracle variant, named so) the
  // benchmark's.
  std::optional<Eigen::Isometry3d> X_WO;
  // The table under the object, the plane z = support_z of W (the observation
  // shows it): contact refinement keeps the hand out of it. None when unset.
  std::optional<double> support_z;
  const TaxonomyTable* taxonomy = nullptr;  // null: the built-in table
  // A VLM provider's decision, which replaces the table's.
  std::optional<GraspType> grasp_type;
  // A part segmenter's answer (part_source provider): per observation view
  // (Observation::Views order), nonzero on the task part, of the view's size.
  std::vector<std::vector<uint8_t>> part_masks;
};

// Ground truth, for the oracle variants only (object_geometry mesh,
// part_source oracle): the object's convex pieces in W and their parts.
struct PipelineOracle {
  std::vector<assets::TriangleMesh> pieces_W;
  std::vector<std::string> piece_labels;
};

// One step of the plan: the hand root R in W and its joints
// (HandModel::joints order). An empty q means "close the hand at this pose"
// (a parallel jaw's grasp: the simulator squeezes).
struct PlanStep {
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  std::vector<double> q;
};

// What a stage did: name, whether it ran (and why not), its figures, its time.
struct StageReport {
  std::string name;
  bool ran = false;
  std::string note;
  std::vector<std::pair<std::string, double>> values;
  double seconds = 0;
};

struct PipelineResult {
  PlanStep pregrasp, grasp;  // the plan τ
  // Its frames after the grasp frame, moved with the grasp's correction
  // (contact refinement's); joints the grasp's plus the retargeted change
  // since the grasp frame (empty for a jaw). Smooth as the hand trajectory
  // optimisation left the motion.
  std::vector<PlanStep> postgrasp;
  GraspType grasp_type = GraspType::kMediumWrap;
  std::string grasp_type_source;
  FingerMapping mapping;
  double retarget_scale = 1;
  std::vector<StageReport> stages;  // depth_calibration, hand_opt, affordance, retarget, contact
};

// Stages 1-2, which do not depend on the robot: the human hand's keypoints
// per frame in W, after registration to the observation and hand-trajectory
// optimisation.
struct HumanMotion {
  std::vector<HandKeypoints> keypoints_W;  // per bundle frame
  std::vector<bool> valid;                 // hand found (and kept) in that frame
  int grasp_frame = 0;
  bool right_hand = true;
  std::vector<StageReport> stages;  // registration, hand_opt
};
HumanMotion ExtractHumanMotion(const PipelineOptions& options, const PipelineInput& input);

// Stages 3-5 for one hand. `oracle` is read only by the oracle variants,
// which throw gd::InputError without one.
PipelineResult RetargetHumanMotion(const PipelineOptions& options, const assets::HandModel& hand,
                                   const PipelineInput& input, const HumanMotion& motion,
                                   const PipelineOracle* oracle = nullptr);

// Stage 4's problem for a hand, as the pipeline poses it: vectors from the
// palm (G's origin; the human palm frame P's) to each mapped fingertip and
// to the last two joints of its finger, and from the thumb tip to each other
// fingertip; weights by grasp type (all 1 without the taxonomy).
struct RetargetSetup {
  std::unique_ptr<KinematicRetargeter> retargeter;
  std::vector<double> weights;
  std::vector<std::pair<int, int>>
      human;                      // per vector: human keypoints (origin, task), −1 = P's origin
  std::vector<bool> tip_vectors;  // per vector: palm → fingertip
};
RetargetSetup MakeRetargetSetup(const assets::HandModel& hand, const FingerMapping& mapping,
                                GraspType type, bool taxonomy);
// The human's vectors of a frame in P's axes, which stand for G's.
std::vector<Eigen::Vector3d> HumanVectors(const RetargetSetup& setup,
                                          const HandKeypoints& keypoints, bool right_hand);

// Runs stages 1-5 on one demonstration for one hand. Deterministic. Throws
// gd::InputError when the demonstration cannot be used (no observation,
// no frame with a valid hand); a stage that cannot run for want of data
// (no depth, no mask) is skipped and says so in its report.
PipelineResult RunGraspDreamer(const PipelineOptions& options, const assets::HandModel& hand,
                               const PipelineInput& input, const PipelineOracle* oracle = nullptr);

}  // namespace gd::retarget

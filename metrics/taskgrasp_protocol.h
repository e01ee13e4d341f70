#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "assets/taskgrasp.h"

namespace gd::metrics {

// One line of a TaskGrasp predictions file (JSON Lines), for one (object, task):
//   {"object": "...", "task": "...", "grasp_id": 7}           a chosen candidate
//   {"object": "...", "task": "...", "scores": [25 numbers]}  a score per candidate
//   {"object": "...", "task": "...", "pose": [16 numbers]}    a free-form grasp X_OG,
//       row-major 4×4, metres, the centred object frame, TaskGrasp's gripper
//       convention (+x approach, y closing, origin mid-finger)
// Other keys are ignored.
struct TaskGraspPrediction {
  enum class Kind { kGraspId, kScores, kPose };
  std::string object;
  std::string task;
  int line = 0;  // in the predictions file, for reports
  Kind kind = Kind::kGraspId;
  int grasp_id = -1;                                       // kGraspId
  std::vector<double> scores;                              // kScores: index = grasp id
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();  // kPose
};

// Reads a predictions file; blank lines are skipped. A line that is not a
// JSON object of one of the shapes above (grasp id outside 0..24, not 25
// finite scores, a pose that is not rigid) throws gd::InputError "<file>:<line>: ...".
std::vector<TaskGraspPrediction> ReadTaskGraspPredictions(const std::filesystem::path& path);

// One evaluation sample: an (object, task) pair of the eval set with ≥ 1 positive.
struct TaskGraspSample {
  std::string object;
  std::string task;
  std::set<int> positives;    // grasp ids labelled 1, less the fold's train positives
  std::map<int, int> labels;  // grasp id → label of every eval line kept (for AP)
};

struct TaskGraspEvalSet {
  std::vector<TaskGraspSample> samples;  // sorted by (object, task)
  int removed_train_positives = 0;       // eval positives dropped because train lists them
};

// GraspMolmo's eval set for one fold (semantic-grasping eval_tg.py): the
// (object, task) pairs of the val and test lines, less every (object, grasp,
// task) that train lists as positive; pairs left with no positive are no
// sample. (GraspMolmo also keys samples by camera view; we have none.)
TaskGraspEvalSet BuildTaskGraspEvalSet(const std::vector<assets::TaskGraspLabel>& train,
                                       const std::vector<assets::TaskGraspLabel>& val,
                                       const std::vector<assets::TaskGraspLabel>& test);

// The distance used to match a free-form grasp to a candidate:
//   d = ‖p_a − p_b‖ + w·θ(R_aᵀR_b),
// metres, w = `rotation_length_scale` in metres per radian, minimised over
// the parallel jaw's symmetry R_b → R_b·Rx(π) (a half turn about the approach axis).
double TaskGraspPoseDistance(const Eigen::Isometry3d& X_OA, const Eigen::Isometry3d& X_OB,
                             double rotation_length_scale);

// Every candidate (grasp id → X_OG) with its TaskGraspPoseDistance to X_OG,
// nearest first (ties in id order): how a free-form grasp is matched.
std::vector<std::pair<int, double>> NearestTaskGraspCandidates(
    const Eigen::Isometry3d& X_OG, const std::map<int, Eigen::Isometry3d>& candidates,
    double rotation_length_scale);

// sklearn's average_precision_score: Σ_n (R_n − R_{n−1}) P_n over the
// distinct score thresholds, descending (ties form one threshold).
// nullopt when there is no positive.
std::optional<double> AveragePrecision(const std::vector<std::pair<double, bool>>& scored);

struct TaskGraspProtocolOptions {
  double rotation_length_scale = 0.05;  // w, metres per radian
  int top_matches = 3;                  // candidates listed per pose prediction
};

struct TaskGraspProtocolRequest {
  TaskGraspEvalSet eval_set;
  std::vector<TaskGraspPrediction> predictions;
  std::string predictions_source;  // names the file in messages
  // X_OG per object and grasp id: needed for every object with a pose prediction.
  std::map<std::string, std::map<int, Eigen::Isometry3d>> candidates;
  // Instance → WordNet class (TaskGraspDataset::WordNetClasses) for per-class
  // AP; empty: no class AP.
  std::map<std::string, std::string> object_classes;
  TaskGraspProtocolOptions options;
};

struct TaskGraspSampleResult {
  std::string object;
  std::string task;
  int n_positives = 0;
  bool predicted = false;  // false: missing, counted as a failure
  int prediction_line = 0;
  int chosen_id = -1;
  bool success = false;
  // Pose predictions: the distance to the chosen candidate and the nearest
  // `top_matches` candidates (id, distance), nearest first.
  std::optional<double> match_distance;
  std::vector<std::pair<int, double>> top_matches;
};

// A prediction that did not count: its line, what it named and why.
struct TaskGraspPredictionProblem {
  int line = 0;
  std::string object;
  std::string task;
  std::string reason;  // "unknown object", "unknown task", "not a sample", "duplicate of line N"
};

// GCNGrasp's mAP (plot_ap.py) over the scored samples: per key, pool
// (score, label == 1) of the key's labelled grasps, AP per key with a
// positive, then the mean over keys.
struct TaskGraspAveragePrecision {
  int n_samples_scored = 0;
  double instance_map = 0;
  int n_instances = 0;
  std::optional<double> class_map;  // nullopt without object_classes
  int n_classes = 0;
  double task_map = 0;
  int n_tasks = 0;
};

struct TaskGraspProtocolResult {
  std::vector<TaskGraspSampleResult> samples;  // eval-set order
  int n_samples = 0;
  int n_successes = 0;
  double rate = 0;                            // successes / samples, missing ones count as failures
  std::pair<double, double> rate_ci95{0, 0};  // Wilson score interval
  // What choosing uniformly among the 25 candidates scores in expectation:
  // the mean over samples of positives / 25.
  double chance_rate = 0;
  std::optional<TaskGraspAveragePrecision> ap;               // when any prediction has scores
  std::vector<TaskGraspPredictionProblem> unknown;           // not in the eval set
  std::vector<TaskGraspPredictionProblem> duplicates;        // the first prediction counts
  std::vector<std::pair<std::string, std::string>> missing;  // (object, task)
};

// Top-1 success (GraspMolmo's protocol) of each sample's chosen grasp: a
// grasp id as given, the argmax of the scores (the first on ties), or the
// candidate nearest a pose under TaskGraspPoseDistance. Throws
// gd::InputError when a pose prediction's object has no candidates.
TaskGraspProtocolResult RunTaskGraspProtocol(const TaskGraspProtocolRequest& request);

// Edge helpers: the fold's train/val/test files, and every candidate pose of
// the objects of `eval_set` (grasp ids 0..24).
TaskGraspEvalSet LoadTaskGraspEvalSet(const assets::TaskGraspDataset& dataset, char mode, int fold);
std::map<std::string, std::map<int, Eigen::Isometry3d>> LoadTaskGraspCandidates(
    const assets::TaskGraspDataset& dataset, const TaskGraspEvalSet& eval_set);

}  // namespace gd::metrics

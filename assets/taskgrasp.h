#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "assets/mesh.h"

namespace gd::assets {

// Every TaskGrasp object has this many labelled grasps, ids 0..24.
inline constexpr int kTaskGraspGraspsPerObject = 25;

// The conversion between TaskGrasp's gripper frame T (+x approach, +y closing,
// origin at the grasp centre, mid-finger) and our grasp frame G (HandModel::X_RG:
// +z approach, +y closing, origin at the pinch point between the pads): the
// pose of G in T. Both origins are the centre between the fingers, so there is
// no offset: x_G = −z_T, y_G = y_T, z_G = x_T. A TaskGrasp pose X_OT puts a
// hand's root at X_OR = X_OT · X_TG() · X_RG⁻¹.
Eigen::Isometry3d X_TG();

// An object's fused scan in its centred frame O: the scan frame shifted by
// the xyz mean, as every TaskGrasp loader does, so grasps and points agree.
struct TaskGraspCloud {
  Eigen::Matrix3Xd points;                         // metres, in O
  Eigen::Matrix3Xd colors;                         // RGB in [0, 1]
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // metres, scan frame: O's origin
  // From `scans/<obj>/parts.json` (ours): empty when absent, else one per point.
  std::vector<std::string> point_labels;
  std::vector<std::string> part_names;
};

// Ours, optional: an object's surface for simulation, which TaskGrasp does
// not ship (the mini suite writes one; users may add reconstructions).
struct TaskGraspMesh {
  std::vector<TriangleMesh> pieces;       // convex pieces, metres, in the centred frame O
  std::vector<std::string> piece_labels;  // from mesh_parts.json: empty, or one per piece
  std::vector<std::string> face_labels;   // or one per face
  std::filesystem::path path;
};

// One line of `task1_results.txt`: the Stage-1 verdict on an (object, task) pair.
enum class TaskGraspStage1Label { kTrue, kWeakTrue, kFalse, kWeakFalse };
struct TaskGraspStage1Entry {
  std::string object;
  std::string task;
  TaskGraspStage1Label label = TaskGraspStage1Label::kFalse;
};

// One line in task2 format (`task2_results.txt`, split files).
// label: 1 suitable, -1 not, 0 unclear, -2 undecided; only 1 is positive.
struct TaskGraspLabel {
  std::string object;
  int grasp_id = 0;
  std::string task;
  int label = -1;
  bool positive() const { return label == 1; }
};

enum class TaskGraspSplitPart { kTrain, kVal, kTest };

// Parses `<obj_id>-<grasp_id>-<task>:<label>`; `where` ("file:line") starts
// the InputError message for a malformed line.
TaskGraspLabel ParseTaskGraspLabelLine(std::string_view line, const std::string& where);

// A TaskGrasp release folder (`data/taskgrasp`): `scans/`, `task1_results.txt`,
// `task2_results.txt`, `misc.pkl`, `splits_final/`. Files are read on each
// call; nothing is cached. Malformed input throws gd::InputError naming the
// file and, for text files, the line.
class TaskGraspDataset {
 public:
  // Throws gd::InputError when `root` has no `scans` folder.
  explicit TaskGraspDataset(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::vector<std::string> ObjectIds() const;  // folders under scans/, sorted

  // `scans/<obj>/fused_pc_clean.npy` (N×6: xyz metres, RGB 0–255), centred.
  TaskGraspCloud LoadCloud(const std::string& object) const;
  // `scans/<obj>/grasps/<gid>/grasp.npy`: X_OG, the gripper in the centred
  // object frame, TaskGrasp's convention (+x approach, y closing, origin
  // mid-finger).
  Eigen::Isometry3d LoadGrasp(const std::string& object, int grasp_id) const;

  std::vector<TaskGraspLabel> Labels() const;        // task2_results.txt, every line
  std::vector<TaskGraspStage1Entry> Stage1() const;  // task1_results.txt
  // `scans/<obj>/mesh.obj` (ours, optional): one OBJ group per convex piece,
  // in the scan frame like the cloud, moved into O by the cloud's `mean`;
  // `scans/<obj>/mesh_parts.json` beside it labels the pieces or faces. nullopt when
  // the object has no mesh.
  std::optional<TaskGraspMesh> LoadMesh(const std::string& object,
                                        const Eigen::Vector3d& mean) const;
  // `task_parts.json` (ours, optional): which part of each object a task
  // grasps, for Part Identification: {"schema": 1, "objects": {"<obj>":
  // {"<task>": "<part>"}}}. Empty when the file is absent.
  std::map<std::string, std::map<std::string, std::string>> TaskParts() const;
  // misc.pkl's 4th item: instance id → WordNet synset ('009_pan' → 'saucepan.n.01').
  std::map<std::string, std::string> WordNetClasses() const;
  // One entry of WordNetClasses(); throws gd::InputError when the object has none.
  std::string ClassOf(const std::string& object) const;
  // `splits_final/<mode>/<fold>/<part>_split.txt`; mode 't', 'o' or 'i', fold 0..3.
  std::vector<TaskGraspLabel> LoadSplit(char mode, int fold, TaskGraspSplitPart part) const;

 private:
  std::filesystem::path root_;
};

}  // namespace gd::assets

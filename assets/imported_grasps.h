#pragma once

// Another method's grasps for a suite's (object, task) units, in our
// documented JSONL (docs/imported.md), one grasp per line:
//
//   {"object": "workshop_tools/Hammer", "task": "hammer", "hand": "allegro",
//    "pose": [x, y, z, qw, qx, qy, qz], "joints": {"joint_0.0": 0.12, ...},
//    "score": 0.93, "seed_index": 0, "scale": 0.1}
//   {"object": "003_pan", "task": "pour", "grasp_id": 7}
//
// pose is the hand's root body R in the object frame O (X_OR; metres, a unit
// quaternion w first); joints are radians (metres for slides) by the hand's
// joint names. A line gives a pose or the benchmark's candidate grasp_id
// (TaskGrasp's), not both. task, hand (without it: any hand), score,
// seed_index and scale (the object scale the grasp was made for) are
// optional. `gdbench export-plans` and `gdbench import-grasps` write it.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gd::assets {

struct ImportedGrasp {
  int line = 0;  // in the file, from 1
  std::string object, task, hand;
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();  // unused with grasp_id
  std::optional<int> grasp_id;  // the benchmark's candidate, instead of a pose
  std::vector<std::pair<std::string, double>> joints;  // in the file's order
  std::optional<double> score;
  std::optional<int> seed_index;
  std::optional<double> scale;  // the object's scale (DexGraspNet's) the grasp is for
};

// Every line of `path` (blank lines skipped). Throws gd::InputError naming
// the file, the line and the key, with what was expected and what was found.
std::vector<ImportedGrasp> ReadImportedGrasps(const std::filesystem::path& path);

// The line of `grasps` for (object, task, hand, seed_index) at the object's
// `scale`: one whose seed_index matches if any, else the highest score, else
// the first; null when none is for that (object, task, hand, scale). Lines
// without a task (a task-free method's), a hand or a scale are for any.
const ImportedGrasp* FindImportedGrasp(const std::vector<ImportedGrasp>& grasps,
                                       const std::string& object, const std::string& task,
                                       const std::string& hand, int seed_index, double scale);

// One line of the format (no newline).
std::string ImportedGraspLine(const ImportedGrasp& grasp);

}  // namespace gd::assets

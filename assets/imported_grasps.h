#pragma once

// Another method's grasps for a suite's (object, task) units, in our
// documented JSONL (docs/imported.md), one grasp per line:
//
//   {"object": "workshop_tools/Hammer", "task": "hammer", "hand": "allegro",
//    "pose": [x, y, z, qw, qx, qy, qz], "joints": {"joint_0.0": 0.12, ...},
//    "score": 0.93, "seed_index": 0}
//
// pose is the hand's root body R in the object frame O (X_OR; metres, a unit
// quaternion w first); joints are radians (metres for slides) by the hand's
// joint names; task, score and seed_index are optional. `gdbench
// export-plans` writes this format from a run.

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
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();
  std::vector<std::pair<std::string, double>> joints;  // in the file's order
  std::optional<double> score;
  std::optional<int> seed_index;
};

// Every line of `path` (blank lines skipped). Throws gd::InputError naming
// the file, the line and the key, with what was expected and what was found.
std::vector<ImportedGrasp> ReadImportedGrasps(const std::filesystem::path& path);

// The line of `grasps` for (object, task, hand, seed_index): one whose
// seed_index matches if any, else the highest score, else the first; null
// when none is for that (object, task, hand).
const ImportedGrasp* FindImportedGrasp(const std::vector<ImportedGrasp>& grasps,
                                       const std::string& object, const std::string& task,
                                       const std::string& hand, int seed_index);

// One line of the format (no newline).
std::string ImportedGraspLine(const ImportedGrasp& grasp);

}  // namespace gd::assets

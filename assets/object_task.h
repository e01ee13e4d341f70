#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gd::assets {

// One task of an object: what to do, the instruction a user would give, and
// the functional part a correct grasp holds (one of the object's part names).
struct ObjectTask {
  std::string task;         // e.g. "drink"
  std::string instruction;  // e.g. "Pick up the mug to drink from it."
  std::string part;         // e.g. "handle"
};

// `tasks.json`, read beside `parts.json` (a DexGraspNet object's
// coacd/ folder, or an annotation folder a benchmark names):
//
//   {"schema": 1, "category": "mug", "scale": 0.1,
//    "tasks": [{"task": "drink", "instruction": "Pick up the mug by its
//               handle to drink from it.", "part": "handle"}, ...]}
//
// `category` is what the object is, as a VLM would name it; `scale` (> 0,
// optional, default 1) the factor that makes the mesh metric for task
// trials (DexGraspNet's meshes are normalised; its grasps pick a scale each).
struct ObjectTasks {
  std::string category;
  double scale = 1;
  std::vector<ObjectTask> tasks;
};

// Throws gd::InputError naming the file and key: malformed JSON, a missing
// key, an empty name, a task twice, a part not among `parts` (when given).
ObjectTasks ReadObjectTasks(const std::filesystem::path& path,
                            const std::vector<std::string>& parts = {});

}  // namespace gd::assets

#include "assets/object_task.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "assets/error.h"
#include "assets/io.h"

namespace gd::assets {

ObjectTasks ReadObjectTasks(const std::filesystem::path& path,
                            const std::vector<std::string>& parts) {
  const std::string file = path.string();
  const nlohmann::json j = ReadJsonFile(path);
  if (!HasSchema(j, 1))
    throw InputError(fmt::format("{}: key 'schema': expected 1", file));
  for (const auto& [key, value] : j.items()) {
    if (key != "schema" && key != "category" && key != "scale" && key != "tasks")
      throw InputError(
          fmt::format("{}: unknown key '{}' (expected schema, category, scale, tasks)", file, key));
  }
  auto text = [&](const nlohmann::json& node, const char* key, const std::string& where) {
    if (!node.contains(key) || !node[key].is_string() || node[key].get<std::string>().empty())
      throw InputError(fmt::format("{}: key '{}{}': expected a non-empty string, found {}", file,
                                   where, key, node.contains(key) ? node[key].dump() : "nothing"));
    return node[key].get<std::string>();
  };
  ObjectTasks out;
  out.category = text(j, "category", "");
  if (j.contains("scale")) {
    if (!j["scale"].is_number() || !(j["scale"].get<double>() > 0))
      throw InputError(
          fmt::format("{}: key 'scale': expected a number > 0, found {}", file, j["scale"].dump()));
    out.scale = j["scale"].get<double>();
  }
  if (!j.contains("tasks") || !j["tasks"].is_array() || j["tasks"].empty())
    throw InputError(fmt::format("{}: key 'tasks': expected a non-empty list", file));
  for (size_t i = 0; i < j["tasks"].size(); ++i) {
    const nlohmann::json& t = j["tasks"][i];
    const std::string where = fmt::format("tasks[{}].", i);
    if (!t.is_object())
      throw InputError(fmt::format("{}: key 'tasks[{}]': expected a mapping", file, i));
    ObjectTask task{text(t, "task", where), text(t, "instruction", where), text(t, "part", where)};
    if (!parts.empty() && std::find(parts.begin(), parts.end(), task.part) == parts.end()) {
      throw InputError(fmt::format("{}: key '{}part': '{}' is not one of the object's parts ({})",
                                   file, where, task.part, fmt::join(parts, ", ")));
    }
    for (const ObjectTask& other : out.tasks)
      if (other.task == task.task)
        throw InputError(fmt::format("{}: key '{}task': '{}' twice", file, where, task.task));
    out.tasks.push_back(std::move(task));
  }
  return out;
}

}  // namespace gd::assets

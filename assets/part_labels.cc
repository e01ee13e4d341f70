#include "assets/part_labels.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <set>

#include "assets/error.h"
#include "assets/io.h"

namespace gd::assets {

PartLabels ReadPartLabels(const std::filesystem::path& path, const std::string& expected_per,
                          size_t expected_count) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileBytes(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed JSON: {}", path.string(), e.what()));
  }
  if (!j.is_object() || j.value("schema", 0) != 1) {
    throw InputError(fmt::format("{}: key 'schema': expected 1", path.string()));
  }
  if (!j.contains("per") || j["per"] != expected_per) {
    throw InputError(fmt::format("{}: key 'per': expected \"{}\", found {}", path.string(),
                                 expected_per, j.contains("per") ? j["per"].dump() : "nothing"));
  }
  const auto string_list = [&](const char* key) {
    std::vector<std::string> out;
    if (!j[key].is_array()) {
      throw InputError(fmt::format("{}: key '{}': expected a list of strings", path.string(), key));
    }
    for (const auto& item : j[key]) {
      if (!item.is_string()) {
        throw InputError(fmt::format("{}: key '{}': expected strings, found {}", path.string(), key,
                                     item.dump()));
      }
      out.push_back(item.get<std::string>());
    }
    return out;
  };
  PartLabels result;
  if (!j.contains("labels"))
    throw InputError(fmt::format("{}: key 'labels': missing", path.string()));
  result.labels = string_list("labels");
  if (result.labels.size() != expected_count) {
    throw InputError(fmt::format("{}: key 'labels': expected one label per {} ({}), found {}",
                                 path.string(), expected_per, expected_count,
                                 result.labels.size()));
  }
  const std::set<std::string> distinct(result.labels.begin(), result.labels.end());
  if (!j.contains("parts")) {
    result.parts.assign(distinct.begin(), distinct.end());
    return result;
  }
  result.parts = string_list("parts");
  const std::set<std::string> known(result.parts.begin(), result.parts.end());
  for (const std::string& label : distinct) {
    if (!known.count(label)) {
      throw InputError(fmt::format("{}: label '{}' is not in 'parts'", path.string(), label));
    }
  }
  return result;
}

}  // namespace gd::assets

#include "assets/part_labels.h"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/mesh.h"

namespace gd::assets {
namespace {

bool KnownPer(const std::string& per) { return per == "piece" || per == "face" || per == "point"; }

}  // namespace

PartLabels ReadPartLabels(const std::filesystem::path& path, const std::string& expected_per,
                          size_t expected_count) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!HasSchema(j, 1)) {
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
  result.per = expected_per;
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

PartLabels ReadMeshPartLabels(const std::filesystem::path& path,
                              const std::vector<TriangleMesh>& pieces) {
  std::string per = "piece";
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFileBytes(path));
    if (j.is_object() && j.contains("per") && j["per"] == "face") per = "face";
  } catch (const nlohmann::json::exception&) {
    // ReadPartLabels reports it.
  }
  size_t faces = 0;
  for (const TriangleMesh& piece : pieces) faces += static_cast<size_t>(piece.num_faces());
  return ReadPartLabels(path, per, per == "face" ? faces : pieces.size());
}

void WritePartLabels(const std::filesystem::path& path, const PartLabels& labels,
                     const std::string& per) {
  if (!KnownPer(per)) {
    throw InputError(fmt::format(
        "{}: 'per': expected \"piece\", \"face\" or \"point\", found \"{}\"", path.string(), per));
  }
  std::vector<std::string> parts = labels.parts;
  const std::set<std::string> distinct(labels.labels.begin(), labels.labels.end());
  if (parts.empty()) {
    parts.assign(distinct.begin(), distinct.end());
  } else {
    const std::set<std::string> known(parts.begin(), parts.end());
    for (const std::string& label : distinct) {
      if (!known.count(label)) {
        throw InputError(fmt::format("{}: label '{}' is not in 'parts'", path.string(), label));
      }
    }
  }
  // nlohmann's pretty printer would sort the keys and spread "parts" over
  // lines; this layout keeps the header on top and one label per line.
  const auto quoted = [](const std::string& s) { return nlohmann::json(s).dump(); };
  std::string text =
      fmt::format("{{\n  \"schema\": 1,\n  \"per\": {},\n  \"parts\": [", quoted(per));
  for (size_t i = 0; i < parts.size(); ++i) text += (i ? ", " : "") + quoted(parts[i]);
  text += "],\n  \"labels\": [";
  for (size_t i = 0; i < labels.labels.size(); ++i)
    text += (i ? ",\n    " : "\n    ") + quoted(labels.labels[i]);
  text += labels.labels.empty() ? "]\n}\n" : "\n  ]\n}\n";
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(fmt::format("{}: cannot write", path.string()));
}

}  // namespace gd::assets

#include "assets/yaml_input.h"

namespace gd::assets {

YAML::Node LoadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(
        fmt::format("{}: line {}: malformed YAML: {}", source, e.mark.line + 1, e.msg));
  }
}

void FailAtKey(const std::string& source, const YAML::Node& node, const std::string& key,
               const std::string& message) {
  // A key that is not there has no mark (yaml-cpp throws for one).
  const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  const std::string where = key.empty() ? "" : fmt::format("key '{}': ", key);
  throw InputError(line > 0 ? fmt::format("{}: line {}: {}{}", source, line, where, message)
                            : fmt::format("{}: {}{}", source, where, message));
}

std::string YamlText(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

void CheckYamlKeys(const YAML::Node& map, const std::set<std::string>& known,
                   const std::string& source, const std::string& where) {
  if (!map.IsMap())
    FailAtKey(source, map, where, fmt::format("expected a mapping, found '{}'", YamlText(map)));
  std::set<std::string> seen;
  for (const auto& entry : map) {
    // YAML allows any node as a key ("? [a, b]: 1"); names are scalars.
    if (!entry.first.IsScalar())
      FailAtKey(source, entry.first, where,
                fmt::format("expected names as keys, found the key '{}'", YamlText(entry.first)));
    const std::string key = entry.first.Scalar();
    // yaml-cpp keeps both entries of a repeated key and reads the first.
    if (!seen.insert(key).second) {
      FailAtKey(source, entry.first, where.empty() ? key : where + "." + key,
                "given twice (a mapping's keys are unique)");
    }
    if (!known.count(key)) {
      FailAtKey(source, entry.first, where.empty() ? key : where + "." + key,
                fmt::format("unknown key (known: {})", fmt::join(known, ", ")));
    }
  }
}

}  // namespace gd::assets

#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <type_traits>

#include "assets/error.h"

namespace gd::assets {

// YAML input whose errors name the file (`source`), the line and the key
// path: "<source>: line <n>: key '<key>': <message>" (no line when the node
// has none, no key part when `key` is empty). Shared by every YAML reader so
// that users see one style of message.

// Parses `text`; malformed YAML throws gd::InputError with its line.
YAML::Node LoadYaml(const std::string& text, const std::string& source);

[[noreturn]] void FailAtKey(const std::string& source, const YAML::Node& node,
                            const std::string& key, const std::string& message);

// The node as one line of YAML, for "found ..." in messages.
std::string YamlText(const YAML::Node& node);

// `node` as a T; a value of another type fails with "expected <expected>, found '<node>'".
template <typename T>
T YamlAs(const YAML::Node& node, const std::string& source, const std::string& key,
         const char* expected) {
  if (!node.IsDefined())
    FailAtKey(source, node, key, fmt::format("missing: expected {}", expected));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    FailAtKey(source, node, key, fmt::format("expected {}, found '{}'", expected, YamlText(node)));
  }
}

// `node` as a number in [min, max] (`unit` names its unit in messages, e.g.
// "m"); a non-number, NaN, infinity or a value outside fails naming the range.
// Every numeric suite key reads through this, so its range is in its message.
template <typename T>
T YamlNumberIn(const YAML::Node& node, const std::string& source, const std::string& key, T min,
               T max, const char* unit = "") {
  const std::string range =
      fmt::format("{} in [{}, {}]{}{}", std::is_integral_v<T> ? "an integer" : "a number", min, max,
                  *unit ? " " : "", unit);
  const T value = YamlAs<T>(node, source, key, range.c_str());
  if (!(value >= min && value <= max))
    FailAtKey(source, node, key, fmt::format("expected {}, found {}", range, YamlText(node)));
  return value;
}

// `map` is a mapping whose keys are all in `known`, each once; `where` is its key path.
void CheckYamlKeys(const YAML::Node& map, const std::set<std::string>& known,
                   const std::string& source, const std::string& where);

}  // namespace gd::assets

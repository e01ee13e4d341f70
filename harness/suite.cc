#include "harness/suite.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/yaml_input.h"
#include "harness/method.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

using assets::CheckYamlKeys;
using assets::FailAtKey;
using assets::YamlAs;

// The key a bare scalar stands for where a mapping may be written short
// (`protocol: dexgraspnet`, `hands: [allegro]`, `methods: [heuristic]`,
// `noise: structured-light`); "" where a scalar is only a value.
std::string ScalarStandsFor(const std::vector<std::string>& parts, size_t depth) {
  const std::string& top = parts[0];
  if ((top == "protocol" || top == "render") && depth == 0) return "name";
  if (top == "hands" && depth == 1) return "source";
  if (top == "methods" && depth == 1) return "name";
  if (top == "benchmarks" && depth == 2 && parts[2] == "protocol") return "name";
  if (top == "observation" && depth == 1 && parts[1] == "noise") return "model";
  return "";
}

// Sets `path` (dotted, list items by index) in `root` to the YAML value `text`.
void ApplyOverride(YAML::Node root, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(fmt::format("override '{}': expected key.path=value", assignment));
  }
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("override '{}': the value is not YAML: {}", assignment, e.msg));
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw InputError(fmt::format("override '{}': an empty key in '{}'", assignment, path));
  auto index_of = [&](const YAML::Node& list, const std::string& part) {
    size_t index = 0;
    if (part.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(
          fmt::format("override '{}': '{}' indexes a list: expected a number", assignment, part));
    index = std::stoul(part);
    if (index >= list.size()) {
      throw InputError(fmt::format("override '{}': index {} past the list's {} items", assignment,
                                   index, list.size()));
    }
    return index;
  };
  YAML::Node current = root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child =
        current.IsSequence() ? current[index_of(current, parts[i])] : current[parts[i]];
    if (child.IsScalar()) {
      // A short form becomes its mapping so that one field can be set.
      const std::string key = ScalarStandsFor(parts, i);
      if (key.empty()) {
        throw InputError(fmt::format("override '{}': '{}' is a value, not a mapping", assignment,
                                     fmt::join(parts.begin(), parts.begin() + i + 1, ".")));
      }
      YAML::Node mapping;
      mapping[key] = child.as<std::string>();
      if (current.IsSequence())
        current[index_of(current, parts[i])] = mapping;
      else
        current[parts[i]] = mapping;
      // reset() rebinds a handle; = would write into the tree.
      child.reset(current.IsSequence() ? current[index_of(current, parts[i])] : current[parts[i]]);
    }
    current.reset(child);
  }
  if (current.IsSequence()) {
    current[index_of(current, parts.back())] = value;
  } else if (current.IsScalar()) {
    throw InputError(fmt::format("override '{}': '{}' is a value, not a mapping", assignment,
                                 fmt::join(parts.begin(), parts.end() - 1, ".")));
  } else {
    current[parts.back()] = value;
  }
}

fs::path Resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

// `where`: the key path of the node, for messages ("protocol", "benchmarks.1.protocol").
metrics::SuccessProtocol ParseProtocolFields(const YAML::Node& node, const std::string& source,
                                             const std::string& where);

metrics::SuccessProtocol ParseProtocol(const YAML::Node& node, const std::string& source,
                                       const std::string& where) {
  if (!node) return metrics::SuccessProtocolPreset("dexgraspnet");
  try {
    if (node.IsScalar()) return metrics::SuccessProtocolPreset(node.as<std::string>());
  } catch (const InputError& e) {
    FailAtKey(source, node, where, e.what());
  }
  const metrics::SuccessProtocol protocol = ParseProtocolFields(node, source, where);
  if (const auto problem = metrics::ProtocolProblem(protocol)) {
    const YAML::Node at = node[problem->first] ? node[problem->first] : node;
    FailAtKey(source, at, where + "." + problem->first, problem->second);
  }
  return protocol;
}

// The mapping's fields over its preset's.
metrics::SuccessProtocol ParseProtocolFields(const YAML::Node& node, const std::string& source,
                                             const std::string& where) {
  if (!node.IsMap()) FailAtKey(source, node, where, "expected a preset name or a mapping");
  metrics::SuccessProtocol protocol;
  try {
    protocol = metrics::SuccessProtocolPreset(
        node["name"] ? YamlAs<std::string>(node["name"], source, where + ".name", "a name")
                     : std::string("dexgraspnet"));
  } catch (const InputError& e) {
    FailAtKey(source, node["name"], where + ".name", e.what());
  }
  std::set<std::string> known;
  protocol.ForEachField([&](const char* name, auto&) { known.insert(name); });
  CheckYamlKeys(node, known, source, where);
  protocol.ForEachField([&](const char* name, auto& field) {
    using T = std::decay_t<decltype(field)>;
    const std::string key = where + "." + name;
    if (std::string(name) == "name" || !node[name]) return;
    if constexpr (std::is_same_v<T, bool>)
      field = YamlAs<bool>(node[name], source, key, "true or false");
    else if constexpr (std::is_same_v<T, int>)
      field = YamlAs<int>(node[name], source, key, "an integer");
    else if constexpr (std::is_same_v<T, double>)
      field = YamlAs<double>(node[name], source, key, "a number");
    else
      field = YamlAs<std::string>(node[name], source, key, "a string");
  });
  return protocol;
}

void EmitProtocol(YAML::Emitter& out, metrics::SuccessProtocol protocol) {
  out << YAML::BeginMap;
  protocol.ForEachField(
      [&](const char* name, auto& field) { out << YAML::Key << name << YAML::Value << field; });
  out << YAML::EndMap;
}

// Each method runs on some benchmark, and a benchmark's `methods:` names
// only methods that can run on it; pairs left out by default go to notes.
void CheckMethodsRun(Suite& suite, const YAML::Node& root) {
  const std::string& source = suite.source.string();
  std::vector<bool> runs(suite.methods.size(), false);
  for (size_t b = 0; b < suite.benchmarks.size(); ++b) {
    const BenchmarkSpec& benchmark = suite.benchmarks[b];
    const BenchmarkKind& kind = *FindBenchmarkKind(benchmark.name);
    for (const std::string& name : benchmark.methods) {
      if (std::none_of(suite.methods.begin(), suite.methods.end(),
                       [&](const MethodSpec& m) { return m.name == name; })) {
        FailAtKey(source, root["benchmarks"][b]["methods"], fmt::format("benchmarks.{}.methods", b),
                  fmt::format("no method named '{}' in the suite's methods", name));
      }
    }
    for (size_t m = 0; m < suite.methods.size(); ++m) {
      const MethodSpec& method = suite.methods[m];
      const bool named = std::find(benchmark.methods.begin(), benchmark.methods.end(),
                                   method.name) != benchmark.methods.end();
      if (!benchmark.methods.empty() && !named) continue;
      const std::string why = WhyNotRunnable(method.method->Needs(), kind);
      if (why.empty()) {
        runs[m] = true;
      } else if (named) {
        FailAtKey(source, root["benchmarks"][b]["methods"], fmt::format("benchmarks.{}.methods", b),
                  fmt::format("{} cannot run on {}: {}", method.name, benchmark.name, why));
      } else {
        const std::string note =
            fmt::format("{} does not run on {}: {}", method.name, benchmark.name, why);
        if (std::find(suite.notes.begin(), suite.notes.end(), note) == suite.notes.end())
          suite.notes.push_back(note);
      }
    }
  }
  for (size_t m = 0; m < suite.methods.size(); ++m) {
    if (runs[m]) continue;
    std::vector<std::string> why;
    for (const BenchmarkSpec& benchmark : suite.benchmarks) {
      why.push_back(
          benchmark.methods.empty()
              ? WhyNotRunnable(suite.methods[m].method->Needs(), *FindBenchmarkKind(benchmark.name))
              : fmt::format("benchmark {} does not list it", benchmark.name));
    }
    const YAML::Node node = root["methods"][m];
    FailAtKey(source, node, fmt::format("methods.{}", m),
              fmt::format("{} runs on none of the suite's benchmarks: {}", suite.methods[m].name,
                          fmt::join(why, "; ")));
  }
}

}  // namespace

std::string StableHash(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return fmt::format("{:016x}", hash);
}

namespace {

// An error at a key a command-line override set is the override's, not the
// file's: "override 'protocol.timestep=0' (command line): key ...: ...".
std::string BlameOverride(const std::string& message, const std::vector<std::string>& overrides) {
  const size_t key_at = message.find("key '");
  if (key_at == std::string::npos) return message;
  const size_t key_end = message.find('\'', key_at + 5);
  if (key_end == std::string::npos) return message;
  const std::string key = message.substr(key_at + 5, key_end - key_at - 5);
  for (const std::string& o : overrides) {
    const std::string path = o.substr(0, o.find('='));
    if (key == path || key.rfind(path + ".", 0) == 0 || path.rfind(key + ".", 0) == 0)
      return fmt::format("override '{}' (command line): {}", o, message.substr(key_at));
  }
  return message;
}

Suite ParseSuiteRoot(const YAML::Node& root, const std::string& source, const fs::path& base_dir);

}  // namespace

Suite ParseSuite(const std::string& yaml, const std::string& source, const fs::path& base_dir,
                 const std::vector<std::string>& overrides) {
  YAML::Node root = assets::LoadYaml(yaml, source);
  if (!root.IsMap()) throw InputError(fmt::format("{}: expected a mapping at the top", source));
  for (const std::string& o : overrides) ApplyOverride(root, o);
  try {
    return ParseSuiteRoot(root, source, base_dir);
  } catch (const InputError& e) {
    throw InputError(BlameOverride(e.what(), overrides));
  }
}

namespace {

Suite ParseSuiteRoot(const YAML::Node& root, const std::string& source, const fs::path& base_dir) {
  CheckYamlKeys(root,
                {"suite", "benchmarks", "hands", "methods", "seeds", "protocol", "render",
                 "observation", "categories"},
                source, "");

  Suite suite;
  suite.source = source;
  suite.name = root["suite"] ? YamlAs<std::string>(root["suite"], source, "suite", "a name")
                             : fs::path(source).stem().string();
  if (root["seeds"]) suite.seeds = assets::YamlNumberIn(root["seeds"], source, "seeds", 1, 1000);

  if (!root["benchmarks"] || !root["benchmarks"].IsSequence() || root["benchmarks"].size() == 0) {
    FailAtKey(source, root, "benchmarks", "expected a list of benchmarks");
  }
  for (size_t i = 0; i < root["benchmarks"].size(); ++i) {
    const YAML::Node b = root["benchmarks"][i];
    const std::string where = fmt::format("benchmarks.{}", i);
    CheckYamlKeys(b,
                  {"name", "root", "annotations", "split", "objects", "grasps_per_object", "hands",
                   "methods", "protocol"},
                  source, where);
    const SuiteNode entry(b, source, where, base_dir);
    BenchmarkSpec spec;
    const std::string names = fmt::format("{}", fmt::join(BenchmarkKindNames(), ", "));
    spec.name = entry.Get<std::string>("name", names.c_str());
    const BenchmarkKind* kind = FindBenchmarkKind(spec.name);
    if (kind == nullptr)
      entry.Fail("name", fmt::format("expected {}, found '{}'", names, spec.name));
    if (b["root"]) spec.root = entry.Path("root");
    if (b["annotations"]) spec.annotations = entry.Path("annotations");
    if (kind->needs_root && !kind->generate && spec.root.empty())
      entry.Fail("root", fmt::format("a {} benchmark needs a root", spec.name));
    spec.split = b["split"] ? entry.Get<std::string>("split", "a name") : spec.name;
    if (b["objects"])
      spec.objects = entry.Get<std::vector<std::string>>("objects", "a list of codes");
    if (b["grasps_per_object"])  // 0: every record
      spec.grasps_per_object = entry.GetNumberIn("grasps_per_object", 0, 100000);
    if (b["hands"])
      spec.hands = entry.Get<std::vector<std::string>>("hands", "a list of hand names");
    if (b["methods"])
      spec.methods = entry.Get<std::vector<std::string>>("methods", "a list of method names");
    if (b["protocol"]) spec.protocol = ParseProtocol(b["protocol"], source, where + ".protocol");
    if (kind->check) kind->check(spec, entry);
    suite.benchmarks.push_back(spec);
  }

  if (!root["hands"] || !root["hands"].IsSequence() || root["hands"].size() == 0) {
    FailAtKey(source, root, "hands", "expected a list of hands");
  }
  for (size_t i = 0; i < root["hands"].size(); ++i) {
    const YAML::Node h = root["hands"][i];
    const std::string where = fmt::format("hands.{}", i);
    HandSpec spec;
    if (h.IsScalar()) {
      spec.source = h.as<std::string>();
    } else {
      CheckYamlKeys(h, {"name", "source", "asset_root", "search_paths", "kp", "kv", "force_limit"},
                    source, where);
      if (!h["source"])
        FailAtKey(source, h, where + ".source", "missing: expected a built-in hand or a file");
      spec.source =
          YamlAs<std::string>(h["source"], source, where + ".source", "a built-in hand or a file");
      if (h["name"]) spec.name = YamlAs<std::string>(h["name"], source, where + ".name", "a name");
      if (h["asset_root"])
        spec.load.asset_root =
            Resolve(base_dir,
                    YamlAs<std::string>(h["asset_root"], source, where + ".asset_root", "a path"));
      if (h["search_paths"]) {
        for (const std::string& p : YamlAs<std::vector<std::string>>(
                 h["search_paths"], source, where + ".search_paths", "a list of paths")) {
          spec.load.search_paths.push_back(Resolve(base_dir, p));
        }
      }
      // Gains and limits in the hand's own units (N/m or N·m/rad, N or N·m).
      auto gain = [&](const char* key, double& value, bool zero_ok) {
        if (!h[key]) return;
        value = YamlAs<double>(h[key], source, where + "." + key, "a number");
        if (!std::isfinite(value) || value < 0 || (!zero_ok && value == 0) || value > 1e6)
          FailAtKey(source, h[key], where + "." + key,
                    fmt::format("expected a number in {}0, 1e6], found {}", zero_ok ? "[" : "(",
                                assets::YamlText(h[key])));
      };
      gain("kp", spec.kp, false);
      gain("kv", spec.kv, true);
      gain("force_limit", spec.force_limit, false);
    }
    const bool builtin =
        !fs::path(spec.source).has_parent_path() && fs::path(spec.source).extension().empty();
    if (!builtin) spec.source = Resolve(base_dir, spec.source).string();
    if (spec.name.empty())
      spec.name = builtin ? spec.source : fs::path(spec.source).stem().string();
    suite.hands.push_back(spec);
  }

  const YAML::Node methods = root["methods"];
  if (!methods || !methods.IsSequence() || methods.size() == 0)
    FailAtKey(source, root, "methods", "expected a list of methods");
  for (size_t i = 0; i < methods.size(); ++i) {
    const YAML::Node m = methods[i];
    const SuiteNode entry(m, source, fmt::format("methods.{}", i), base_dir);
    MethodSpec spec;
    const std::string names = fmt::format("{}", fmt::join(MethodKindNames(), ", "));
    spec.name =
        m.IsScalar() ? m.as<std::string>() : entry.Get<std::string>("name", "a method name");
    const MethodKind* kind = FindMethodKind(spec.name);
    if (kind == nullptr) {
      FailAtKey(source, m.IsScalar() ? m : m["name"], entry.Key("name"),
                fmt::format("expected {}, found '{}'", names, spec.name));
    }
    if (!m.IsScalar()) {
      std::set<std::string> known{"name", "variant", "palm_backoff"};
      known.insert(kind->keys.begin(), kind->keys.end());
      CheckYamlKeys(m, known, source, entry.where());
      if (m["palm_backoff"]) spec.palm_backoff = entry.GetNumberIn("palm_backoff", -0.1, 0.1, "m");
    }
    spec.method = kind->make(entry);
    spec.variant = entry.Has("variant") ? entry.Get<std::string>("variant", "a name")
                                        : spec.method->DefaultVariant();
    suite.methods.push_back(spec);
  }
  suite.protocol = ParseProtocol(root["protocol"], source, "protocol");
  if (root["render"]) suite.render = ParseRenderSpec(root["render"], source, "render");
  if (const YAML::Node categories = root["categories"]) {
    if (!categories.IsMap())
      FailAtKey(source, categories, "categories",
                "expected a mapping of group names to lists of object-code patterns");
    for (const auto& entry : categories) {
      const std::string name =
          YamlAs<std::string>(entry.first, source, "categories", "a group name");
      const std::string key = "categories." + name;
      if (!entry.second.IsSequence() || entry.second.size() == 0)
        FailAtKey(source, entry.second, key, "expected a list of object-code patterns");
      std::vector<std::string> patterns;
      for (size_t i = 0; i < entry.second.size(); ++i)
        patterns.push_back(YamlAs<std::string>(entry.second[i], source,
                                               fmt::format("{}[{}]", key, i), "a pattern"));
      suite.categories.emplace_back(name, patterns);
    }
  }
  if (root["observation"])
    suite.observation =
        ParseObservationOptions(root["observation"], source, "observation", base_dir);
  for (size_t i = 0; i < suite.benchmarks.size(); ++i) {
    for (const std::string& name : suite.benchmarks[i].hands) {
      if (std::none_of(suite.hands.begin(), suite.hands.end(),
                       [&](const HandSpec& h) { return h.name == name; })) {
        FailAtKey(source, root["benchmarks"][i]["hands"], fmt::format("benchmarks.{}.hands", i),
                  fmt::format("no hand named '{}' in the suite's hands", name));
      }
    }
  }
  CheckMethodsRun(suite, root);
  return suite;
}
}  // namespace

Suite LoadSuite(const fs::path& path, const std::vector<std::string>& overrides) {
  return ParseSuite(assets::ReadFileBytes(path), path.string(), fs::absolute(path).parent_path(),
                    overrides);
}

std::string ResolvedYaml(const Suite& suite) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "suite" << YAML::Value << suite.name;
  out << YAML::Key << "seeds" << YAML::Value << suite.seeds;
  out << YAML::Key << "benchmarks" << YAML::Value << YAML::BeginSeq;
  for (const BenchmarkSpec& b : suite.benchmarks) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << b.name;
    if (!b.root.empty()) out << YAML::Key << "root" << YAML::Value << b.root.string();
    if (!b.annotations.empty())
      out << YAML::Key << "annotations" << YAML::Value << b.annotations.string();
    out << YAML::Key << "split" << YAML::Value << b.split;
    out << YAML::Key << "objects" << YAML::Value << YAML::Flow << b.objects;
    out << YAML::Key << "grasps_per_object" << YAML::Value << b.grasps_per_object;
    if (!b.hands.empty()) out << YAML::Key << "hands" << YAML::Value << YAML::Flow << b.hands;
    if (!b.methods.empty()) out << YAML::Key << "methods" << YAML::Value << YAML::Flow << b.methods;
    if (b.protocol) {
      out << YAML::Key << "protocol" << YAML::Value;
      EmitProtocol(out, *b.protocol);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "hands" << YAML::Value << YAML::BeginSeq;
  for (const HandSpec& h : suite.hands) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << h.name << YAML::Key << "source"
        << YAML::Value << h.source;
    if (!h.load.asset_root.empty())
      out << YAML::Key << "asset_root" << YAML::Value << h.load.asset_root.string();
    if (!h.load.search_paths.empty()) {
      out << YAML::Key << "search_paths" << YAML::Value << YAML::BeginSeq;
      for (const fs::path& p : h.load.search_paths) out << p.string();
      out << YAML::EndSeq;
    }
    if (h.kp >= 0) out << YAML::Key << "kp" << YAML::Value << h.kp;
    if (h.kv >= 0) out << YAML::Key << "kv" << YAML::Value << h.kv;
    if (h.force_limit >= 0) out << YAML::Key << "force_limit" << YAML::Value << h.force_limit;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "methods" << YAML::Value << YAML::BeginSeq;
  for (const MethodSpec& m : suite.methods) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << m.name << YAML::Key << "variant"
        << YAML::Value << m.variant << YAML::Key << "palm_backoff" << YAML::Value << m.palm_backoff;
    m.method->EmitConfig(out);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "protocol" << YAML::Value;
  EmitProtocol(out, suite.protocol);
  out << YAML::Key << "observation" << YAML::Value;
  EmitObservationOptions(out, suite.observation);
  if (!suite.categories.empty()) {
    out << YAML::Key << "categories" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, patterns] : suite.categories)
      out << YAML::Key << name << YAML::Value << YAML::Flow << patterns;
    out << YAML::EndMap;
  }
  // Only when on: suites without rendering keep their config hash (and resume).
  if (suite.render.enabled) {
    out << YAML::Key << "render" << YAML::Value;
    EmitRenderSpec(out, suite.render);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string ConfigHash(const Suite& suite) { return StableHash(ResolvedYaml(suite)); }

}  // namespace gd::harness

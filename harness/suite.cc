#include "harness/suite.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/yaml_input.h"
#include "benchmarks/synthetic/synthetic_demo.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

using assets::CheckYamlKeys;
using assets::FailAtKey;
using assets::YamlAs;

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
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node current = chain.back();
    const std::string& part = parts[i];
    if (current.IsSequence()) {
      size_t index = 0;
      try {
        index = std::stoul(part);
      } catch (const std::exception&) {
        throw InputError(
            fmt::format("override '{}': '{}' indexes a list: expected a number", assignment, part));
      }
      if (index >= current.size()) {
        throw InputError(fmt::format("override '{}': index {} past the list's {} items", assignment,
                                     index, current.size()));
      }
      chain.push_back(current[index]);
    } else {
      if (current[part].IsScalar() && parts[i] == "protocol") {
        // `protocol: name` becomes a mapping so that one field can be overridden.
        YAML::Node named;
        named["name"] = current[part].as<std::string>();
        current[part] = named;
      }
      chain.push_back(current[part]);
    }
  }
  YAML::Node parent = chain.back();
  if (parent.IsSequence()) {
    parent[std::stoul(parts.back())] = value;
  } else {
    parent[parts.back()] = value;
  }
}

fs::path Resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

DemoSource ParseDemoSource(const std::string& text, const fs::path& base_dir,
                           const std::string& source, const YAML::Node& node,
                           const std::string& key) {
  DemoSource demos;
  const size_t colon = text.find(':');
  const std::string kind = colon == std::string::npos ? "folder" : text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? text : text.substr(colon + 1);
  if (kind == "synthetic") {
    const std::vector<std::string> profiles = benchmarks::synthetic::CorruptionProfileNames();
    if (std::find(profiles.begin(), profiles.end(), rest) == profiles.end()) {
      FailAtKey(source, node, key,
                fmt::format("synthetic profile '{}': expected one of {}", rest,
                            fmt::join(profiles, ", ")));
    }
    demos.profile = rest;
  } else if (kind == "folder" || kind == "providers") {
    if (rest.empty()) FailAtKey(source, node, key, fmt::format("expected {}:<path>", kind));
    demos.path = Resolve(base_dir, rest);
  } else {
    FailAtKey(source, node, key,
              fmt::format(
                  "expected synthetic:<profile>, folder:<dir> or providers:<file.yaml>, found '{}'",
                  text));
  }
  demos.kind = kind;
  return demos;
}

// `where`: the key path of the node, for messages ("protocol", "benchmarks.1.protocol").
metrics::SuccessProtocol ParseProtocol(const YAML::Node& node, const std::string& source,
                                       const std::string& where) {
  if (!node) return metrics::SuccessProtocolPreset("dexgraspnet");
  try {
    if (node.IsScalar()) return metrics::SuccessProtocolPreset(node.as<std::string>());
  } catch (const InputError& e) {
    FailAtKey(source, node, where, e.what());
  }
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

}  // namespace

std::string StableHash(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return fmt::format("{:016x}", hash);
}

Suite ParseSuite(const std::string& yaml, const std::string& source, const fs::path& base_dir,
                 const std::vector<std::string>& overrides) {
  YAML::Node root = assets::LoadYaml(yaml, source);
  if (!root.IsMap()) throw InputError(fmt::format("{}: expected a mapping at the top", source));
  for (const std::string& o : overrides) ApplyOverride(root, o);
  CheckYamlKeys(root, {"suite", "benchmarks", "hands", "methods", "seeds", "protocol", "render"},
                source, "");

  Suite suite;
  suite.source = source;
  suite.name = root["suite"] ? YamlAs<std::string>(root["suite"], source, "suite", "a name")
                             : fs::path(source).stem().string();
  if (root["seeds"]) suite.seeds = YamlAs<int>(root["seeds"], source, "seeds", "an integer");
  if (suite.seeds < 1) FailAtKey(source, root["seeds"], "seeds", "expected at least 1");

  if (!root["benchmarks"] || !root["benchmarks"].IsSequence() || root["benchmarks"].size() == 0) {
    FailAtKey(source, root, "benchmarks", "expected a list of benchmarks");
  }
  for (size_t i = 0; i < root["benchmarks"].size(); ++i) {
    const YAML::Node b = root["benchmarks"][i];
    const std::string where = fmt::format("benchmarks.{}", i);
    CheckYamlKeys(b, {"name", "root", "split", "objects", "grasps_per_object", "hands", "protocol"},
                  source, where);
    BenchmarkSpec spec;
    const char* kNames = "dexgraspnet, mini, taskgrasp or mini-taskgrasp";
    spec.name = YamlAs<std::string>(b["name"], source, where + ".name", kNames);
    if (spec.name != "dexgraspnet" && spec.name != "mini" && !spec.IsTaskGrasp()) {
      FailAtKey(source, b["name"], where + ".name",
                fmt::format("expected {}, found '{}'", kNames, spec.name));
    }
    if (b["root"])
      spec.root =
          Resolve(base_dir, YamlAs<std::string>(b["root"], source, where + ".root", "a path"));
    if ((spec.name == "dexgraspnet" || spec.name == "taskgrasp") && spec.root.empty())
      FailAtKey(source, b, where + ".root", fmt::format("a {} benchmark needs a root", spec.name));
    spec.split = b["split"] ? YamlAs<std::string>(b["split"], source, where + ".split", "a name")
                 : spec.IsTaskGrasp() ? "t/0"
                                      : spec.name;
    if (spec.IsTaskGrasp() &&
        (spec.split.size() != 3 || std::string("toi").find(spec.split[0]) == std::string::npos ||
         spec.split[1] != '/' || spec.split[2] < '0' || spec.split[2] > '3')) {
      FailAtKey(source, b["split"], where + ".split",
                fmt::format("expected a TaskGrasp fold t/0..3, o/0..3 or i/0..3, found '{}'",
                            spec.split));
    }
    if (b["objects"])
      spec.objects = YamlAs<std::vector<std::string>>(b["objects"], source, where + ".objects",
                                                      "a list of codes");
    if (b["grasps_per_object"])
      spec.grasps_per_object =
          YamlAs<int>(b["grasps_per_object"], source, where + ".grasps_per_object", "an integer");
    if (b["hands"])
      spec.hands = YamlAs<std::vector<std::string>>(b["hands"], source, where + ".hands",
                                                    "a list of hand names");
    if (b["protocol"]) spec.protocol = ParseProtocol(b["protocol"], source, where + ".protocol");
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
      if (h["kp"]) spec.kp = YamlAs<double>(h["kp"], source, where + ".kp", "a number");
      if (h["kv"]) spec.kv = YamlAs<double>(h["kv"], source, where + ".kv", "a number");
      if (h["force_limit"])
        spec.force_limit =
            YamlAs<double>(h["force_limit"], source, where + ".force_limit", "a number");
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
    const std::string where = fmt::format("methods.{}", i);
    MethodSpec spec;
    bool variant_given = false;
    if (m.IsScalar()) {
      spec.name = m.as<std::string>();
    } else {
      CheckYamlKeys(m, {"name", "variant", "palm_backoff", "demos", "demo_strength", "pipeline"},
                    source, where);
      spec.name = YamlAs<std::string>(m["name"], source, where + ".name", "a method name");
      if (m["variant"]) {
        spec.variant = YamlAs<std::string>(m["variant"], source, where + ".variant", "a name");
        variant_given = true;
      }
      if (m["palm_backoff"])
        spec.palm_backoff =
            YamlAs<double>(m["palm_backoff"], source, where + ".palm_backoff", "metres");
    }
    if (spec.name != "dataset" && spec.name != "heuristic-palm-facing" &&
        spec.name != "random-candidate" && spec.name != kGraspDreamerMethod) {
      FailAtKey(source, m, where + ".name",
                fmt::format("expected dataset, heuristic-palm-facing, random-candidate or "
                            "graspdreamer, found '{}'",
                            spec.name));
    }
    if (!m.IsScalar()) {
      for (const char* key : {"demos", "demo_strength", "pipeline"}) {
        if (m[key] && spec.name != kGraspDreamerMethod)
          FailAtKey(source, m[key], where + "." + key, "only the graspdreamer method takes it");
      }
      if (m["demos"]) {
        const std::string text =
            YamlAs<std::string>(m["demos"], source, where + ".demos", "a demo source");
        spec.demos = ParseDemoSource(text, base_dir, source, m["demos"], where + ".demos");
      }
      if (m["demo_strength"]) {
        spec.demos.strength =
            YamlAs<double>(m["demo_strength"], source, where + ".demo_strength", "a number");
      }
      if (const YAML::Node p = m["pipeline"]) {
        const std::string key = where + ".pipeline";
        CheckYamlKeys(p,
                      {"hand_opt", "taxonomy", "contact", "taxonomy_rules", "grasp_type_provider"},
                      source, key);
        if (p["hand_opt"])
          spec.pipeline.hand_opt =
              YamlAs<bool>(p["hand_opt"], source, key + ".hand_opt", "true or false");
        if (p["taxonomy"])
          spec.pipeline.taxonomy =
              YamlAs<bool>(p["taxonomy"], source, key + ".taxonomy", "true or false");
        if (p["contact"])
          spec.pipeline.contact =
              YamlAs<bool>(p["contact"], source, key + ".contact", "true or false");
        if (p["taxonomy_rules"]) {
          spec.pipeline.taxonomy_rules = Resolve(
              base_dir,
              YamlAs<std::string>(p["taxonomy_rules"], source, key + ".taxonomy_rules", "a path"));
        }
        if (p["grasp_type_provider"]) {
          spec.pipeline.grasp_type_provider =
              ParseProviderSpec(p["grasp_type_provider"], source, key + ".grasp_type_provider");
        }
      }
    }
    if (spec.name == kGraspDreamerMethod && !variant_given)
      spec.variant = spec.pipeline.VariantName();
    suite.methods.push_back(spec);
  }
  suite.protocol = ParseProtocol(root["protocol"], source, "protocol");
  if (root["render"]) suite.render = ParseRenderSpec(root["render"], source, "render");
  for (size_t i = 0; i < suite.benchmarks.size(); ++i) {
    for (const std::string& name : suite.benchmarks[i].hands) {
      if (std::none_of(suite.hands.begin(), suite.hands.end(),
                       [&](const HandSpec& h) { return h.name == name; })) {
        FailAtKey(source, root["benchmarks"][i]["hands"], fmt::format("benchmarks.{}.hands", i),
                  fmt::format("no hand named '{}' in the suite's hands", name));
      }
    }
  }
  return suite;
}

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
    out << YAML::Key << "split" << YAML::Value << b.split;
    out << YAML::Key << "objects" << YAML::Value << YAML::Flow << b.objects;
    out << YAML::Key << "grasps_per_object" << YAML::Value << b.grasps_per_object;
    if (!b.hands.empty()) out << YAML::Key << "hands" << YAML::Value << YAML::Flow << b.hands;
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
    if (m.name == kGraspDreamerMethod) {
      out << YAML::Key << "demos" << YAML::Value << m.demos.Text() << YAML::Key << "demo_strength"
          << YAML::Value << m.demos.strength << YAML::Key << "pipeline" << YAML::Value
          << YAML::BeginMap << YAML::Key << "hand_opt" << YAML::Value << m.pipeline.hand_opt
          << YAML::Key << "taxonomy" << YAML::Value << m.pipeline.taxonomy << YAML::Key << "contact"
          << YAML::Value << m.pipeline.contact;
      if (!m.pipeline.taxonomy_rules.empty())
        out << YAML::Key << "taxonomy_rules" << YAML::Value << m.pipeline.taxonomy_rules.string();
      if (const auto& provider = m.pipeline.grasp_type_provider) {
        out << YAML::Key << "grasp_type_provider" << YAML::Value << YAML::BeginMap << YAML::Key
            << "command" << YAML::Value << YAML::Flow << provider->command << YAML::Key << "shell"
            << YAML::Value << provider->shell << YAML::Key << "timeout_s" << YAML::Value
            << provider->timeout_s << YAML::Key << "retries" << YAML::Value << provider->retries
            << YAML::EndMap;
      }
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "protocol" << YAML::Value;
  EmitProtocol(out, suite.protocol);
  // Only when on: suites without rendering keep their config hash (and resume).
  if (suite.render.enabled) {
    out << YAML::Key << "render" << YAML::Value;
    EmitRenderSpec(out, suite.render);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string DemoSource::Label() const {
  return kind == "synthetic" ? profile : path.filename().string();
}

std::string DemoSource::Text() const {
  return kind == "synthetic" ? "synthetic:" + profile : kind + ":" + path.string();
}

std::string PipelineSwitches::VariantName() const {
  std::vector<std::string> off;
  if (!hand_opt) off.push_back("hand_opt=off");
  if (!taxonomy) off.push_back("taxonomy=off");
  if (!contact) off.push_back("contact=off");
  return off.empty() ? "full" : fmt::format("{}", fmt::join(off, ","));
}

std::string ConfigHash(const Suite& suite) { return StableHash(ResolvedYaml(suite)); }

}  // namespace gd::harness

#pragma once

// Methods and benchmark kinds by name. Each implementation registers itself
// from its own file (harness/methods/, harness/benchmarks/, or a test) with
//
//   const bool kRegistered = gd::harness::RegisterMethodKind({...});
//
// at namespace scope; the suite reader and the runner look names up here.
// Registration happens during static initialisation, so the files must be
// linked as objects (the gd_harness_methods and gd_harness_benchmarks
// object libraries), not pulled from an archive.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "assets/yaml_input.h"
#include "harness/benchmark.h"
#include "harness/method.h"

namespace gd::harness {

// One mapping of a suite file (or a scalar: a bare name), with where it sits,
// for a kind's own keys. Messages have the suite reader's form:
// "<file>: line <n>: key '<where>.<key>': <message>".
class SuiteNode {
 public:
  SuiteNode(YAML::Node node, std::string source, std::string where, std::filesystem::path base_dir)
      : node_(std::move(node)),
        source_(std::move(source)),
        where_(std::move(where)),
        base_dir_(std::move(base_dir)) {}

  bool Has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  template <typename T>
  T Get(const std::string& key, const char* expected) const {
    if (!Has(key)) Fail(key, fmt::format("missing: expected {}", expected));
    return assets::YamlAs<T>(node_[key], source_, Key(key), expected);
  }
  // A number in [min, max] (assets::YamlNumberIn).
  template <typename T>
  T GetNumberIn(const std::string& key, T min, T max, const char* unit = "") const {
    return assets::YamlNumberIn<T>(node_[key], source_, Key(key), min, max, unit);
  }
  // A path, resolved against the suite file's folder.
  std::filesystem::path Path(const std::string& key) const;
  SuiteNode Child(const std::string& key) const {
    return SuiteNode(node_[key], source_, Key(key), base_dir_);
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    assets::FailAtKey(source_, Has(key) ? node_[key] : node_, Key(key), message);
  }
  std::string Key(const std::string& key) const { return where_ + "." + key; }

  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }
  const std::string& where() const { return where_; }
  const std::filesystem::path& base_dir() const { return base_dir_; }

 private:
  YAML::Node node_;
  std::string source_, where_;
  std::filesystem::path base_dir_;
};

struct MethodKind {
  std::string name;
  std::string summary;  // one line: what it does, for messages and --help
  // Its own suite keys, beyond name, variant and palm_backoff.
  std::vector<std::string> keys;
  // Reads those keys from the method's entry (a scalar when the suite gives
  // the bare name); throws gd::InputError through SuiteNode::Fail.
  std::function<std::shared_ptr<const Method>(const SuiteNode& entry)> make;
};

struct BenchmarkKind {
  std::string name;
  std::string summary;
  std::vector<UnitKind> units;  // the units it has
  unsigned inputs = 0;          // the MethodInputFlag bits its objects can give
  bool needs_root = false;      // a tree on disk at `root`
  // Validates the spec's generic keys for this kind and fills its defaults
  // (the split label is the kind's name unless this sets one); optional.
  std::function<void(BenchmarkSpec& spec, const SuiteNode& entry)> check;
  // For kinds whose tree the harness writes itself when no root is given:
  // writes it under `inputs` and returns its root. Called once per run for
  // all benchmarks of the kind; the tree must be a function of nothing else.
  std::function<std::filesystem::path(const std::filesystem::path& inputs)> generate;
  std::function<std::unique_ptr<const Benchmark>(const BenchmarkSpec& spec)> make;
};

// Throw std::logic_error for a name registered twice; return true.
bool RegisterMethodKind(MethodKind kind);
bool RegisterBenchmarkKind(BenchmarkKind kind);
// nullptr when unknown.
const MethodKind* FindMethodKind(const std::string& name);
const BenchmarkKind* FindBenchmarkKind(const std::string& name);
std::vector<std::string> MethodKindNames();  // sorted
std::vector<std::string> BenchmarkKindNames();

// Whether a method with `needs` can run on a kind, and if not, why not
// ("it needs annotated grasp candidates, which mini does not have").
std::string WhyNotRunnable(const MethodNeeds& needs, const BenchmarkKind& kind);

// The suite's benchmark as an implementation (its root in place).
std::unique_ptr<const Benchmark> MakeBenchmark(const BenchmarkSpec& spec);

}  // namespace gd::harness

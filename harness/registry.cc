#include "harness/registry.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>

#include "assets/error.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

template <typename Kind>
struct Registry {
  std::mutex mutex;
  std::map<std::string, Kind> kinds;

  bool Add(Kind kind, const char* what) {
    std::lock_guard lock(mutex);
    const std::string name = kind.name;
    if (name.empty() || !kind.make)
      throw std::logic_error(fmt::format("a {} kind needs a name and a factory", what));
    if (!kinds.emplace(name, std::move(kind)).second)
      throw std::logic_error(fmt::format("{} '{}' is registered twice", what, name));
    return true;
  }
  const Kind* Find(const std::string& name) {
    std::lock_guard lock(mutex);
    const auto it = kinds.find(name);
    return it == kinds.end() ? nullptr : &it->second;
  }
  std::vector<std::string> Names() {
    std::lock_guard lock(mutex);
    std::vector<std::string> names;
    for (const auto& [name, kind] : kinds) names.push_back(name);
    return names;
  }
};

// Function-local: registrars in other files run during static initialisation.
Registry<MethodKind>& Methods() {
  static Registry<MethodKind> registry;
  return registry;
}
Registry<BenchmarkKind>& Benchmarks() {
  static Registry<BenchmarkKind> registry;
  return registry;
}

}  // namespace

fs::path SuiteNode::Path(const std::string& key) const {
  const fs::path path(Get<std::string>(key, "a path"));
  if (path.empty()) return {};
  return path.is_absolute() ? path : (base_dir_ / path).lexically_normal();
}

bool RegisterMethodKind(MethodKind kind) { return Methods().Add(std::move(kind), "method"); }
bool RegisterBenchmarkKind(BenchmarkKind kind) {
  return Benchmarks().Add(std::move(kind), "benchmark");
}
const MethodKind* FindMethodKind(const std::string& name) { return Methods().Find(name); }
const BenchmarkKind* FindBenchmarkKind(const std::string& name) { return Benchmarks().Find(name); }
std::vector<std::string> MethodKindNames() { return Methods().Names(); }
std::vector<std::string> BenchmarkKindNames() { return Benchmarks().Names(); }

std::string DescribeInputs(unsigned flags) {
  std::vector<std::string> names;
  if (flags & kCandidateGrasps) names.push_back("annotated grasp candidates");
  if (flags & kOracleObject) names.push_back("a part-labelled object mesh (oracle)");
  if (flags & kObservation) names.push_back("an RGB-D observation of the object");
  return fmt::format("{}", fmt::join(names, " and "));
}

std::string WhyNotRunnable(const MethodNeeds& needs, const BenchmarkKind& kind) {
  if (std::find(kind.units.begin(), kind.units.end(), needs.units) == kind.units.end()) {
    return needs.units == UnitKind::kStoredGrasp
               ? fmt::format("it replays stored grasp records, which {} does not have", kind.name)
               : fmt::format("it plans for (object, task) pairs, which {} does not have",
                             kind.name);
  }
  if (const unsigned missing = needs.inputs & ~kind.inputs; missing != 0)
    return fmt::format("it needs {}, which {} does not have", DescribeInputs(missing), kind.name);
  return "";
}

std::unique_ptr<const Benchmark> MakeBenchmark(const BenchmarkSpec& spec) {
  const BenchmarkKind* kind = FindBenchmarkKind(spec.name);
  if (kind == nullptr) {
    throw InputError(fmt::format("no benchmark kind '{}' (known: {})", spec.name,
                                 fmt::join(BenchmarkKindNames(), ", ")));
  }
  if (kind->needs_root && spec.root.empty()) {
    throw InputError(fmt::format(
        "benchmark {}: no root{}", spec.name,
        kind->generate ? " (its tree is written by RunSuite, or WithGeneratedInputs)" : ""));
  }
  return kind->make(spec);
}

}  // namespace gd::harness

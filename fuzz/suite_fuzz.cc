// The suite YAML and command-line overrides (bytes after a NUL, NUL-separated)
// through the suite reader, then the resolved YAML a run writes. The real
// methods and benchmarks need every module, so stand-ins are registered under
// their names: the reader's own checks (keys, types, ranges, protocol,
// observation, render, hands, overrides) are what is fuzzed.
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "harness/registry.h"
#include "harness/suite.h"

namespace {

class StandInMethod : public gd::harness::Method {
 public:
  gd::harness::MethodNeeds Needs() const override { return {}; }
  gd::harness::MethodResult Plan(const gd::harness::MethodInput&,
                                 gd::harness::MethodServices&) const override {
    return {};
  }
};

const bool kRegistered = [] {
  for (const char* name : {"graspdreamer", "heuristic-palm-facing", "random-candidate", "dataset",
                           "dexgraspbench-file", "taskgrasp-predictions"}) {
    gd::harness::RegisterMethodKind(
        {name,
         "a stand-in",
         {"demos", "demo_strength", "pipeline", "object_geometry", "file"},
         [](const gd::harness::SuiteNode&) { return std::make_shared<StandInMethod>(); }});
  }
  for (const char* name : {"mini", "dexgraspnet", "dexgraspbench", "taskgrasp", "mini-taskgrasp"}) {
    gd::harness::BenchmarkKind kind;
    kind.name = name;
    kind.summary = "a stand-in";
    kind.units = {gd::harness::UnitKind::kTask, gd::harness::UnitKind::kStoredGrasp};
    kind.inputs = ~0u;
    kind.make = [](const gd::harness::BenchmarkSpec&) {
      return std::unique_ptr<const gd::harness::Benchmark>();
    };
    gd::harness::RegisterBenchmarkKind(std::move(kind));
  }
  return true;
}();

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(gd::fuzz::Bytes(data, size));
  const size_t nul = input.find('\0');
  const std::string yaml = input.substr(0, nul);
  std::vector<std::string> overrides;
  for (size_t at = nul; at != std::string::npos && at < input.size();) {
    const size_t next = input.find('\0', at + 1);
    overrides.push_back(input.substr(at + 1, next == std::string::npos ? next : next - at - 1));
    at = next;
  }
  gd::fuzz::Expecting([&] {
    const gd::harness::Suite suite =
        gd::harness::ParseSuite(yaml, "suite.yaml", gd::fuzz::Scratch(), overrides);
    gd::harness::ResolvedYaml(suite);
  });
  return 0;
}

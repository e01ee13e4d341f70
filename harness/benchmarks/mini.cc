// The `mini` benchmark: the embedded mini suite's seven everyday objects
// with named functional parts (benchmarks/mini/), generated in memory, one
// trial per (object, task), scored by the success protocol's simulation.

#include <fmt/format.h>

#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "harness/benchmarks/simulated_grasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

class MiniBenchmark : public Benchmark {
 public:
  explicit MiniBenchmark(const BenchmarkSpec& spec)
      : Benchmark(spec), objects_(benchmarks::BuildMiniObjects()) {}

  std::vector<TrialUnit> Units(UnitKind kind) const override {
    std::vector<TrialUnit> units;
    if (kind != UnitKind::kTask) return units;
    for (const benchmarks::MiniObject& o : objects_) {
      if (!spec().objects.empty() &&
          std::find(spec().objects.begin(), spec().objects.end(), o.code) == spec().objects.end())
        continue;
      for (const benchmarks::MiniTask& t : o.tasks) units.push_back({o.code, -1, t.task, 1});
    }
    return units;
  }

  BenchmarkObject LoadObject(const std::string& code) const override {
    for (const benchmarks::MiniObject& o : objects_) {
      if (o.code != code) continue;
      BenchmarkObject object;
      object.code = code;
      object.category = o.category;
      object.pieces = o.pieces;
      object.piece_labels = o.piece_labels;
      object.tasks = o.tasks;
      object.mass_kg = o.mass_kg;
      object.demo_model = DemoModel{o, Eigen::Vector3d::Zero(), {}, {}};
      object.support_z = LowestPoint(o.pieces);  // z up, as it rests on a table
      return object;
    }
    throw InputError(fmt::format("mini suite: no object '{}'", code));
  }

  void Score(const ScoreRequest& request, TrialEnv& env, results::TrialRecord& record,
             nlohmann::ordered_json& details) const override {
    ScoreBySimulation(request, env, record, details);
  }

 private:
  std::vector<benchmarks::MiniObject> objects_;
};

const bool kRegistered = RegisterBenchmarkKind(
    {"mini",
     "the embedded mini suite: seven everyday objects with named parts, one trial per (object, "
     "task), scored in simulation",
     {UnitKind::kTask},
     kOracleObject | kObservation,
     /*needs_root=*/false,
     nullptr,
     nullptr,
     [](const BenchmarkSpec& spec) { return std::make_unique<const MiniBenchmark>(spec); }});

}  // namespace
}  // namespace gd::harness

// The `dexgraspnet` benchmark: a DexGraspNet tree at `root`
// (meshdata/<code>/coacd/decomposed.obj, dataset/<code>.npy), one trial per
// grasp record (an evenly spaced `grasps_per_object` subset when set), and
// one per (object, task) for objects with a tasks.json, at its scale;
// scored by the success protocol's simulation.

#include <fmt/format.h>

#include "assets/error.h"
#include "harness/benchmarks/simulated_grasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

class DexGraspNetBenchmark : public Benchmark {
 public:
  explicit DexGraspNetBenchmark(const BenchmarkSpec& spec)
      : Benchmark(spec), dataset_(spec.root, spec.annotations) {}

  std::vector<TrialUnit> Units(UnitKind kind) const override {
    std::vector<TrialUnit> units;
    const std::vector<std::string> codes =
        spec().objects.empty() ? dataset_.ObjectCodes() : spec().objects;
    if (kind == UnitKind::kTask) {
      for (const std::string& code : codes) {
        // Only objects with tasks have task trials; a tasks.json that cannot
        // be read yields one trial that carries the error.
        try {
          const assets::DexGraspNetObject object = dataset_.LoadObject(code);
          if (!object.tasks) continue;
          for (const assets::ObjectTask& task : object.tasks->tasks)
            units.push_back({code, -1, task.task, object.tasks->scale});
        } catch (const InputError&) {
          units.push_back({code, -1, "(unreadable)", 1});
        }
      }
      return units;
    }
    if (kind != UnitKind::kStoredGrasp) return units;
    for (const std::string& code : codes) {
      if (!dataset_.HasGrasps(code)) continue;
      // A file that cannot be read still yields its trials, each with the error.
      std::vector<assets::GraspRecord> records;
      try {
        records = dataset_.LoadGrasps(code);
      } catch (const InputError&) {
        units.push_back({code, 0, "", 1});
        continue;
      }
      const int count = static_cast<int>(records.size());
      const int wanted =
          spec().grasps_per_object > 0 ? std::min(spec().grasps_per_object, count) : count;
      for (int k = 0; k < wanted; ++k) {
        const int index = static_cast<int>(int64_t(k) * count / wanted);
        units.push_back({code, index, "", records[index].scale});
      }
    }
    return units;
  }

  BenchmarkObject LoadObject(const std::string& code) const override {
    const assets::DexGraspNetObject loaded = dataset_.LoadObject(code);
    BenchmarkObject object;
    object.code = code;
    object.category = CategoryOfCode(code);
    object.pieces = loaded.pieces;
    object.piece_labels = loaded.piece_labels;
    object.input_hash = FileHash(loaded.mesh_path);
    if (loaded.tasks) {
      object.category = loaded.tasks->category;
      object.tasks = loaded.tasks->tasks;
    }
    if (dataset_.HasGrasps(code)) {
      object.grasps = dataset_.LoadGrasps(code);
      object.input_hash += "+" + FileHash(dataset_.GraspFile(code));
    }
    if (!object.piece_labels.empty()) object.demo_model = RealObjectModel(object);
    return object;
  }

  void Score(const ScoreRequest& request, TrialEnv& env, results::TrialRecord& record,
             nlohmann::ordered_json& details) const override {
    ScoreBySimulation(request, env, record, details);
  }

 private:
  assets::DexGraspNetDataset dataset_;
};

const bool kRegistered = RegisterBenchmarkKind(
    {"dexgraspnet",
     "a DexGraspNet tree: one trial per stored grasp record, scored in simulation",
     {UnitKind::kStoredGrasp, UnitKind::kTask},
     kOracleObject | kObservation,
     /*needs_root=*/true,
     nullptr,
     nullptr,
     [](const BenchmarkSpec& spec) { return std::make_unique<const DexGraspNetBenchmark>(spec); }});

}  // namespace
}  // namespace gd::harness

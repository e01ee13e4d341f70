// The `objects` benchmark: a folder of real objects at `root` in any form
// assets/object_set.h reads (meshes split into bodies, convex pieces, object
// MJCF/URDF, DexGraspNet object folders), annotated from `annotations`; one
// trial per (object, task) of each object's tasks.json, the object resting
// on a table in its file's pose, scored by the success protocol's simulation
// with the object's own mass and inertia where it has them.

#include <fmt/format.h>

#include "assets/error.h"
#include "assets/object_set.h"
#include "harness/benchmarks/simulated_grasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

class ObjectsBenchmark : public Benchmark {
 public:
  explicit ObjectsBenchmark(const BenchmarkSpec& spec)
      : Benchmark(spec), set_(spec.root, spec.annotations) {}

  std::vector<TrialUnit> Units(UnitKind kind) const override {
    std::vector<TrialUnit> units;
    if (kind != UnitKind::kTask) return units;
    const std::vector<std::string> codes =
        spec().objects.empty() ? set_.ObjectCodes() : spec().objects;
    for (const std::string& code : codes) {
      // An object that cannot be read yields one trial that carries the error.
      try {
        const assets::RealObject object = set_.LoadObject(code);
        if (!object.tasks) continue;
        for (const assets::ObjectTask& task : object.tasks->tasks)
          units.push_back({code, -1, task.task, 1});
      } catch (const InputError&) {
        units.push_back({code, -1, "(unreadable)", 1});
      }
    }
    return units;
  }

  BenchmarkObject LoadObject(const std::string& code) const override {
    const assets::RealObject loaded = set_.LoadObject(code);
    BenchmarkObject object;
    object.code = code;
    object.category = loaded.tasks && !loaded.tasks->category.empty()
                          ? loaded.tasks->category
                          : CategoryOfCode(std::filesystem::path(code).filename().string());
    object.pieces = loaded.pieces;
    object.piece_labels = loaded.piece_labels;
    if (loaded.tasks) object.tasks = loaded.tasks->tasks;
    object.inertia = loaded.mass;
    object.support_z = LowestPoint(object.pieces);  // z up, as it rests on a table
    for (const std::filesystem::path& file : loaded.files)
      object.input_hash += (object.input_hash.empty() ? "" : "+") + FileHash(file);
    object.warnings = loaded.warnings;
    if (!object.piece_labels.empty()) object.demo_model = RealObjectModel(object);
    return object;
  }

  void Score(const ScoreRequest& request, TrialEnv& env, results::TrialRecord& record,
             nlohmann::ordered_json& details) const override {
    ScoreBySimulation(request, env, record, details);
    if (!request.object->warnings.empty()) details["object_warnings"] = request.object->warnings;
  }

 private:
  assets::ObjectSet set_;
};

const bool kRegistered = RegisterBenchmarkKind(
    {"objects",
     "a folder of real objects (meshes split into bodies, convex pieces, object MJCF/URDF), one "
     "trial per (object, task), on a table, scored in simulation",
     {UnitKind::kTask},
     kOracleObject | kObservation,
     /*needs_root=*/true,
     nullptr,
     nullptr,
     [](const BenchmarkSpec& spec) { return std::make_unique<const ObjectsBenchmark>(spec); }});

}  // namespace
}  // namespace gd::harness

#pragma once

// The benchmark interface: where trials come from and how a plan is scored.
// Each kind is one file under harness/benchmarks/, registered by name
// (harness/registry.h); the runner knows none of them. Frames as in
// harness/method.h: the object rests at the identity of the world W.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "assets/dexgraspnet.h"
#include "assets/object_task.h"
#include "assets/scene.h"
#include "assets/taskgrasp.h"
#include "harness/method.h"
#include "harness/run_cache.h"
#include "harness/suite.h"
#include "metrics/object_distance.h"
#include "results/trial_record.h"

namespace gd::harness {

// One unit of a benchmark: a trial for each hand, method and seed.
struct TrialUnit {
  std::string object;
  int grasp_index = -1;  // stored-grasp units: the record
  std::string task;      // task units: the task
  double scale = 1;      // the object's scale in this unit (DexGraspNet's records carry one)
};

// An object as a benchmark knows it, at unit scale, in the world frame W:
// everything the benchmark has (ground truth included). The runner passes a
// method only what MethodInput allows.
struct BenchmarkObject {
  std::string code;
  std::string category;                      // "mug"
  std::vector<assets::TriangleMesh> pieces;  // convex pieces as MuJoCo simulates them; may be empty
  std::vector<std::string> piece_labels;     // a part per piece, or empty
  std::vector<assets::ObjectTask> tasks;
  double mass_kg = 0;  // > 0: the asset's own mass, used instead of the protocol's density
  std::optional<assets::MassProperties> inertia;     // the asset's own mass, centre and inertia
  std::vector<assets::GraspRecord> grasps;           // the dataset's own grasps
  std::optional<assets::TaskGraspCloud> cloud;       // a scan, when the benchmark has one
  std::map<int, Eigen::Isometry3d> candidates_X_WT;  // annotated candidates by id
  std::optional<DemoModel> demo_model;               // for the synthetic demonstrator
  // The table the object rests on: the plane z = support_z of W (at unit
  // scale), in the simulation and visible to methods; nullopt where the
  // object floats (DexGraspNet's validator has no table).
  std::optional<double> support_z;
  // A manipulation scene's static pieces (a vase, a pot), in W at unit
  // scale, and the object's slide where it is not free (a tissue in its box).
  std::vector<assets::TriangleMesh> fixtures;
  std::optional<assets::SceneOptions::ObjectSlide> slide;
  std::string input_hash;  // of the files read (config.resolved.yaml)
  // What the simulation is not faithful to (a hull filling a concavity), in
  // words; printed once per run and kept in each trial's details.
  std::vector<std::string> warnings;

  const assets::ObjectTask* FindTask(const std::string& name) const;
};

// The height of the lowest point of `pieces` (m): where they rest on a table.
double LowestPoint(const std::vector<assets::TriangleMesh>& pieces);

// A compiled scene (the hand and the object, or the hand alone) and the
// object's exact distance queries.
struct SceneEntry {
  std::shared_ptr<const assets::CompiledScene> scene;
  std::shared_ptr<const metrics::ObjectDistance> distance;  // null for the hand alone
};

// Who watches a trial's simulation step by step (`gdbench export` records
// observations and actions): called after every mj_step of the protocol.
struct TrialObserver {
  std::function<void(const assets::CompiledScene& scene, const mjData& d)> on_step;
};

// Scratch mjData per compiled scene, owned by one worker thread.
using DataPool = std::map<const assets::CompiledScene*, assets::DataPtr>;

// What the runner lends a benchmark to score one trial: the trial's hand and
// protocol, compiled scenes (cached across trials and threads), this
// thread's scratch data, and where the trial's renders go.
class TrialEnv {
 public:
  TrialEnv(const Suite& suite, const TrialSpec& trial, RunCache& cache, DataPool& pool,
           std::filesystem::path render_out, const TrialObserver* observer = nullptr)
      : suite_(suite),
        trial_(trial),
        cache_(cache),
        pool_(pool),
        render_out_(std::move(render_out)),
        observer_(observer) {}

  const TrialSpec& trial() const { return trial_; }
  const metrics::SuccessProtocol& protocol() const;
  const assets::HandModel& hand();
  // The trial's hand with `object` scaled by `scale`, under the trial's protocol.
  SceneEntry Scene(const BenchmarkObject& object, double scale);
  SceneEntry HandOnlyScene();
  // This thread's scratch data for a scene (made on first use).
  mjData* Data(const SceneEntry& scene);
  const RenderSpec& render() const { return suite_.render; }
  // Where the run's renders go ("" in RunOneTrial: no renders).
  const std::filesystem::path& render_out() const { return render_out_; }
  bool rendering() const { return suite_.render.enabled && !render_out_.empty(); }
  const TrialObserver* observer() const { return observer_; }

 private:
  const Suite& suite_;
  const TrialSpec& trial_;
  RunCache& cache_;
  DataPool& pool_;
  std::filesystem::path render_out_;
  const TrialObserver* observer_;
};

// A 64-bit content hash of a file (StableHash of its bytes), for input provenance.
std::string FileHash(const std::filesystem::path& path);

// The suite's hand `index` with its gain overrides, loaded once per run.
const assets::HandModel& LoadSuiteHand(const Suite& suite, int index, RunCache& cache);

struct ScoreRequest {
  const TrialSpec* trial = nullptr;
  const BenchmarkObject* object = nullptr;
  const GraspPlan* plan = nullptr;
};

// A benchmark of a suite (its BenchmarkSpec resolved, its root in place).
// Every member is called from several threads at once: they must not
// change the object.
class Benchmark {
 public:
  explicit Benchmark(BenchmarkSpec spec) : spec_(std::move(spec)) {}
  virtual ~Benchmark() = default;
  const BenchmarkSpec& spec() const { return spec_; }

  // Its units of one kind, deterministic (ids do not depend on the order);
  // empty when it has none of that kind. Reads listings, not whole objects.
  // Throws gd::InputError for a tree it cannot read.
  virtual std::vector<TrialUnit> Units(UnitKind kind) const = 0;
  // Throws gd::InputError (the trial's status says so) for an unreadable object.
  virtual BenchmarkObject LoadObject(const std::string& code) const = 0;
  // Stored-grasp unit `index` of `object` for `hand`. Default: the object's
  // DexGraspNet-style records (root pose in O, joints by name). Throws
  // gd::InputError for a record it cannot read.
  virtual StoredGrasp StoredGraspFor(const BenchmarkObject& object, int index,
                                     const assets::HandModel& hand) const;
  // Scores a plan: sets the record's status, outcome, reason, metrics (and
  // timings, grasp_index where it applies) and adds to `details`. Never
  // throws for what a grasp can do; throws for inconsistent inputs.
  virtual void Score(const ScoreRequest& request, TrialEnv& env, results::TrialRecord& record,
                     nlohmann::ordered_json& details) const = 0;

 private:
  BenchmarkSpec spec_;
};

}  // namespace gd::harness

// Where an mj_step of the bounded `dexgraspnet` protocol spends its time, from
// MuJoCo's own timers, read at every step the protocol takes (its on_step
// hook) over the sample's released grasps: DexGraspNet's mesh ShadowHand and
// the built-in Shadow (capsules) on the 27-piece sample mug at scale 0.08.
// Counters: the shares of the step in collision detection, making and
// projecting constraints, the constraint solver (noslip included), the
// kinematics, inertia, velocity, actuation and acceleration stages, and the
// rest (the integrator and mj_step itself); contacts, constraint rows and
// solver iterations per step.

#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <vector>

#include "assets/dexgraspnet.h"
#include "metrics/success_protocol.h"

namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(GD_SHARED_DIR) / "data";

mjtNum MicrosecondsNow() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::micro>(Clock::now().time_since_epoch()).count();
}

constexpr std::array<int, 10> kTimers = {
    mjTIMER_STEP,       mjTIMER_POS_COLLISION,  mjTIMER_POS_MAKE,    mjTIMER_POS_PROJECT,
    mjTIMER_CONSTRAINT, mjTIMER_POS_KINEMATICS, mjTIMER_POS_INERTIA, mjTIMER_VELOCITY,
    mjTIMER_ACTUATION,  mjTIMER_ACCELERATION};

// Per-step timer increments. The protocol restores its squeezed state before
// each pull (mj_copyData, timers included), so an increment is taken against
// the cumulative timers recorded at the step count the data holds before
// this step, not against the previous call.
struct StepTimers {
  std::vector<std::array<double, kTimers.size()>> cumulative_at;  // by mjTIMER_STEP count
  std::array<double, kTimers.size()> total{};
  double contacts = 0, rows = 0, iterations = 0;
  int64_t steps = 0;

  void OnStep(const mjData& d) {
    const int n = d.timer[mjTIMER_STEP].number;
    std::array<double, kTimers.size()> now;
    for (size_t i = 0; i < kTimers.size(); ++i) now[i] = d.timer[kTimers[i]].duration;
    if (static_cast<int>(cumulative_at.size()) <= n) cumulative_at.resize(n + 1);
    // The first step of a grasp follows set-up forwards that fill the
    // position timers: it is left out.
    if (n >= 2) {
      for (size_t i = 0; i < kTimers.size(); ++i) total[i] += now[i] - cumulative_at[n - 1][i];
      contacts += d.ncon;
      rows += d.nefc;
      iterations += d.solver_iter;
      ++steps;
    }
    cumulative_at[n] = now;
  }
};

void Profile(benchmark::State& state, const std::string& hand_source) {
  if (!fs::is_directory(kData)) return state.SkipWithError("needs ../shared/data");
  mjcb_time = MicrosecondsNow;
  gd::assets::HandLoadOptions options;
  if (hand_source.find(".xml") != std::string::npos)
    options.asset_root = kData / "hands/dexgraspnet_shadow/meshes";
  const gd::assets::HandModel hand = gd::assets::LoadHand(hand_source, options);
  const gd::assets::DexGraspNetDataset dataset(kData / "dexgraspnet_sample");
  const auto mug = dataset.LoadObject("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03");
  std::vector<gd::assets::GraspRecord> grasps;
  for (const auto& g : dataset.LoadGrasps(mug.code))
    if (std::abs(g.scale - 0.08) < 1e-6) grasps.push_back(g);
  const gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  gd::assets::SceneObject object;
  object.pieces = mug.ScaledPieces(0.08);
  gd::metrics::ApplyToObject(protocol, object);
  const auto scene =
      gd::assets::CompileScene(hand, object, gd::metrics::SceneOptionsFor(protocol, hand.control));
  const gd::metrics::ObjectDistance distance(object.pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  StepTimers timers;
  size_t next = 0;
  for (auto _ : state) {
    const gd::assets::GraspRecord& g = grasps[next++ % grasps.size()];
    gd::metrics::GraspToTest grasp;
    grasp.grasp = {g.X_OR, hand.JointsFromNamed(g.joints, "dexgraspnet")};
    timers.cumulative_at.clear();
    grasp.on_step = [&](const mjData& data) { timers.OnStep(data); };
    benchmark::DoNotOptimize(
        gd::metrics::EvaluateSuccess(protocol, *scene, hand, grasp, distance, d.get()));
  }
  mjcb_time = nullptr;
  const double step = timers.total[0];
  const char* names[kTimers.size()] = {"step",      "collision",   "make",    "project",
                                       "solver",    "kinematics",  "inertia", "velocity",
                                       "actuation", "acceleration"};
  for (size_t i = 1; i < kTimers.size(); ++i)
    state.counters[std::string("share_") + names[i]] = timers.total[i] / step;
  double named = 0;
  for (size_t i = 1; i < kTimers.size(); ++i) named += timers.total[i];
  state.counters["share_rest"] = 1 - named / step;
  state.counters["us_per_step"] = step / timers.steps;
  state.counters["contacts_per_step"] = timers.contacts / timers.steps;
  state.counters["rows_per_step"] = timers.rows / timers.steps;
  state.counters["solver_iterations_per_step"] = timers.iterations / timers.steps;
  state.counters["geoms"] = scene->model->ngeom;
}

void BM_StepProfileDexGraspNetShadow(benchmark::State& state) {
  Profile(state, (kData / "hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml").string());
}
BENCHMARK(BM_StepProfileDexGraspNetShadow)->Unit(benchmark::kMillisecond)->Iterations(20);

void BM_StepProfileBuiltinShadow(benchmark::State& state) { Profile(state, "shadow"); }
BENCHMARK(BM_StepProfileBuiltinShadow)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace

BENCHMARK_MAIN();

// The success protocol's cost per grasp against the bare mj_step time of the
// same steps on the same model (over_mj_step; target <= 1.15), for the
// DexGraspNet ShadowHand on the sample mug at scale 0.08, full-length and
// stopping each direction once decided.

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "assets/dexgraspnet.h"
#include "metrics/success_protocol.h"

namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(GD_SHARED_DIR) / "data";

struct Fixture {
  gd::assets::HandModel hand;
  std::vector<gd::assets::GraspRecord> grasps;
  gd::assets::DexGraspNetObject object;
};

const Fixture& Load() {
  static const Fixture fixture = [] {
    Fixture f;
    gd::assets::HandLoadOptions options;
    options.asset_root = kData / "hands/dexgraspnet_shadow/meshes";
    f.hand = gd::assets::LoadHand(
        (kData / "hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml").string(), options);
    const gd::assets::DexGraspNetDataset dataset(kData / "dexgraspnet_sample");
    f.object = dataset.LoadObject("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03");
    for (const auto& g : dataset.LoadGrasps(f.object.code))
      if (std::abs(g.scale - 0.08) < 1e-6) f.grasps.push_back(g);
    return f;
  }();
  return fixture;
}

void RunProtocol(benchmark::State& state, bool early) {
  if (!fs::is_directory(kData)) return state.SkipWithError("needs ../shared/data");
  const Fixture& f = Load();
  gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  protocol.stop_when_decided = early;  // the preset's default is to stop
  gd::assets::SceneObject object;
  object.pieces = f.object.ScaledPieces(0.08);
  gd::metrics::ApplyToObject(protocol, object);
  const auto scene = gd::assets::CompileScene(
      f.hand, object, gd::metrics::SceneOptionsFor(protocol, f.hand.control));
  const gd::metrics::ObjectDistance distance(object.pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  int64_t steps = 0, grasps = 0, held = 0;
  double sim_seconds = 0, step_seconds = 0, total_seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const gd::assets::GraspRecord& g = f.grasps[grasps % f.grasps.size()];
    gd::metrics::GraspToTest grasp;
    grasp.grasp = {g.X_OR, f.hand.JointsFromNamed(g.joints, "dexgraspnet")};
    const auto result =
        gd::metrics::EvaluateSuccess(protocol, *scene, f.hand, grasp, distance, d.get());
    steps += result.steps;
    sim_seconds += result.sim_seconds;
    step_seconds += result.step_seconds;
    total_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    held += result.verdict == gd::metrics::GraspVerdict::kHeld;
    ++grasps;
  }
  state.counters["steps_per_grasp"] = double(steps) / grasps;
  state.counters["held_fraction"] = double(held) / grasps;
  state.counters["grasps_per_s"] = benchmark::Counter(double(grasps), benchmark::Counter::kIsRate);
  state.counters["us_per_step"] = 1e6 * step_seconds / steps;
  // The harness's time per grasp over the bare mj_step time of the same steps.
  state.counters["over_mj_step"] = total_seconds / step_seconds;
  state.counters["sim_over_mj_step"] = sim_seconds / step_seconds;
}

void BM_DexGraspNetProtocol(benchmark::State& state) { RunProtocol(state, false); }
BENCHMARK(BM_DexGraspNetProtocol)->Unit(benchmark::kMillisecond)->Iterations(30);

void BM_DexGraspNetProtocolStopWhenDecided(benchmark::State& state) { RunProtocol(state, true); }
BENCHMARK(BM_DexGraspNetProtocolStopWhenDecided)->Unit(benchmark::kMillisecond)->Iterations(30);

}  // namespace

BENCHMARK_MAIN();

// The success protocol's cost per grasp against bare mj_step on the same
// model for the same number of steps (target ratio <= 1.15), for the
// DexGraspNet ShadowHand on the sample mug; and the early-stopping variant.

#include <benchmark/benchmark.h>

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
  protocol.stop_when_decided = early;
  gd::assets::SceneObject object;
  object.pieces = f.object.ScaledPieces(0.08);
  gd::metrics::ApplyToObject(protocol, object);
  const auto scene = gd::assets::CompileScene(
      f.hand, object, gd::metrics::SceneOptionsFor(protocol, f.hand.control));
  const gd::metrics::ObjectDistance distance(object.pieces);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  int64_t steps = 0, grasps = 0, held = 0;
  double sim_seconds = 0;
  for (auto _ : state) {
    const gd::assets::GraspRecord& g = f.grasps[grasps % f.grasps.size()];
    gd::metrics::GraspToTest grasp;
    grasp.grasp = {g.X_OR, f.hand.JointsFromNamed(g.joints, "dexgraspnet")};
    const auto result =
        gd::metrics::EvaluateSuccess(protocol, *scene, f.hand, grasp, distance, d.get());
    steps += result.steps;
    sim_seconds += result.sim_seconds;
    held += result.verdict == gd::metrics::GraspVerdict::kHeld;
    ++grasps;
  }
  state.counters["steps_per_grasp"] = double(steps) / grasps;
  state.counters["held_fraction"] = double(held) / grasps;
  state.counters["grasps_per_s"] = benchmark::Counter(double(grasps), benchmark::Counter::kIsRate);
  state.counters["us_per_step_in_protocol"] = 1e6 * sim_seconds / steps;
}

void BM_DexGraspNetProtocol(benchmark::State& state) { RunProtocol(state, false); }
BENCHMARK(BM_DexGraspNetProtocol)->Unit(benchmark::kMillisecond)->Iterations(30);

void BM_DexGraspNetProtocolStopWhenDecided(benchmark::State& state) { RunProtocol(state, true); }
BENCHMARK(BM_DexGraspNetProtocolStopWhenDecided)->Unit(benchmark::kMillisecond)->Iterations(30);

// The baseline: bare mj_step on the same model from the first grasp's state.
void BM_BareStep(benchmark::State& state) {
  if (!fs::is_directory(kData)) return state.SkipWithError("needs ../shared/data");
  const Fixture& f = Load();
  const gd::metrics::SuccessProtocol protocol = gd::metrics::SuccessProtocolPreset("dexgraspnet");
  gd::assets::SceneObject object;
  object.pieces = f.object.ScaledPieces(0.08);
  gd::metrics::ApplyToObject(protocol, object);
  const auto scene = gd::assets::CompileScene(
      f.hand, object, gd::metrics::SceneOptionsFor(protocol, f.hand.control));
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  const gd::assets::GraspRecord& g = f.grasps[0];
  gd::assets::SetHandState(*scene, {g.X_OR, f.hand.JointsFromNamed(g.joints, "dexgraspnet")},
                           d.get());
  for (auto _ : state) mj_step(scene->model.get(), d.get());
  state.counters["us_per_step"] = benchmark::Counter(
      double(state.iterations()) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BareStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

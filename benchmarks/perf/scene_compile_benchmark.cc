// Compiling a hand + object scene: what a new (hand, object, scale) costs the
// harness before its model is cached, and what a fresh mjData costs.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "assets/dexgraspnet.h"
#include "assets/scene.h"

namespace {

namespace fs = std::filesystem;

const fs::path kSample = fs::path(GD_SHARED_DIR) / "data/dexgraspnet_sample";
const char* kMug = "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03";

gd::assets::SceneObject Mug(double scale) {
  const gd::assets::DexGraspNetDataset dataset(kSample);
  gd::assets::SceneObject object;
  object.name = kMug;
  object.pieces = dataset.LoadObject(kMug).ScaledPieces(scale);
  return object;
}

void BM_CompileBuiltinShadowWithMug(benchmark::State& state) {
  if (!fs::is_directory(kSample)) return state.SkipWithError("needs ../shared/data");
  const gd::assets::HandModel hand = gd::assets::LoadHand("shadow");
  const gd::assets::SceneObject object = Mug(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(gd::assets::CompileScene(hand, object, {}));
  state.SetLabel("27 convex pieces");
}
BENCHMARK(BM_CompileBuiltinShadowWithMug)->Unit(benchmark::kMillisecond);

void BM_CompileDexGraspNetShadowWithMug(benchmark::State& state) {
  if (!fs::is_directory(kSample)) return state.SkipWithError("needs ../shared/data");
  const fs::path dir = kSample.parent_path() / "hands/dexgraspnet_shadow";
  gd::assets::HandLoadOptions options;
  options.asset_root = dir / "meshes";
  const gd::assets::HandModel hand =
      gd::assets::LoadHand((dir / "shadow_hand_wrist_free.xml").string(), options);
  const gd::assets::SceneObject object = Mug(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(gd::assets::CompileScene(hand, object, {}));
  state.SetLabel("hand with 12 visual meshes");
}
BENCHMARK(BM_CompileDexGraspNetShadowWithMug)->Unit(benchmark::kMillisecond);

void BM_LoadDexGraspNetAllegroUrdf(benchmark::State& state) {
  const fs::path urdf =
      kSample.parent_path() / "hands/dexgraspnet_allegro/allegro_hand_description_right.urdf";
  if (!fs::is_regular_file(urdf)) return state.SkipWithError("needs ../shared/data");
  for (auto _ : state) benchmark::DoNotOptimize(gd::assets::LoadHand(urdf.string()));
}
BENCHMARK(BM_LoadDexGraspNetAllegroUrdf)->Unit(benchmark::kMillisecond);

void BM_MakeData(benchmark::State& state) {
  if (!fs::is_directory(kSample)) return state.SkipWithError("needs ../shared/data");
  const auto scene = gd::assets::CompileScene(gd::assets::LoadHand("shadow"), Mug(0.1), {});
  for (auto _ : state) {
    gd::assets::DataPtr d(mj_makeData(scene->model.get()));
    benchmark::DoNotOptimize(d.get());
  }
}
BENCHMARK(BM_MakeData)->Unit(benchmark::kMillisecond);

void BM_ResetData(benchmark::State& state) {
  if (!fs::is_directory(kSample)) return state.SkipWithError("needs ../shared/data");
  const auto scene = gd::assets::CompileScene(gd::assets::LoadHand("shadow"), Mug(0.1), {});
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  for (auto _ : state) mj_resetData(scene->model.get(), d.get());
}
BENCHMARK(BM_ResetData)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// What reading a mesh in a forked child (the default, so that a reader that
// spins can be stopped) costs over reading it in this process, on the sample
// mug's CoACD pieces and on a ShadowHand link's mesh. The ratio child/here is
// the figure; the fork's cost grows with this process's memory.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "assets/mesh.h"

namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(GD_SHARED_DIR) / "data";
const fs::path kMug = kData /
                      "dexgraspnet_sample/meshdata/core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03/coacd/"
                      "decomposed.obj";

void Read(benchmark::State& state, const fs::path& path, double time_limit_s) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(gd::assets::ReadMeshGroups(path, {.time_limit_s = time_limit_s}));
  }
}

void BM_MugPiecesHere(benchmark::State& state) { Read(state, kMug, 0); }
void BM_MugPiecesInChild(benchmark::State& state) { Read(state, kMug, 60); }
const fs::path kLink = kData / "hands/dexgraspnet_shadow/meshes/F1.obj";
void BM_HandLinkHere(benchmark::State& state) { Read(state, kLink, 0); }
void BM_HandLinkInChild(benchmark::State& state) { Read(state, kLink, 60); }
BENCHMARK(BM_MugPiecesHere)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MugPiecesInChild)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandLinkHere)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandLinkInChild)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

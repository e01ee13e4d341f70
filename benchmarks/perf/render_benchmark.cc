// Rendering speed at 640×480: MuJoCo through EGL (on this machine's GPU, or
// Mesa llvmpipe through the surfaceless platform) and Embree ray-cast depth,
// on the built-in Shadow hand (primitives) above the mini suite's mug (its
// convex pieces: the triangles Embree sees; Embree does not see the hand).

#include <benchmark/benchmark.h>

#include "assets/hand_model.h"
#include "assets/scene.h"
#include "benchmarks/mini/mini_suite.h"
#include "render/mujoco_renderer.h"
#include "render/raycast.h"

namespace {

using gd::render::RigCamera;

struct Fixture {
  std::shared_ptr<const gd::assets::CompiledScene> scene;
  gd::assets::DataPtr data;
  RigCamera camera;
  std::vector<int> labels;

  Fixture() {
    const gd::assets::HandModel hand = gd::assets::LoadHand("shadow");
    gd::assets::SceneObject object;
    for (const gd::benchmarks::MiniObject& o : gd::benchmarks::BuildMiniObjects())
      if (o.code == "mini-mug") object.pieces = o.pieces;
    scene = gd::assets::CompileScene(hand, object, {});
    data.reset(mj_makeData(scene->model.get()));
    gd::assets::HandState state;
    state.q.assign(hand.joints.size(), 0.0);
    state.X_WR.translation() = Eigen::Vector3d(0, 0, 0.12);
    gd::assets::SetHandState(*scene, state, data.get());
    labels = gd::render::GeomLabels(*scene);
    camera = gd::render::OrbitRig(Eigen::Vector3d::Zero(), 0.08, {"iso"},
                                  gd::render::CenteredIntrinsics(640, 480, 45), 2.5)[0];
  }

  // The visible mesh geoms (groups 0–2: the mug's pieces) as world-frame
  // triangles for Embree.
  std::vector<gd::render::RaycastSurface> Surfaces() const {
    const mjModel* m = scene->model.get();
    std::vector<gd::render::RaycastSurface> out;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] != mjGEOM_MESH || m->geom_group[g] > 2) continue;
      const int id = m->geom_dataid[g];
      gd::render::RaycastSurface s;
      s.label = labels[g];
      s.mesh_W.vertices.resize(3, m->mesh_vertnum[id]);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data->geom_xmat +
                                                                             9 * g);
      const Eigen::Map<const Eigen::Vector3d> p(data->geom_xpos + 3 * g);
      for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
        const float* x = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
        s.mesh_W.vertices.col(v) = p + R * Eigen::Vector3d(x[0], x[1], x[2]);
      }
      s.mesh_W.faces.resize(3, m->mesh_facenum[id]);
      for (int f = 0; f < m->mesh_facenum[id]; ++f)
        for (int k = 0; k < 3; ++k)
          s.mesh_W.faces(k, f) = m->mesh_face[3 * (m->mesh_faceadr[id] + f) + k];
      out.push_back(std::move(s));
    }
    return out;
  }
};

Fixture& Shared() {
  static Fixture fixture;
  return fixture;
}

// Arguments: MSAA samples, segmentation pass (0/1), shadows (0/1). (The
// scenes have no lights of their own and the headlight casts no shadow, so
// shadows cost nothing here and are not measured.)
void BM_EglMujocoRender640x480(benchmark::State& state) {
  Fixture& f = Shared();
  gd::render::MujocoRenderOptions options;
  options.samples = static_cast<int>(state.range(0));
  options.segmentation = state.range(1) != 0;
  options.shadows = state.range(2) != 0;
  gd::render::MujocoRenderer renderer(f.scene->model.get(), options);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(f.data.get(), f.camera, &f.labels));
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(renderer.description());
}
BENCHMARK(BM_EglMujocoRender640x480)
    ->ArgNames({"samples", "segment", "shadows"})
    ->Args({4, 0, 0})
    ->Args({4, 1, 0})
    ->Args({0, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_EmbreeDepth640x480(benchmark::State& state) {
  Fixture& f = Shared();
  const std::vector<gd::render::RaycastSurface> surfaces = f.Surfaces();
  int triangles = 0;
  for (const auto& s : surfaces) triangles += s.mesh_W.num_faces();
  const gd::render::RaycastScene scene(surfaces);
  for (auto _ : state) benchmark::DoNotOptimize(scene.Render(f.camera.intrinsics, f.camera.X_WC));
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(triangles) + " triangles");
}
BENCHMARK(BM_EmbreeDepth640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// What a trial's renderer costs before its first frame: the mjr context
// uploads every mesh.
void BM_MakeMujocoRenderer(benchmark::State& state) {
  Fixture& f = Shared();
  for (auto _ : state) {
    gd::render::MujocoRenderer renderer(f.scene->model.get(), {});
    benchmark::DoNotOptimize(&renderer);
  }
}
BENCHMARK(BM_MakeMujocoRenderer)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

#include "harness/benchmark.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <limits>

#include "assets/error.h"
#include "assets/io.h"
#include "metrics/success_protocol.h"

namespace gd::harness {

void Method::EmitConfig(YAML::Emitter&) const {}

const assets::ObjectTask* BenchmarkObject::FindTask(const std::string& name) const {
  for (const assets::ObjectTask& t : tasks)
    if (t.task == name) return &t;
  return nullptr;
}

double LowestPoint(const std::vector<assets::TriangleMesh>& pieces) {
  double z = std::numeric_limits<double>::infinity();
  for (const assets::TriangleMesh& piece : pieces)
    if (piece.vertices.cols() > 0) z = std::min(z, piece.vertices.row(2).minCoeff());
  return z;
}

StoredGrasp Benchmark::StoredGraspFor(const BenchmarkObject& object, int index,
                                      const assets::HandModel& hand) const {
  const assets::GraspRecord& record = object.grasps.at(index);
  StoredGrasp stored;
  stored.invalid_reason = record.invalid_reason;
  if (!stored.invalid_reason.empty()) return stored;
  stored.grasp.X_WR = record.X_OR;
  try {
    stored.grasp.q = hand.JointsFromNamed(record.joints, "dexgraspnet");
  } catch (const InputError& e) {
    stored.invalid_reason = e.what();  // a record for another hand: its grasp fails
  }
  return stored;
}

const metrics::SuccessProtocol& TrialEnv::protocol() const {
  return suite_.ProtocolOf(trial_.benchmark);
}

const assets::HandModel& TrialEnv::hand() { return LoadSuiteHand(suite_, trial_.hand, cache_); }

SceneEntry TrialEnv::Scene(const BenchmarkObject& object, double scale) {
  const std::string key =
      fmt::format("{}|{}|{}|{:.17g}", trial_.hand, trial_.benchmark, object.code, scale);
  return cache_.Get<SceneEntry>(key, [&] {
    assets::SceneObject scene_object;
    scene_object.name = object.code;
    scene_object.pieces = object.pieces;
    for (assets::TriangleMesh& piece : scene_object.pieces) piece.vertices *= scale;
    metrics::ApplyToObject(protocol(), scene_object);
    if (object.mass_kg > 0) scene_object.mass_kg = object.mass_kg;
    if (object.inertia) scene_object.inertia = object.inertia->Scaled(scale);
    const assets::HandModel& h = hand();
    assets::SceneOptions options = metrics::SceneOptionsFor(protocol(), h.control);
    if (object.support_z) options.support_z = scale * *object.support_z;
    options.fixtures = object.fixtures;
    for (assets::TriangleMesh& piece : options.fixtures) piece.vertices *= scale;
    options.object_slide = object.slide;
    if (options.object_slide) options.object_slide->range *= scale;
    return SceneEntry{assets::CompileScene(h, scene_object, options),
                      std::make_shared<const metrics::ObjectDistance>(scene_object.pieces)};
  });
}

SceneEntry TrialEnv::HandOnlyScene() {
  return cache_.Get<SceneEntry>(fmt::format("{}|hand-only", trial_.hand), [&] {
    return SceneEntry{assets::CompileHandOnlyScene(hand()), nullptr};
  });
}

mjData* TrialEnv::Data(const SceneEntry& scene) {
  assets::DataPtr& data = pool_[scene.scene.get()];
  if (!data) data.reset(mj_makeData(scene.scene->model.get()));
  return data.get();
}

std::string FileHash(const std::filesystem::path& path) {
  return StableHash(assets::ReadFileBytes(path));
}

const assets::HandModel& LoadSuiteHand(const Suite& suite, int index, RunCache& cache) {
  return cache.Get<assets::HandModel>(std::to_string(index), [&] {
    const HandSpec& spec = suite.hands[index];
    assets::HandModel hand = assets::LoadHand(spec.source, spec.load);
    if (spec.kp >= 0) hand.control.kp = spec.kp;
    if (spec.kv >= 0) hand.control.kv = spec.kv;
    if (spec.force_limit >= 0) hand.control.force_limit = spec.force_limit;
    return hand;
  });
}

}  // namespace gd::harness

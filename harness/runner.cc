#include "harness/runner.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "assets/dexgraspnet.h"
#include "assets/error.h"
#include "assets/io.h"
#include "assets/taskgrasp.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/mini/mini_taskgrasp.h"
#include "harness/graspdreamer_method.h"
#include "harness/heuristic_grasp.h"
#include "harness/progress.h"
#include "harness/trial_render.h"
#include "metrics/cloud_grasp.h"
#include "metrics/success_protocol.h"
#include "metrics/taskgrasp_protocol.h"
#include "results/run_dir.h"
#include "results/run_store.h"

#ifndef GD_GIT_COMMIT
#define GD_GIT_COMMIT "unknown"
#endif

namespace gd::harness {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// An object as the trials see it, at unit scale (DexGraspNet: normalised; mini: metres).
struct ObjectEntry {
  std::vector<assets::TriangleMesh> pieces;
  std::vector<std::string> piece_labels;
  std::vector<benchmarks::MiniTask> tasks;
  double mass_kg = 0;  // > 0: the asset's own mass, used instead of the protocol's density
  std::vector<assets::GraspRecord> grasps;
  std::string input_hash;
  std::string category;  // mini: the object's category (the taxonomy rules match it)
  // TaskGrasp benchmarks: the scan (centred frame O) and the annotated
  // candidates X_OT (TaskGrasp's gripper convention); `pieces` is the
  // optional mesh, `tasks` the task → part table.
  std::optional<assets::TaskGraspCloud> cloud;
  std::map<int, Eigen::Isometry3d> candidates_X_OT;
};

struct SceneEntry {
  std::shared_ptr<const assets::CompiledScene> scene;
  std::shared_ptr<const metrics::ObjectDistance> distance;
};

std::string FileHash(const fs::path& path) { return StableHash(assets::ReadFileBytes(path)); }

// A value computed once and shared; a failure is remembered and rethrown
// (the same exception), so a broken input fails each of its trials with its reason.
template <typename T>
class OnceCache {
 public:
  template <typename F>
  const T& Get(const std::string& key, F&& make) {
    std::unique_lock lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      Entry entry;
      lock.unlock();
      try {
        entry.value = std::make_shared<T>(make());
      } catch (const std::exception&) {
        entry.error = std::current_exception();
      }
      lock.lock();
      it = entries_.emplace(key, std::move(entry)).first;
    }
    if (it->second.error) std::rethrow_exception(it->second.error);
    return *it->second.value;
  }
  template <typename F>
  void ForEach(F&& f) {
    std::lock_guard lock(mutex_);
    for (const auto& [key, entry] : entries_)
      if (entry.value) f(key, *entry.value);
  }

 private:
  struct Entry {
    std::shared_ptr<T> value;
    std::exception_ptr error;
  };
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

metrics::TaskGraspEvalSet TaskGraspEvalSetOf(const BenchmarkSpec& spec) {
  if (spec.root.empty()) {
    throw InputError(fmt::format(
        "benchmark {}: no root (mini-taskgrasp's tree is written by RunSuite, or WithMiniInputs)",
        spec.name));
  }
  return metrics::LoadTaskGraspEvalSet(assets::TaskGraspDataset(spec.root), spec.split[0],
                                       spec.split[2] - '0');
}

class TrialContext {
 public:
  TrialContext(const Suite& suite, fs::path provider_cache)
      : suite_(suite), provider_cache_(std::move(provider_cache)) {}

  const assets::HandModel& Hand(int index) {
    return hands_.Get(std::to_string(index), [&] {
      const HandSpec& spec = suite_.hands[index];
      assets::HandModel hand = assets::LoadHand(spec.source, spec.load);
      if (spec.kp >= 0) hand.control.kp = spec.kp;
      if (spec.kv >= 0) hand.control.kv = spec.kv;
      if (spec.force_limit >= 0) hand.control.force_limit = spec.force_limit;
      return hand;
    });
  }

  const ObjectEntry& Object(int benchmark, const std::string& code) {
    return objects_.Get(fmt::format("{}|{}", benchmark, code), [&] {
      const BenchmarkSpec& spec = suite_.benchmarks[benchmark];
      ObjectEntry entry;
      if (spec.IsTaskGrasp()) {
        const assets::TaskGraspDataset dataset(spec.root);
        entry.cloud = dataset.LoadCloud(code);
        entry.input_hash = FileHash(spec.root / "scans" / code / "fused_pc_clean.npy");
        for (int id = 0; id < assets::kTaskGraspGraspsPerObject; ++id)
          entry.candidates_X_OT[id] = dataset.LoadGrasp(code, id);
        if (auto mesh = dataset.LoadMesh(code, entry.cloud->mean)) {
          entry.pieces = std::move(mesh->pieces);
          entry.piece_labels = std::move(mesh->piece_labels);
          entry.input_hash += "+" + FileHash(mesh->path);
        }
        const auto task_parts = dataset.TaskParts();
        if (auto it = task_parts.find(code); it != task_parts.end()) {
          for (const auto& [task, part] : it->second) entry.tasks.push_back({task, "", part});
        }
        return entry;
      }
      if (spec.name == "mini") {
        for (const benchmarks::MiniObject& o : MiniObjects()) {
          if (o.code != code) continue;
          entry.pieces = o.pieces;
          entry.piece_labels = o.piece_labels;
          entry.tasks = o.tasks;
          entry.mass_kg = o.mass_kg;
          entry.category = o.category;
        }
        if (entry.pieces.empty()) throw InputError(fmt::format("mini suite: no object '{}'", code));
        return entry;
      }
      const assets::DexGraspNetDataset dataset(spec.root);
      const assets::DexGraspNetObject object = dataset.LoadObject(code);
      entry.pieces = object.pieces;
      entry.piece_labels = object.piece_labels;
      entry.input_hash = FileHash(object.mesh_path);
      if (dataset.HasGrasps(code)) {
        entry.grasps = dataset.LoadGrasps(code);
        entry.input_hash += "+" + FileHash(dataset.GraspFile(code));
      }
      return entry;
    });
  }

  SceneEntry Scene(int hand, int benchmark, const std::string& code, double scale) {
    return scenes_.Get(fmt::format("{}|{}|{}|{:.17g}", hand, benchmark, code, scale), [&] {
      const ObjectEntry& object = Object(benchmark, code);
      assets::SceneObject scene_object;
      scene_object.name = code;
      scene_object.pieces = object.pieces;
      for (assets::TriangleMesh& piece : scene_object.pieces) piece.vertices *= scale;
      const metrics::SuccessProtocol& protocol = suite_.ProtocolOf(benchmark);
      metrics::ApplyToObject(protocol, scene_object);
      if (object.mass_kg > 0) scene_object.mass_kg = object.mass_kg;
      const assets::HandModel& h = Hand(hand);
      return SceneEntry{
          assets::CompileScene(h, scene_object, metrics::SceneOptionsFor(protocol, h.control)),
          std::make_shared<const metrics::ObjectDistance>(scene_object.pieces)};
    });
  }

  SceneEntry HandOnlyScene(int hand) {
    return scenes_.Get(fmt::format("{}|hand-only", hand), [&] {
      return SceneEntry{assets::CompileHandOnlyScene(Hand(hand)), nullptr};
    });
  }

  const metrics::TaskGraspEvalSet& EvalSet(int benchmark) {
    return eval_sets_.Get(std::to_string(benchmark),
                          [&] { return TaskGraspEvalSetOf(suite_.benchmarks[benchmark]); });
  }

  const std::vector<benchmarks::MiniObject>& MiniObjects() {
    std::call_once(mini_once_, [&] { mini_ = benchmarks::BuildMiniObjects(); });
    return mini_;
  }

  // graspdreamer's demonstration of (object, task), and the human motion
  // extracted from it (stages 1-2, shared by every hand).
  // The object of a trial as its demonstrations see it, in their frame M,
  // and M's origin in the benchmark's object frame O (they differ by a shift
  // on mini-taskgrasp, whose scans are centred on the cloud's mean).
  struct DemoObject {
    benchmarks::MiniObject object;
    Eigen::Vector3d p_OM = Eigen::Vector3d::Zero();
  };
  const DemoObject& DemoObjectOf(int benchmark, const std::string& code) {
    return demo_objects_.Get(fmt::format("{}|{}", benchmark, code), [&] {
      const BenchmarkSpec& spec = suite_.benchmarks[benchmark];
      const ObjectEntry& entry = Object(benchmark, code);
      DemoObject out;
      if (spec.name == "mini-taskgrasp") {
        out.object = benchmarks::MiniObjectForTaskGraspName(code);
        out.p_OM = entry.pieces.at(0).vertices.col(0) - out.object.pieces.at(0).vertices.col(0);
        return out;
      }
      if (spec.name == "mini") {
        for (const benchmarks::MiniObject& o : MiniObjects())
          if (o.code == code) out.object = o;
        return out;
      }
      // A real object: its own mesh and task table; the category is the
      // name without its catalogue number ("124_paint_roller" → "paint_roller").
      out.object.code = code;
      out.object.category =
          code.substr(code.find('_') == std::string::npos ? 0 : code.find('_') + 1);
      out.object.pieces = entry.pieces;
      out.object.piece_labels = entry.piece_labels;
      out.object.tasks = entry.tasks;
      for (const std::string& label : entry.piece_labels)
        if (std::find(out.object.parts.begin(), out.object.parts.end(), label) ==
            out.object.parts.end())
          out.object.parts.push_back(label);
      return out;
    });
  }
  std::shared_ptr<const GraspDreamerDemo> Demo(const MethodSpec& method,
                                               const benchmarks::MiniObject& object,
                                               const benchmarks::MiniTask& task, int seed_index) {
    const std::string key = fmt::format("{}|{:.17g}|{}|{}|{}", method.demos.Text(),
                                        method.demos.strength, object.code, task.task, seed_index);
    return demos_.Get(key, [&] {
      return LoadGraspDreamerDemo(method, object, task, seed_index, provider_cache_ / "providers");
    });
  }
  const retarget::HumanMotion& Motion(const MethodSpec& method,
                                      const benchmarks::MiniObject& object,
                                      const benchmarks::MiniTask& task, int seed_index) {
    const std::string key =
        fmt::format("{}|{:.17g}|{}|{}|{}|{}", method.demos.Text(), method.demos.strength,
                    object.code, task.task, seed_index, method.pipeline.hand_opt);
    return motions_.Get(key, [&] {
      return retarget::ExtractHumanMotion(PipelineOptionsOf(method),
                                          Demo(method, object, task, seed_index)->input);
    });
  }
  const fs::path& provider_cache() const { return provider_cache_; }
  // A user's grasp-type rules file, read once for every trial.
  const retarget::TaxonomyTable& TaxonomyRules(const fs::path& path) {
    return taxonomy_rules_.Get(path.string(), [&] {
      return retarget::ParseTaxonomyTable(assets::ReadFileBytes(path), path.string());
    });
  }

  std::map<std::string, std::string> InputHashes() {
    std::map<std::string, std::string> hashes;
    objects_.ForEach([&](const std::string& key, const ObjectEntry& e) {
      if (!e.input_hash.empty()) hashes[key] = e.input_hash;
    });
    return hashes;
  }

 private:
  const Suite& suite_;
  const fs::path provider_cache_;
  OnceCache<DemoObject> demo_objects_;
  OnceCache<retarget::TaxonomyTable> taxonomy_rules_;
  OnceCache<std::shared_ptr<const GraspDreamerDemo>> demos_;
  OnceCache<retarget::HumanMotion> motions_;
  OnceCache<assets::HandModel> hands_;
  OnceCache<ObjectEntry> objects_;
  OnceCache<SceneEntry> scenes_;
  OnceCache<metrics::TaskGraspEvalSet> eval_sets_;
  std::once_flag mini_once_;
  std::vector<benchmarks::MiniObject> mini_;
};

const benchmarks::MiniTask* FindTask(const ObjectEntry& object, const std::string& name) {
  for (const benchmarks::MiniTask& t : object.tasks)
    if (t.task == name) return &t;
  return nullptr;
}

// Scratch mjData per compiled scene, owned by one worker thread.
using DataPool = std::map<const assets::CompiledScene*, assets::DataPtr>;

nlohmann::ordered_json DirectionsJson(const std::vector<metrics::DirectionOutcome>& directions) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const metrics::DirectionOutcome& d : directions) {
    out.push_back({{"direction", {d.direction.x(), d.direction.y(), d.direction.z()}},
                   {"held", d.held},
                   {"translation_mm", 1e3 * d.translation},
                   {"rotation_deg", d.rotation * 180 / M_PI},
                   {"squeeze_translation_mm", 1e3 * d.squeeze_translation},
                   {"contact_at_end", d.contact_at_end},
                   {"fingers_at_end", d.fingers_at_end},
                   {"duration_s", d.duration}});
  }
  return out;
}

struct PlannedGrasp {
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();
  std::vector<double> q;  // closed at X_OR for a jaw
};

// The graspdreamer method on a trial's (object, task): its demonstration,
// the human motion (shared by every hand), stages 3-5 for this hand, the
// plan's grasp in the benchmark's object frame. Fills the record's demos,
// timings per stage and the details.
PlannedGrasp PlanGraspDreamer(const Suite& suite, const TrialSpec& trial, TrialContext& context,
                              results::TrialRecord& record, nlohmann::ordered_json& details) {
  const MethodSpec& method = suite.methods[trial.method];
  const assets::HandModel& hand = context.Hand(trial.hand);
  const ObjectEntry& object = context.Object(trial.benchmark, trial.object);
  const benchmarks::MiniTask* task = FindTask(object, trial.task);
  if (task == nullptr || object.piece_labels.empty())
    throw InputError(fmt::format("object '{}': needs a part-labelled mesh and the task '{}'",
                                 trial.object, trial.task));
  const auto& demo_object = context.DemoObjectOf(trial.benchmark, trial.object);
  const std::shared_ptr<const GraspDreamerDemo> demo =
      context.Demo(method, demo_object.object, *task, trial.seed_index);
  record.demos = demo->label;
  const retarget::HumanMotion& motion =
      context.Motion(method, demo_object.object, *task, trial.seed_index);
  retarget::PipelineInput input = demo->input;
  if (!method.pipeline.taxonomy_rules.empty())
    input.taxonomy = &context.TaxonomyRules(method.pipeline.taxonomy_rules);
  if (method.pipeline.grasp_type_provider)
    input.grasp_type = AskGraspTypeProvider(*method.pipeline.grasp_type_provider, *demo,
                                            context.provider_cache() / "providers");
  const retarget::PipelineResult plan =
      retarget::RetargetHumanMotion(PipelineOptionsOf(method), hand, input, motion);
  std::vector<retarget::StageReport> stages = motion.stages;
  stages.insert(stages.end(), plan.stages.begin(), plan.stages.end());
  for (const retarget::StageReport& stage : stages) record.timings[stage.name] = stage.seconds;
  details["demo"] = demo->source;
  details["grasp_type"] = retarget::Info(plan.grasp_type).name;
  details["grasp_type_source"] = plan.grasp_type_source;
  details["finger_mapping"] = plan.mapping.fingertip;
  details["stages"] = StagesJson(stages);
  PlannedGrasp out;
  out.X_OR = Eigen::Translation3d(demo_object.p_OM) * plan.grasp.X_OR;
  out.q = plan.grasp.q;
  // A jaw's plan is a pose; the hand closes there.
  if (out.q.empty())
    out.q = CloseHandAt(hand, {object.pieces, object.piece_labels, task->part}, out.X_OR);
  return out;
}

// One (object, task) sample of a TaskGrasp benchmark (README "TaskGrasp"):
// the method picks a grasp; success is GraspMolmo's (the chosen candidate is
// labelled 1); PIA counts the cloud points between the pads; a collision
// diagnostic checks the gripper against the cloud; objects with a mesh also
// run the benchmark's physics protocol (metrics.physics_success).
void EvaluateTaskGrasp(const Suite& suite, const TrialSpec& trial, TrialContext& context,
                       DataPool& pool, results::TrialRecord& record, const fs::path& render_out) {
  const MethodSpec& method = suite.methods[trial.method];
  const assets::HandModel& hand = context.Hand(trial.hand);
  const ObjectEntry& object = context.Object(trial.benchmark, trial.object);
  const metrics::TaskGraspEvalSet& eval_set = context.EvalSet(trial.benchmark);
  const auto sample =
      std::find_if(eval_set.samples.begin(), eval_set.samples.end(),
                   [&](const auto& s) { return s.object == trial.object && s.task == trial.task; });
  if (sample == eval_set.samples.end())
    throw InputError(
        fmt::format("({}, {}) is not a sample of this fold", trial.object, trial.task));
  const benchmarks::MiniTask* task = FindTask(object, trial.task);
  const Eigen::Isometry3d X_GR = hand.X_RG.inverse();
  nlohmann::ordered_json details;

  // The grasp: its root pose, joints when the method gives them, and the candidate it counts as.
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();
  std::vector<double> q;
  int chosen = -1;
  std::vector<assets::HandState> matched;  // the top matches' candidate poses, for figures
  if (method.name == "random-candidate") {
    std::mt19937_64 random(trial.seed);
    chosen = static_cast<int>(random() % assets::kTaskGraspGraspsPerObject);
    X_OR = object.candidates_X_OT.at(chosen) * assets::X_TG() * X_GR;
  } else {
    if (task == nullptr || object.piece_labels.empty())
      throw InputError(fmt::format(
          "{}: needs a part-labelled mesh and a task part (task_parts.json)", method.name));
    if (method.name == kGraspDreamerMethod) {
      const PlannedGrasp plan = PlanGraspDreamer(suite, trial, context, record, details);
      X_OR = plan.X_OR;
      q = plan.q;
    } else {
      const HeuristicGraspResult plan =
          PlanHeuristicGrasp(hand, {object.pieces, object.piece_labels, task->part});
      X_OR = plan.X_OR;
      q = plan.q;
      details["plan"] = {{"status", ToString(plan.status)}, {"reason", plan.reason}};
    }
    // A free-form grasp counts as its nearest candidate (metrics/taskgrasp_protocol.h).
    const Eigen::Isometry3d X_OT = X_OR * hand.X_RG * assets::X_TG().inverse();
    const metrics::TaskGraspProtocolOptions matching;
    const std::vector<std::pair<int, double>> matches = metrics::NearestTaskGraspCandidates(
        X_OT, object.candidates_X_OT, matching.rotation_length_scale);
    chosen = matches.front().first;
    nlohmann::ordered_json top = nlohmann::ordered_json::array();
    for (size_t k = 0; k < std::min<size_t>(matching.top_matches, matches.size()); ++k) {
      top.push_back({{"grasp_id", matches[k].first}, {"distance", matches[k].second}});
      matched.push_back(
          {object.candidates_X_OT.at(matches[k].first) * assets::X_TG() * X_GR, hand.OpenJoints()});
    }
    details["match_distance"] = matches.front().second;
    details["top_matches"] = top;
  }
  const bool positive = sample->positives.count(chosen) > 0;
  record.grasp_index = chosen;
  record.status = positive ? results::TrialStatus::kSuccess : results::TrialStatus::kFailed;
  record.outcome = positive ? "positive" : "negative";
  record.reason = fmt::format("grasp {} is labelled {} for '{}'", chosen,
                              positive ? "suitable" : "not suitable", trial.task);
  record.metrics["success"] = positive ? 1 : 0;

  // Physics, where the object has a mesh: the jaws close at the pose, then the protocol.
  if (!object.pieces.empty()) {
    const SceneEntry scene = context.Scene(trial.hand, trial.benchmark, trial.object, 1.0);
    if (q.empty()) {
      const std::vector<std::string> labels =
          object.piece_labels.empty() ? std::vector<std::string>(object.pieces.size(), "object")
                                      : object.piece_labels;
      q = CloseHandAt(hand, {object.pieces, labels, task ? task->part : labels.front()}, X_OR);
    }
    assets::DataPtr& data = pool[scene.scene.get()];
    if (!data) data.reset(mj_makeData(scene.scene->model.get()));
    const metrics::SuccessResult physics =
        metrics::EvaluateSuccess(suite.ProtocolOf(trial.benchmark), *scene.scene, hand,
                                 {{X_OR, q}, std::nullopt}, *scene.distance, data.get());
    if (physics.verdict != metrics::GraspVerdict::kError)
      record.metrics["physics_success"] = physics.verdict == metrics::GraspVerdict::kHeld ? 1 : 0;
    record.metrics["penetration_max_mm"] = 1e3 * physics.penetration_max;
    record.timings["sim"] = physics.sim_seconds;
    record.timings["mj_step"] = physics.step_seconds;
    record.timings["steps"] = static_cast<double>(physics.steps);
    details["physics"] = {{"outcome", physics.outcome},
                          {"reason", physics.reason},
                          {"directions", DirectionsJson(physics.directions)}};
    // Views of the grasp and, beside it, its top matched candidates (TaskGrasp's figure).
    if (suite.render.enabled && !render_out.empty()) {
      RenderTrialViews(suite.render,
                       {scene.scene, data.get(), assets::HandState{X_OR, q},
                        TaskPartGeoms(*scene.scene, object.piece_labels, task ? task->part : ""),
                        nullptr, trial.id, render_out, matched},
                       details);
    }
  }

  // The cloud: the points between the pads (PIA) and the gripper's collisions with it.
  const SceneEntry kinematic = context.HandOnlyScene(trial.hand);
  assets::DataPtr& data = pool[kinematic.scene.get()];
  if (!data) data.reset(mj_makeData(kinematic.scene->model.get()));
  assets::SetHandState(*kinematic.scene, {X_OR, q.empty() ? hand.OpenJoints() : q}, data.get());
  const metrics::CloudGraspResult cloud = metrics::EvaluateCloudGrasp(
      {}, *kinematic.scene, hand, data.get(), object.cloud->points, Eigen::Isometry3d::Identity());
  record.metrics["cloud_collision_points"] = cloud.n_colliding;
  record.metrics["cloud_penetration_mm"] = 1e3 * cloud.penetration_max;
  details["points_in_contact"] = cloud.n_contact_points;
  details["contact_rule"] = cloud.reason;
  if (task != nullptr && !object.cloud->point_labels.empty()) {
    record.metrics["pia"] = metrics::PartIdentification(cloud.contacts_per_point,
                                                        object.cloud->point_labels, task->part);
  }
  details["seed_index"] = trial.seed_index;
  record.details_json = details.dump();
}

results::TrialRecord Evaluate(const Suite& suite, const TrialSpec& trial, TrialContext& context,
                              DataPool& pool, const fs::path& render_out = {}) {
  const Clock::time_point start = Clock::now();
  const BenchmarkSpec& benchmark = suite.benchmarks[trial.benchmark];
  const MethodSpec& method = suite.methods[trial.method];
  results::TrialRecord record;
  record.trial_id = trial.id;
  record.benchmark = benchmark.name;
  record.split = benchmark.split;
  record.hand = suite.hands[trial.hand].name;
  record.method = method.name;
  record.variant = method.variant;
  record.object = trial.object;
  record.task = trial.task;
  record.grasp_index = trial.grasp_index;
  record.seed = trial.seed;
  auto fail = [&](const char* outcome, const std::string& reason) {
    record.status = results::TrialStatus::kError;
    record.outcome = outcome;
    record.reason = reason;
  };
  try {
    if (benchmark.IsTaskGrasp()) {
      EvaluateTaskGrasp(suite, trial, context, pool, record, render_out);
      record.timings["total"] = std::chrono::duration<double>(Clock::now() - start).count();
      return record;
    }
    const assets::HandModel& hand = context.Hand(trial.hand);
    const ObjectEntry& object = context.Object(trial.benchmark, trial.object);
    metrics::GraspToTest grasp;
    double scale = 1;
    nlohmann::ordered_json details;
    if (method.name == "dataset") {
      const assets::GraspRecord& g = object.grasps.at(trial.grasp_index);
      if (!g.invalid_reason.empty()) {
        fail("invalid_input", g.invalid_reason);
        return record;
      }
      scale = g.scale;
      grasp.grasp.X_WR = g.X_OR;
      grasp.grasp.q = hand.JointsFromNamed(g.joints, "dexgraspnet");
    } else if (method.name == kGraspDreamerMethod) {
      const PlannedGrasp plan = PlanGraspDreamer(suite, trial, context, record, details);
      grasp.grasp = {plan.X_OR, plan.q};
    } else {
      const benchmarks::MiniTask* task = FindTask(object, trial.task);
      if (task == nullptr)
        throw InputError(fmt::format("object '{}' has no task '{}'", trial.object, trial.task));
      const HeuristicGraspResult plan =
          PlanHeuristicGrasp(hand, {object.pieces, object.piece_labels, task->part});
      grasp.grasp = {plan.X_OR, plan.q};
      grasp.pregrasp = assets::HandState{plan.X_OR_pregrasp, plan.q_pregrasp};
      details["plan"] = {{"status", ToString(plan.status)},
                         {"reason", plan.reason},
                         {"fingertips_on_part", plan.num_fingertips_on_part}};
    }
    if (method.palm_backoff != 0) {
      grasp.grasp.X_WR.translation() -=
          method.palm_backoff * (grasp.grasp.X_WR.linear() * hand.X_RG.linear().col(2));
    }
    grasp.contacts_per_piece = !object.piece_labels.empty();
    const SceneEntry scene = context.Scene(trial.hand, trial.benchmark, trial.object, scale);
    assets::DataPtr& data = pool[scene.scene.get()];
    if (!data) data.reset(mj_makeData(scene.scene->model.get()));
    // [render hook 1/2] the protocol's states for a video (harness/trial_render.h)
    SimulationRecorder recorder(scene.scene->model.get(), suite.render.video_fps);
    if (suite.render.enabled && suite.render.video)
      grasp.on_step = [&recorder](const mjData& d) { recorder.OnStep(d); };
    const metrics::SuccessResult result = metrics::EvaluateSuccess(
        suite.ProtocolOf(trial.benchmark), *scene.scene, hand, grasp, *scene.distance, data.get());

    record.status = result.verdict == metrics::GraspVerdict::kHeld ? results::TrialStatus::kSuccess
                    : result.verdict == metrics::GraspVerdict::kFailed
                        ? results::TrialStatus::kFailed
                        : results::TrialStatus::kError;
    record.outcome = result.outcome;
    record.reason = result.reason;
    if (result.verdict != metrics::GraspVerdict::kError) {
      record.metrics["success"] = result.verdict == metrics::GraspVerdict::kHeld ? 1 : 0;
    }
    // PIA, where the object has part labels and the trial a task part (README).
    const benchmarks::MiniTask* task = FindTask(object, trial.task);
    if (task != nullptr && !object.piece_labels.empty() && !result.contacts_per_piece.empty()) {
      record.metrics["pia"] =
          metrics::PartIdentification(result.contacts_per_piece, object.piece_labels, task->part);
    }
    record.metrics["penetration_max_mm"] = 1e3 * result.penetration_max;
    record.metrics["n_contacts"] = result.n_contacts;
    record.metrics["self_collision"] = result.self_collision ? 1 : 0;
    record.timings["sim"] = result.sim_seconds;
    record.timings["mj_step"] = result.step_seconds;
    record.timings["steps"] = static_cast<double>(result.steps);
    details["seed_index"] = trial.seed_index;
    details["scale"] = scale;
    details["contacts_per_link"] = result.contacts_per_link;
    details["contacts_per_piece"] = result.contacts_per_piece;
    details["squeeze_delta"] = result.squeeze_delta;
    details["directions"] = DirectionsJson(result.directions);
    // [render hook 2/2] views of the trial; a failure is a warning in details
    if (suite.render.enabled && !render_out.empty()) {
      const benchmarks::MiniTask* part_task = FindTask(object, trial.task);
      RenderTrialViews(
          suite.render,
          {scene.scene,
           data.get(),
           grasp.grasp,
           TaskPartGeoms(*scene.scene, object.piece_labels, part_task ? part_task->part : ""),
           &recorder,
           trial.id,
           render_out,
           {}},
          details);
    }
    record.details_json = details.dump();
  } catch (const InputError& e) {
    fail("invalid_input", e.what());
  } catch (const ProviderFailure& e) {
    fail("provider_failed", e.what());
  } catch (const assets::MujocoError& e) {
    fail("mujoco_error", e.what());
  } catch (const std::exception& e) {
    fail("exception", e.what());
  }
  record.timings["total"] = std::chrono::duration<double>(Clock::now() - start).count();
  return record;
}

}  // namespace

std::vector<TrialSpec> ExpandTrials(const Suite& suite) {
  std::vector<TrialSpec> trials;
  for (size_t b = 0; b < suite.benchmarks.size(); ++b) {
    const BenchmarkSpec& benchmark = suite.benchmarks[b];
    // (object, grasp index or task) units of this benchmark.
    std::vector<std::tuple<std::string, int, std::string>> records, tasks;
    auto wanted_object = [&](const std::string& code) {
      return benchmark.objects.empty() ||
             std::find(benchmark.objects.begin(), benchmark.objects.end(), code) !=
                 benchmark.objects.end();
    };
    if (benchmark.IsTaskGrasp()) {
      for (const metrics::TaskGraspSample& sample : TaskGraspEvalSetOf(benchmark).samples)
        if (wanted_object(sample.object)) tasks.emplace_back(sample.object, -1, sample.task);
    } else if (benchmark.name == "mini") {
      for (const benchmarks::MiniObject& o : benchmarks::BuildMiniObjects()) {
        if (!wanted_object(o.code)) continue;
        for (const benchmarks::MiniTask& t : o.tasks) tasks.emplace_back(o.code, -1, t.task);
      }
    } else {
      const assets::DexGraspNetDataset dataset(benchmark.root);
      std::vector<std::string> codes =
          benchmark.objects.empty() ? dataset.ObjectCodes() : benchmark.objects;
      for (const std::string& code : codes) {
        if (!dataset.HasGrasps(code)) continue;
        // A file that cannot be read still yields its trials, each with the error.
        int count = 0;
        try {
          count = static_cast<int>(dataset.LoadGrasps(code).size());
        } catch (const InputError&) {
          count = 1;
        }
        const int wanted =
            benchmark.grasps_per_object > 0 ? std::min(benchmark.grasps_per_object, count) : count;
        for (int k = 0; k < wanted; ++k)
          records.emplace_back(code, static_cast<int>(int64_t(k) * count / wanted), "");
      }
    }
    for (size_t m = 0; m < suite.methods.size(); ++m) {
      const std::string& name = suite.methods[m].name;
      // What each method applies to: its dataset's grasps; candidates of a
      // TaskGrasp tree; the heuristic plans on meshes, so a TaskGrasp object
      // needs one.
      std::vector<std::tuple<std::string, int, std::string>> units =
          name == "dataset" ? records : tasks;
      if (name == "random-candidate" && !benchmark.IsTaskGrasp()) units.clear();
      if (name == kGraspDreamerMethod && !benchmark.IsTaskGrasp() && benchmark.name != "mini")
        units.clear();
      if ((name == kHeuristicGraspMethod || name == kGraspDreamerMethod) &&
          benchmark.IsTaskGrasp()) {
        std::erase_if(units, [&](const auto& unit) {
          std::error_code ec;
          return !fs::is_regular_file(benchmark.root / "scans" / std::get<0>(unit) / "mesh.obj",
                                      ec);
        });
      }
      for (size_t h = 0; h < suite.hands.size(); ++h) {
        if (!benchmark.hands.empty() && std::find(benchmark.hands.begin(), benchmark.hands.end(),
                                                  suite.hands[h].name) == benchmark.hands.end())
          continue;
        for (const auto& [object, grasp_index, task] : units) {
          for (int s = 0; s < suite.seeds; ++s) {
            TrialSpec trial;
            trial.benchmark = static_cast<int>(b);
            trial.hand = static_cast<int>(h);
            trial.method = static_cast<int>(m);
            trial.object = object;
            trial.grasp_index = grasp_index;
            trial.task = task;
            trial.seed_index = s;
            const MethodSpec& method = suite.methods[m];
            std::string identity = fmt::format(
                "benchmark={}|split={}|object={}|grasp={}|task={}|hand={}|method={}|variant={}|"
                "seed={}",
                benchmark.name, benchmark.split, object, grasp_index, task, suite.hands[h].name,
                method.name, method.variant, s);
            if (method.name == kGraspDreamerMethod)
              identity += fmt::format("|demos={}|strength={:.17g}", method.demos.Text(),
                                      method.demos.strength);
            trial.id = StableHash(identity);
            trial.seed = std::stoull(StableHash("seed:" + trial.id), nullptr, 16);
            trials.push_back(trial);
          }
        }
      }
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const TrialSpec& a, const TrialSpec& b) { return a.id < b.id; });
  for (size_t i = 1; i < trials.size(); ++i) {
    if (trials[i].id == trials[i - 1].id) {
      throw InputError(fmt::format(
          "{}: two trials share the id {} (a hand or method listed twice under one name?)",
          suite.source.string(), trials[i].id));
    }
  }
  return trials;
}

results::TrialRecord RunOneTrial(const Suite& suite, const TrialSpec& trial) {
  // Providers' runs are cached across processes by their request.
  TrialContext context(suite, fs::temp_directory_path() / "gdbench-cache");
  DataPool pool;
  results::TrialRecord record = Evaluate(suite, trial, context, pool);
  record.config_hash = ConfigHash(suite);
  return record;
}

Suite WithMiniInputs(const Suite& suite, const fs::path& inputs) {
  Suite resolved = suite;
  bool written = false;
  for (BenchmarkSpec& benchmark : resolved.benchmarks) {
    if (benchmark.name != "mini-taskgrasp" || !benchmark.root.empty()) continue;
    benchmark.root = inputs / "mini-taskgrasp";
    if (!written) benchmarks::WriteMiniTaskGrasp(benchmark.root);
    written = true;
  }
  return resolved;
}

RunReport RunSuite(const Suite& given_suite, const RunOptions& options) {
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    throw InputError(fmt::format("--shard {}/{}: expected I/N with 0 <= I < N", options.shard_index,
                                 options.shard_count));
  }
  const Clock::time_point start = Clock::now();
  fs::create_directories(options.out);
  // The hash is of the suite as given: generated inputs are a function of it.
  const std::string config_hash = ConfigHash(given_suite);
  const Suite suite = WithMiniInputs(given_suite, options.out / "inputs");
  results::RunStore store = results::RunStore::Open(options.out / results::kStoreFileName);
  if (const std::optional<std::string> existing = store.GetMeta("config_hash");
      existing && *existing != config_hash) {
    throw InputError(fmt::format(
        "{}: holds a run of another configuration (config hash {}, this suite's is {}): "
        "use another --out folder",
        options.out.string(), *existing, config_hash));
  }
  store.SetMeta("suite", suite.name);
  store.SetMeta("config_hash", config_hash);
  store.SetMeta("git", GD_GIT_COMMIT);

  RunReport report;
  const std::vector<TrialSpec> all = ExpandTrials(suite);
  report.trials_in_suite = static_cast<int>(all.size());
  const std::set<std::string> finished = store.FinishedIds();
  std::vector<const TrialSpec*> todo;
  for (size_t i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i % options.shard_count) != options.shard_index) continue;
    ++report.trials_in_shard;
    if (finished.count(all[i].id))
      ++report.already_done;
    else
      todo.push_back(&all[i]);
  }

  TrialContext context(suite, options.out / "cache");
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<results::TrialRecord> pending;
  std::atomic<size_t> next{0};
  std::atomic<int> running{std::max(1, options.threads)};
  auto worker = [&] {
    DataPool pool;
    for (size_t i; (i = next.fetch_add(1)) < todo.size();) {
      results::TrialRecord record = Evaluate(suite, *todo[i], context, pool, options.out);
      record.config_hash = config_hash;
      std::lock_guard lock(mutex);
      pending.push_back(std::move(record));
      wake.notify_one();
    }
    --running;
    wake.notify_one();
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, options.threads); ++t) threads.emplace_back(worker);

  // This thread is the store's only writer: a batch per wake-up, so a killed
  // run loses at most the trials in flight and the batch being written.
  Progress progress(todo.size(), options.progress);
  for (;;) {
    std::vector<results::TrialRecord> batch;
    {
      std::unique_lock lock(mutex);
      wake.wait_for(lock, std::chrono::milliseconds(500),
                    [&] { return !pending.empty() || running == 0; });
      batch.swap(pending);
    }
    if (!batch.empty()) {
      store.PutBatch(batch);
      for (const results::TrialRecord& r : batch)
        report.errors += r.status == results::TrialStatus::kError;
      report.ran += static_cast<int>(batch.size());
      progress.Update(report.ran, report.errors);
    }
    if (running == 0) {
      std::lock_guard lock(mutex);
      if (pending.empty()) break;
    }
  }
  for (std::thread& t : threads) t.join();
  progress.Finish(report.ran, report.errors);

  // config.resolved.yaml: the suite as run, with versions and input hashes.
  std::string provenance =
      fmt::format("provenance:\n  gdbench_git: {}\n  mujoco: {}\n  config_hash: {}\n  inputs:\n",
                  GD_GIT_COMMIT, mj_versionString(), config_hash);
  for (const auto& [key, hash] : context.InputHashes())
    provenance += fmt::format("    \"{}\": {}\n", key, hash);
  std::ofstream(options.out / "config.resolved.yaml") << ResolvedYaml(given_suite) << provenance;

  report.summary = results::SummarizeRun(options.out);
  results::WriteSummary(options.out, report.summary);
  results::WriteTables(options.out, report.summary);
  report.ablation_table = results::WriteAblationTable(options.out);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace gd::harness

#include "harness/benchmarks/taskgrasp.h"

#include <fmt/format.h>

#include <set>

#include "assets/error.h"
#include "harness/benchmarks/simulated_grasp.h"
#include "harness/registry.h"
#include "harness/trial_render.h"
#include "metrics/cloud_grasp.h"
#include "render/figures.h"

namespace gd::harness {

TaskGraspBenchmark::TaskGraspBenchmark(const BenchmarkSpec& spec)
    : Benchmark(spec),
      dataset_(spec.root),
      eval_set_(metrics::LoadTaskGraspEvalSet(dataset_, spec.split[0], spec.split[2] - '0')) {}

std::vector<TrialUnit> TaskGraspBenchmark::Units(UnitKind kind) const {
  std::vector<TrialUnit> units;
  if (kind != UnitKind::kTask) return units;
  for (const metrics::TaskGraspSample& sample : eval_set_.samples) {
    if (!spec().objects.empty() && std::find(spec().objects.begin(), spec().objects.end(),
                                             sample.object) == spec().objects.end())
      continue;
    units.push_back({sample.object, -1, sample.task, 1});
  }
  return units;
}

BenchmarkObject TaskGraspBenchmark::LoadObject(const std::string& code) const {
  BenchmarkObject object;
  object.code = code;
  object.category = CategoryOfCode(code);
  object.cloud = dataset_.LoadCloud(code);
  object.input_hash = FileHash(spec().root / "scans" / code / "fused_pc_clean.npy");
  for (int id = 0; id < assets::kTaskGraspGraspsPerObject; ++id)
    object.candidates_X_WT[id] = dataset_.LoadGrasp(code, id);
  if (auto mesh = dataset_.LoadMesh(code, object.cloud->mean)) {
    object.pieces = std::move(mesh->pieces);
    object.piece_labels = std::move(mesh->piece_labels);
    object.input_hash += "+" + FileHash(mesh->path);
  }
  const auto task_parts = dataset_.TaskParts();
  if (auto it = task_parts.find(code); it != task_parts.end()) {
    for (const auto& [task, part] : it->second) object.tasks.push_back({task, "", part});
  }
  if (!object.pieces.empty()) {
    object.demo_model = DemoModelOf(object);
    // Scans are taken of objects on a table, z up.
    object.support_z = LowestPoint(object.pieces);
  }
  return object;
}

std::optional<DemoModel> TaskGraspBenchmark::DemoModelOf(const BenchmarkObject& object) const {
  if (object.piece_labels.empty()) return std::nullopt;
  return RealObjectModel(object);
}

void TaskGraspBenchmark::Score(const ScoreRequest& request, TrialEnv& env,
                               results::TrialRecord& record,
                               nlohmann::ordered_json& details) const {
  const TrialSpec& trial = *request.trial;
  const BenchmarkObject& object = *request.object;
  const GraspPlan& plan = *request.plan;
  const assets::HandModel& hand = env.hand();
  const auto sample =
      std::find_if(eval_set_.samples.begin(), eval_set_.samples.end(),
                   [&](const auto& s) { return s.object == trial.object && s.task == trial.task; });
  if (sample == eval_set_.samples.end())
    throw InputError(
        fmt::format("({}, {}) is not a sample of this fold", trial.object, trial.task));
  const assets::ObjectTask* task = object.FindTask(trial.task);
  const Eigen::Isometry3d X_GR = hand.X_RG.inverse();
  // Candidates come without an approach: every grasp is closed at its pose.
  const Eigen::Isometry3d X_WR = plan.grasp.X_WR;
  std::vector<double> q = plan.grasp.q;

  // The scan as a figure draws it: each part in its colour where labelled, else as scanned.
  Eigen::Matrix3Xd cloud_rgb = object.cloud->colors;
  if (!object.cloud->point_labels.empty()) {
    std::set<std::string> parts(object.cloud->point_labels.begin(),
                                object.cloud->point_labels.end());
    parts.erase("");
    for (size_t i = 0; i < object.cloud->point_labels.size(); ++i) {
      const auto part = parts.find(object.cloud->point_labels[i]);
      cloud_rgb.col(static_cast<Eigen::Index>(i)) =
          part == parts.end()
              ? render::kUnlabelledRgb
              : render::PartColour(static_cast<int>(std::distance(parts.begin(), part)));
    }
  }

  // The candidate the grasp counts as: its own, or the nearest one
  // (metrics/taskgrasp_protocol.h); the top matches' poses for figures.
  int chosen = plan.candidate_id;
  std::vector<assets::HandState> matched;
  if (chosen < 0) {
    const Eigen::Isometry3d X_WT = X_WR * hand.X_RG * assets::X_TG().inverse();
    const metrics::TaskGraspProtocolOptions matching;
    const std::vector<std::pair<int, double>> matches = metrics::NearestTaskGraspCandidates(
        X_WT, object.candidates_X_WT, matching.rotation_length_scale);
    chosen = matches.front().first;
    nlohmann::ordered_json top = nlohmann::ordered_json::array();
    for (size_t k = 0; k < std::min<size_t>(matching.top_matches, matches.size()); ++k) {
      top.push_back({{"grasp_id", matches[k].first}, {"distance", matches[k].second}});
      matched.push_back(
          {object.candidates_X_WT.at(matches[k].first) * assets::X_TG() * X_GR, hand.OpenJoints()});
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
    const SceneEntry scene = env.Scene(object, 1.0);
    if (q.empty()) q = CloseAtPose(hand, object, 1.0, trial.task, X_WR);
    mjData* data = env.Data(scene);
    metrics::GraspToTest to_test;
    to_test.grasp = {X_WR, q};
    const metrics::SuccessResult physics = metrics::EvaluateSuccess(
        env.protocol(), *scene.scene, hand, to_test, *scene.distance, data);
    if (StatusOf(physics) != results::TrialStatus::kError)
      record.metrics["physics_success"] = physics.verdict == metrics::GraspVerdict::kHeld ? 1 : 0;
    record.metrics["penetration_max_mm"] = 1e3 * physics.penetration_max;
    record.timings["sim"] = physics.sim_seconds;
    record.timings["mj_step"] = physics.step_seconds;
    record.timings["steps"] = static_cast<double>(physics.steps);
    details["physics"] = {{"outcome", physics.outcome},
                          {"reason", physics.reason},
                          {"motion", MotionJson(env.protocol(), physics)}};
    // Views of the grasp and, beside it, its top matched candidates (TaskGrasp's figure).
    if (env.rendering()) {
      RenderTrialViews(env.render(),
                       {scene.scene, data, assets::HandState{X_WR, q},
                        TaskPartGeoms(*scene.scene, object.piece_labels, task ? task->part : ""),
                        nullptr, trial.id, env.render_out(), matched, object.piece_labels,
                        &object.cloud->points, &cloud_rgb},
                       details);
    }
  }

  // The cloud: the points between the pads (PIA) and the gripper's collisions with it.
  const SceneEntry kinematic = env.HandOnlyScene();
  mjData* data = env.Data(kinematic);
  assets::SetHandState(*kinematic.scene, {X_WR, q.empty() ? hand.OpenJoints() : q}, data);
  const metrics::CloudGraspResult cloud = metrics::EvaluateCloudGrasp(
      {}, *kinematic.scene, hand, data, object.cloud->points, Eigen::Isometry3d::Identity());
  // Without a mesh the views are of the hand and the scan.
  if (env.rendering() && object.pieces.empty()) {
    RenderTrialViews(env.render(),
                     {kinematic.scene,
                      data,
                      assets::HandState{X_WR, q.empty() ? hand.OpenJoints() : q},
                      {},
                      nullptr,
                      trial.id,
                      env.render_out(),
                      matched,
                      {},
                      &object.cloud->points,
                      &cloud_rgb,
                      /*scene_has_object=*/false},
                     details);
  }
  record.metrics["cloud_collision_points"] = cloud.n_colliding;
  record.metrics["cloud_penetration_mm"] = 1e3 * cloud.penetration_max;
  details["points_in_contact"] = cloud.n_contact_points;
  details["contact_rule"] = cloud.reason;
  if (task != nullptr && !object.cloud->point_labels.empty()) {
    record.metrics["pia"] = metrics::PartIdentification(cloud.contacts_per_point,
                                                        object.cloud->point_labels, task->part);
  }
  details["seed_index"] = trial.seed_index;
}

void CheckTaskGraspSplit(BenchmarkSpec& spec, const SuiteNode& entry) {
  if (!entry.Has("split")) spec.split = "t/0";
  if (spec.split.size() != 3 || std::string("toi").find(spec.split[0]) == std::string::npos ||
      spec.split[1] != '/' || spec.split[2] < '0' || spec.split[2] > '3') {
    entry.Fail(
        "split",
        fmt::format("expected a TaskGrasp fold t/0..3, o/0..3 or i/0..3, found '{}'", spec.split));
  }
}

namespace {

const bool kRegistered = RegisterBenchmarkKind(
    {"taskgrasp",
     "a TaskGrasp tree: one trial per (object, task) sample of a fold, scored by its labels, "
     "part identification on the cloud and, with a mesh, in simulation",
     {UnitKind::kTask},
     kCandidateGrasps | kOracleObject | kObservation,
     /*needs_root=*/true,
     CheckTaskGraspSplit,
     nullptr,
     [](const BenchmarkSpec& spec) { return std::make_unique<const TaskGraspBenchmark>(spec); }});

}  // namespace
}  // namespace gd::harness

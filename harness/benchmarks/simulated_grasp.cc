#include "harness/benchmarks/simulated_grasp.h"

#include <algorithm>

#include "harness/planning/heuristic_grasp.h"
#include "harness/trial_render.h"

namespace gd::harness {

std::vector<double> CloseAtPose(const assets::HandModel& hand, const BenchmarkObject& object,
                                double scale, const std::string& task,
                                const Eigen::Isometry3d& X_WR) {
  std::vector<assets::TriangleMesh> pieces = object.pieces;
  if (scale != 1)
    for (assets::TriangleMesh& piece : pieces) piece.vertices *= scale;
  const std::vector<std::string> labels = object.piece_labels.empty()
                                              ? std::vector<std::string>(pieces.size(), "object")
                                              : object.piece_labels;
  const assets::ObjectTask* t = object.FindTask(task);
  return CloseHandAt(hand, {pieces, labels, t ? t->part : labels.front(), std::nullopt}, X_WR);
}

results::TrialStatus StatusOf(const metrics::SuccessResult& result) {
  if (result.verdict == metrics::GraspVerdict::kHeld) return results::TrialStatus::kSuccess;
  if (result.verdict == metrics::GraspVerdict::kFailed || result.outcome == "diverged")
    return results::TrialStatus::kFailed;
  return results::TrialStatus::kError;
}

namespace {

nlohmann::ordered_json PoseJson(const metrics::PoseVector& pose) {
  return nlohmann::ordered_json(std::vector<double>(pose.begin(), pose.end()));
}

nlohmann::ordered_json DirectionsJson(const std::vector<metrics::DirectionOutcome>& directions) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const metrics::DirectionOutcome& d : directions) {
    out.push_back({{"direction", {d.direction.x(), d.direction.y(), d.direction.z()}},
                   {"held", d.held},
                   {"translation_mm", 1e3 * d.translation},
                   {"rotation_deg", d.rotation * 180 / M_PI},
                   {"max_translation_mm", 1e3 * d.max_translation},
                   {"max_rotation_deg", d.max_rotation * 180 / M_PI},
                   {"object_end", PoseJson(d.end)},
                   {"object_farthest", PoseJson(d.farthest)},
                   {"object_most_turned", PoseJson(d.most_turned)},
                   {"contact_at_end", d.contact_at_end},
                   {"fingers_at_end", d.fingers_at_end},
                   {"links_at_end", d.links_at_end},
                   {"duration_s", d.duration}});
  }
  return out;
}

}  // namespace

nlohmann::ordered_json MotionJson(const metrics::SuccessProtocol& protocol,
                                  const metrics::SuccessResult& result) {
  return {{"frame", protocol.motion_frame},
          {"object_reference", PoseJson(result.reference)},
          {"start_penetration_mm", 1e3 * result.start_penetration},
          {"squeeze_translation_mm", 1e3 * result.squeeze_translation},
          {"squeeze_rotation_deg", result.squeeze_rotation * 180 / M_PI},
          {"squeeze_max_translation_mm", 1e3 * result.squeeze_max_translation},
          {"squeeze_max_rotation_deg", result.squeeze_max_rotation * 180 / M_PI},
          {"directions", DirectionsJson(result.directions)}};
}

metrics::SuccessResult ScoreBySimulation(const ScoreRequest& request, TrialEnv& env,
                                         results::TrialRecord& record,
                                         nlohmann::ordered_json& details) {
  const TrialSpec& trial = *request.trial;
  const BenchmarkObject& object = *request.object;
  const assets::HandModel& hand = env.hand();
  metrics::GraspToTest grasp;
  grasp.grasp = request.plan->grasp;
  grasp.pregrasp = request.plan->pregrasp;
  grasp.squeeze = request.plan->squeeze;
  grasp.postgrasp = request.plan->postgrasp;
  if (grasp.grasp.q.empty())
    grasp.grasp.q = CloseAtPose(hand, object, trial.scale, trial.task, grasp.grasp.X_WR);
  grasp.contacts_per_piece = !object.piece_labels.empty();
  const SceneEntry scene = env.Scene(object, trial.scale);
  mjData* data = env.Data(scene);
  // [render hook 1/2] the protocol's states for a video (harness/trial_render.h)
  SimulationRecorder recorder(scene.scene->model.get(), env.render().video_fps);
  const bool video = env.rendering() && env.render().video;
  const TrialObserver* observer = env.observer();
  if (video || observer != nullptr) {
    const assets::CompiledScene* compiled = scene.scene.get();
    grasp.on_step = [&recorder, video, observer, compiled](const mjData& d) {
      if (video) recorder.OnStep(d);
      if (observer != nullptr) observer->on_step(*compiled, d);
    };
  }
  const metrics::SuccessResult result =
      metrics::EvaluateSuccess(env.protocol(), *scene.scene, hand, grasp, *scene.distance, data);

  record.status = StatusOf(result);
  record.outcome = result.outcome;
  record.reason = result.reason;
  if (record.status != results::TrialStatus::kError)
    record.metrics["success"] = result.verdict == metrics::GraspVerdict::kHeld ? 1 : 0;
  const assets::ObjectTask* task = object.FindTask(trial.task);
  if (task != nullptr && !object.piece_labels.empty() && !result.contacts_per_piece.empty()) {
    record.metrics["pia"] =
        metrics::PartIdentification(result.contacts_per_piece, object.piece_labels, task->part);
  }
  record.metrics["penetration_max_mm"] = 1e3 * result.penetration_max;
  if (object.support_z) record.metrics["support_penetration_mm"] = 1e3 * result.support_penetration;
  record.metrics["n_contacts"] = result.n_contacts;
  record.metrics["self_collision"] = result.self_collision ? 1 : 0;
  record.timings["sim"] = result.sim_seconds;
  record.timings["mj_step"] = result.step_seconds;
  record.timings["steps"] = static_cast<double>(result.steps);
  details["seed_index"] = trial.seed_index;
  details["scale"] = trial.scale;
  details["contacts_per_link"] = result.contacts_per_link;
  details["contacts_per_piece"] = result.contacts_per_piece;
  details["squeeze_delta"] = result.squeeze_delta;
  details["failed_phase"] = result.failed_phase;
  details["motion"] = MotionJson(env.protocol(), result);
  // [render hook 2/2] views of the trial; a failure is a warning in details
  if (env.rendering()) {
    RenderTrialViews(env.render(),
                     {scene.scene,
                      data,
                      grasp.grasp,
                      TaskPartGeoms(*scene.scene, object.piece_labels, task ? task->part : ""),
                      &recorder,
                      trial.id,
                      env.render_out(),
                      {},
                      object.piece_labels},
                     details);
  }
  return result;
}

std::string CategoryOfCode(const std::string& code) {
  const size_t underscore = code.find('_');
  return underscore == std::string::npos ? code : code.substr(underscore + 1);
}

DemoModel RealObjectModel(const BenchmarkObject& object) {
  DemoModel model;
  model.object.code = object.code;
  model.object.category = object.category.empty() ? CategoryOfCode(object.code) : object.category;
  model.object.pieces = object.pieces;
  model.object.piece_labels = object.piece_labels;
  model.object.tasks = object.tasks;
  for (const std::string& label : object.piece_labels)
    if (std::find(model.object.parts.begin(), model.object.parts.end(), label) ==
        model.object.parts.end())
      model.object.parts.push_back(label);
  return model;
}

}  // namespace gd::harness

// The `manipulation` benchmark: the mini suite's post-grasp tasks (pull a
// tissue, open a pot, take a flower, pick up a bottle: benchmarks/mini/),
// one trial per task, scored per stage by the "postgrasp" protocol:
// generation (the method gave a plan with a post-grasp motion), grasp (held
// once the wrist has travelled the protocol's grasp_check_distance) and
// manipulation (the task's goal on the object's state at the end).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "harness/benchmarks/simulated_grasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

// The goal's terms at the object's end pose, each as a figure and whether it holds.
struct GoalCheck {
  std::vector<std::string> missed;  // the terms that do not hold; empty: reached
  std::map<std::string, double> metrics;
};

GoalCheck CheckGoal(const benchmarks::ManipulationTask& task,
                    const metrics::PostgraspOutcome& end) {
  GoalCheck check;
  const Eigen::Vector3d p = end.X_WO_end.translation();
  check.metrics["rise_mm"] = 1e3 * p.z();
  check.metrics["aside_mm"] = 1e3 * std::hypot(p.x(), p.y());
  if (task.goal_rise > 0 && p.z() < task.goal_rise) {
    check.missed.push_back(
        fmt::format("rose {:.0f} mm of {:.0f}", 1e3 * p.z(), 1e3 * task.goal_rise));
  }
  if (task.goal_aside > 0 && std::hypot(p.x(), p.y()) < task.goal_aside) {
    check.missed.push_back(fmt::format("moved {:.0f} mm aside of {:.0f}",
                                       1e3 * std::hypot(p.x(), p.y()), 1e3 * task.goal_aside));
  }
  if (task.goal_clear_z) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const assets::TriangleMesh& piece : task.object.pieces)
      lowest = std::min(lowest, (end.X_WO_end * piece.vertices).row(2).minCoeff());
    check.metrics["clearance_mm"] = 1e3 * (lowest - *task.goal_clear_z);
    if (lowest < *task.goal_clear_z) {
      check.missed.push_back(fmt::format("its lowest point {:.0f} mm below the clearance height",
                                         1e3 * (*task.goal_clear_z - lowest)));
    }
  }
  if (task.goal_held && !end.contact_at_end) {
    check.missed.push_back("no longer in the hand");
  }
  return check;
}

// The table as a 1 m square slab 2 cm thick under z = support_z.
assets::TriangleMesh TableSlab(double support_z) {
  assets::TriangleMesh slab;
  slab.vertices.resize(3, 8);
  for (int v = 0; v < 8; ++v)
    slab.vertices.col(v) = Eigen::Vector3d((v & 1) ? 0.5 : -0.5, (v & 2) ? 0.5 : -0.5,
                                           support_z - ((v & 4) ? 0.0 : 0.02));
  slab.faces.resize(3, 12);
  slab.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 3, 7, 4, 6, 5, 7,            //
      3, 1, 7, 6, 5, 4, 7, 6, 6, 2, 7, 3;
  return slab;
}

class ManipulationBenchmark : public Benchmark {
 public:
  explicit ManipulationBenchmark(const BenchmarkSpec& spec)
      : Benchmark(spec), tasks_(benchmarks::BuildManipulationTasks()) {}

  std::vector<TrialUnit> Units(UnitKind kind) const override {
    std::vector<TrialUnit> units;
    if (kind != UnitKind::kTask) return units;
    for (const benchmarks::ManipulationTask& t : tasks_) {
      const std::string& code = t.object.code;
      if (!spec().objects.empty() &&
          std::find(spec().objects.begin(), spec().objects.end(), code) == spec().objects.end())
        continue;
      for (const benchmarks::MiniTask& task : t.object.tasks)
        units.push_back({code, -1, task.task, 1});
    }
    return units;
  }

  BenchmarkObject LoadObject(const std::string& code) const override {
    const benchmarks::ManipulationTask& t = Find(code);
    BenchmarkObject object;
    object.code = code;
    object.category = t.object.category;
    object.pieces = t.object.pieces;
    object.piece_labels = t.object.piece_labels;
    object.tasks = t.object.tasks;
    object.mass_kg = t.object.mass_kg;
    object.demo_model = DemoModel{t.object, Eigen::Vector3d::Zero(), t.motion_W, t.fixtures};
    object.demo_model->obstacles_W.push_back(TableSlab(t.support_z));
    object.support_z = t.support_z;
    object.fixtures = t.fixtures;
    object.slide = t.slide;
    return object;
  }

  void Score(const ScoreRequest& request, TrialEnv& env, results::TrialRecord& record,
             nlohmann::ordered_json& details) const override {
    if (env.protocol().test_motion != "postgrasp") {
      throw InputError(fmt::format(
          "benchmark '{}': manipulation tasks need a protocol with test_motion postgrasp (the "
          "\"postgrasp\" preset), found '{}' of protocol '{}'",
          spec().name, env.protocol().test_motion, env.protocol().name));
    }
    const benchmarks::ManipulationTask& task = Find(request.object->code);
    const bool has_motion = !request.plan->postgrasp.empty();
    const metrics::SuccessResult result = ScoreBySimulation(request, env, record, details);
    if (record.status == results::TrialStatus::kError) return;
    record.metrics["stage_generation"] = has_motion ? 1 : 0;
    const bool grasped = result.postgrasp && result.postgrasp->grasp_held;
    record.metrics["stage_grasp"] = grasped ? 1 : 0;
    GoalCheck goal;
    if (result.postgrasp) {
      goal = CheckGoal(task, *result.postgrasp);
      for (const auto& [name, value] : goal.metrics) record.metrics[name] = value;
      record.metrics["path_length_mm"] = 1e3 * result.postgrasp->path_length;
      const Eigen::Quaterniond q(result.postgrasp->X_WO_end.linear());
      const Eigen::Vector3d p = result.postgrasp->X_WO_end.translation();
      details["postgrasp"] = {{"waypoints", result.postgrasp->waypoints},
                              {"path_length", result.postgrasp->path_length},
                              {"check_travel", result.postgrasp->check_travel},
                              {"grasp", result.postgrasp->grasp_reason},
                              {"object_end_W", {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}},
                              {"contact_at_end", result.postgrasp->contact_at_end},
                              {"fingers_at_end", result.postgrasp->fingers_at_end},
                              {"goal", task.goal_text},
                              {"goal_missed", goal.missed}};
    }
    const bool manipulated = has_motion && grasped && goal.missed.empty();
    record.metrics["stage_manipulation"] = manipulated ? 1 : 0;
    record.metrics["success"] = manipulated ? 1 : 0;
    record.status = manipulated ? results::TrialStatus::kSuccess : results::TrialStatus::kFailed;
    if (manipulated) {
      record.outcome = "manipulated";
      record.reason = fmt::format("{}: reached", task.goal_text);
    } else if (!has_motion) {
      record.outcome = "no_motion";
      record.reason = "generation: the plan has no motion after the grasp";
    } else if (!grasped) {
      record.reason = "grasp: " + record.reason;  // the protocol's outcome and reason
    } else {
      record.outcome = "goal_missed";
      record.reason = fmt::format("manipulation: {} not reached: {}", task.goal_text,
                                  fmt::join(goal.missed, "; "));
    }
  }

 private:
  const benchmarks::ManipulationTask& Find(const std::string& code) const {
    for (const benchmarks::ManipulationTask& t : tasks_)
      if (t.object.code == code) return t;
    throw InputError(fmt::format("manipulation benchmark: no object '{}'", code));
  }

  std::vector<benchmarks::ManipulationTask> tasks_;
};

const bool kRegistered = RegisterBenchmarkKind(
    {"manipulation",
     "post-grasp manipulation: pull a tissue, open a pot, take a flower from a vase, pick up a "
     "bottle; scored per stage (generation, grasp, manipulation) in simulation",
     {UnitKind::kTask},
     kOracleObject | kObservation,
     /*needs_root=*/false,
     nullptr,
     nullptr,
     [](const BenchmarkSpec& spec) {
       return std::make_unique<const ManipulationBenchmark>(spec);
     }});

}  // namespace
}  // namespace gd::harness

#pragma once

// What the benchmark kinds with meshes share: closing a pose-only plan, the
// success protocol's simulation with its diagnostics, and the synthetic
// demonstrator's model of a real object.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/benchmark.h"
#include "metrics/success_protocol.h"

namespace gd::harness {

// The joints of a plan that gives only a pose: the open hand closed at X_WR
// until it touches the object at `scale` (harness/planning/heuristic_grasp.h
// CloseHandAt), the thumb aiming at the task's part (the whole object when
// it has no labels or no task).
std::vector<double> CloseAtPose(const assets::HandModel& hand, const BenchmarkObject& object,
                                double scale, const std::string& task,
                                const Eigen::Isometry3d& X_WR);

// The object's motion in the protocol's motion frame for a trial's details:
// the reference pose (at the grasp as given), the squeeze's displacement and
// each test direction's outcome (largest and final motion, the poses where
// they were reached, what touched at the end). Poses are [x, y, z, qw, qx,
// qy, qz], m.
nlohmann::ordered_json MotionJson(const metrics::SuccessProtocol& protocol,
                                  const metrics::SuccessResult& result);

// A simulated grasp's status: held or failed, a diverged simulation counting
// as a failure of the grasp (deeply penetrating plans cause most), anything
// else that stopped the simulation (a full buffer, a timeout) an error.
results::TrialStatus StatusOf(const metrics::SuccessResult& result);

// Scores a plan by simulating the trial's protocol on the object at the
// trial's scale: success is the verdict, PIA from the (hand geom, piece)
// contacts at the grasp where the object has part labels and the trial a
// task; penetration, contacts and timings as metrics; the per-direction
// outcomes in the details; views when the suite renders. The plan's
// post-grasp waypoints go to the protocol (its "postgrasp" test follows
// them); the trial's observer sees every step. Returns the protocol's result.
metrics::SuccessResult ScoreBySimulation(const ScoreRequest& request, TrialEnv& env,
                                         results::TrialRecord& record,
                                         nlohmann::ordered_json& details);

// A real object's model for the synthetic demonstrator: its own pieces,
// part labels and tasks, in its own frame (p_WM = 0); the category is its
// code without the catalogue number ("124_paint_roller" → "paint_roller").
DemoModel RealObjectModel(const BenchmarkObject& object);
std::string CategoryOfCode(const std::string& code);

}  // namespace gd::harness

#pragma once

// Successful rollouts of a task as training data for a policy (Diffusion
// Policy, robomimic): `gdbench export` (docs/manipulation.md). Each trial of
// the task runs as in a run, watched step by step; the successful ones are
// written as robomimic-style demonstrations (results/robomimic.h), the rest
// are counted and dropped.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "harness/suite.h"

namespace gd::harness {

struct PolicyExportOptions {
  std::string task;        // the benchmark's task ("pull_tissue")
  std::string hand;        // the suite's hand name
  int method_index = 0;    // which of the suite's methods plans
  int rollouts = 50;       // successful rollouts to write
  int max_trials = 0;      // trials to try at most (seeds 0, 1, ...); 0: 4 × rollouts
  int image_size = 84;     // px, the square camera image (robomimic's own datasets: 84)
  double fovy_deg = 45;    // the camera's vertical field of view
  bool depth = false;      // also a metric depth image per sample
  double control_hz = 20;  // samples per simulated second
  std::filesystem::path out;
  // Called after each trial: (successful rollouts so far, trials tried, the trial's outcome).
  std::function<void(int written, int tried, const std::string& outcome)> on_trial;
};

struct PolicyExportReport {
  int written = 0;      // demonstrations in the file
  int tried = 0;        // trials run
  int64_t samples = 0;  // over all demonstrations
  double seconds = 0;   // wall time, trials and writing
  uintmax_t bytes = 0;  // the file's size
};

// Runs the trials of `options.task` for the hand and method in seed order
// until `rollouts` succeeded or `max_trials` ran, and writes the successes to
// `options.out`. Per sample (every 1 / control_hz s of simulated time, from
// the approach to the end of the post-grasp hold):
//   obs/agentview_image     H×W×3 uint8   a fixed camera looking at the scene
//   obs/agentview_depth     H×W×1 float32 metres along the camera's axis (--depth)
//   obs/robot0_eef_pos      3    the hand root's position in W (m)
//   obs/robot0_eef_quat     4    its orientation (w, x, y, z)
//   obs/robot0_joint_pos    J    the hand's joints (rad or m), HandModel::joints order
//   actions                 7+A  the commanded root pose (mocap: x, y, z, qw, qx, qy, qz)
//                                then the actuated joints' position targets
//   states                  nq+nv  MuJoCo's qpos then qvel
//   rewards, dones          1 and 1 at the last sample, else 0
// Throws gd::InputError for an unknown task, hand or method, or no trial to
// run; results::ResultsError when the file cannot be written.
PolicyExportReport ExportRollouts(const Suite& suite, const PolicyExportOptions& options);

}  // namespace gd::harness

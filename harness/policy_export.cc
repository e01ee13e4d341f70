#include "harness/policy_export.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "assets/error.h"
#include "assets/mujoco_util.h"
#include "harness/runner.h"
#include "render/mujoco_renderer.h"
#include "render/raycast.h"
#include "results/robomimic.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using results::Hdf5Array;

// One rollout's samples, recorded from the protocol's steps.
class RolloutRecorder {
 public:
  RolloutRecorder(const PolicyExportOptions& options) : options_(options) {}

  void OnStep(const assets::CompiledScene& scene, const mjData& d) {
    const mjModel* m = scene.model.get();
    if (scene_ != &scene) Start(scene);
    if (steps_++ % every_ != 0) return;
    const assets::SceneLayout& L = scene.layout;
    // Poses for the camera: the state the step reached (xpos still lag a step).
    std::copy(d.qpos, d.qpos + m->nq, scratch_->qpos);
    std::copy(d.mocap_pos, d.mocap_pos + 3 * m->nmocap, scratch_->mocap_pos);
    std::copy(d.mocap_quat, d.mocap_quat + 4 * m->nmocap, scratch_->mocap_quat);
    mj_kinematics(m, scratch_.get());
    const render::RaycastImage image = renderer_->Render(scratch_.get(), camera_, nullptr);
    rgb_.insert(rgb_.end(), image.rgb.begin(), image.rgb.end());
    if (options_.depth) depth_.insert(depth_.end(), image.depth.begin(), image.depth.end());
    const mjtNum* p = scratch_->xpos + 3 * L.hand_root_body;
    const mjtNum* q = scratch_->xquat + 4 * L.hand_root_body;
    eef_pos_.insert(eef_pos_.end(), p, p + 3);
    eef_quat_.insert(eef_quat_.end(), q, q + 4);
    for (int adr : L.hand_joint_qpos) joints_.push_back(d.qpos[adr]);
    const mjtNum* mp = d.mocap_pos + 3 * L.hand_mocap;
    const mjtNum* mq = d.mocap_quat + 4 * L.hand_mocap;
    actions_.insert(actions_.end(), mp, mp + 3);
    actions_.insert(actions_.end(), mq, mq + 4);
    for (int a : L.hand_actuator)
      if (a >= 0) actions_.push_back(d.ctrl[a]);
    states_.insert(states_.end(), d.qpos, d.qpos + m->nq);
    states_.insert(states_.end(), d.qvel, d.qvel + m->nv);
    ++samples_;
  }

  int samples() const { return samples_; }
  const render::RigCamera& camera() const { return camera_; }

  // The rollout as a demonstration: next_obs is obs one sample on (the last
  // repeated), the reward and done 1 at the end of a successful rollout.
  results::RobomimicDemo Demo() const {
    const size_t n = samples_;
    const size_t s = options_.image_size;
    results::RobomimicDemo demo;
    auto add = [&](const std::string& key, Hdf5Array array) {
      Hdf5Array next = array;
      const size_t row = array.bytes.size() / n;
      std::copy(array.bytes.begin() + row, array.bytes.end(), next.bytes.begin());
      demo.obs[key] = std::move(array);
      demo.next_obs[key] = std::move(next);
    };
    add("agentview_image", Hdf5Array::Uint8({n, s, s, 3}, rgb_));
    if (options_.depth) add("agentview_depth", Hdf5Array::Float32({n, s, s, 1}, depth_));
    add("robot0_eef_pos", Hdf5Array::Float64({n, 3}, eef_pos_));
    add("robot0_eef_quat", Hdf5Array::Float64({n, 4}, eef_quat_));
    add("robot0_joint_pos", Hdf5Array::Float64({n, joints_.size() / n}, joints_));
    demo.actions = Hdf5Array::Float64({n, actions_.size() / n}, actions_);
    demo.states = Hdf5Array::Float64({n, states_.size() / n}, states_);
    std::vector<double> rewards(n, 0.0);
    std::vector<int64_t> dones(n, 0);
    rewards.back() = 1;
    dones.back() = 1;
    demo.rewards = Hdf5Array::Float64({n}, rewards);
    demo.dones = Hdf5Array::Int64({n}, dones);
    return demo;
  }

 private:
  // The first step of a scene: its renderer, and a camera fixed for the
  // rollout, looking at the object and its fixtures from the front-left, above.
  void Start(const assets::CompiledScene& scene) {
    const mjModel* m = scene.model.get();
    scene_ = &scene;
    every_ =
        std::max(1, static_cast<int>(std::lround(1 / (options_.control_hz * m->opt.timestep))));
    scratch_.reset(mj_makeData(m));
    mj_kinematics(m, scratch_.get());
    render::MujocoRenderOptions render_options;
    render_options.width = render_options.height = options_.image_size;
    render_options.segmentation = false;
    renderer_ = std::make_unique<render::MujocoRenderer>(m, render_options);
    std::vector<int> geoms = scene.layout.object_geoms;
    geoms.insert(geoms.end(), scene.layout.fixture_geoms.begin(), scene.layout.fixture_geoms.end());
    const auto [centre, radius] = render::BoundingBall(m, scratch_.get(), geoms);
    camera_ = render::OrbitRig(centre, std::max(radius, 0.1), {"iso"},
                               render::CenteredIntrinsics(options_.image_size, options_.image_size,
                                                          options_.fovy_deg),
                               2.5)
                  .front();
  }

  const PolicyExportOptions& options_;
  const assets::CompiledScene* scene_ = nullptr;
  int every_ = 1, steps_ = 0, samples_ = 0;
  assets::DataPtr scratch_;
  std::unique_ptr<render::MujocoRenderer> renderer_;
  render::RigCamera camera_;
  std::vector<uint8_t> rgb_;
  std::vector<float> depth_;
  std::vector<double> eef_pos_, eef_quat_, joints_, actions_, states_;
};

nlohmann::json Matrix(const Eigen::Isometry3d& X) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back({X.matrix()(r, 0), X.matrix()(r, 1), X.matrix()(r, 2), X.matrix()(r, 3)});
  return rows;
}

}  // namespace

PolicyExportReport ExportRollouts(const Suite& suite, const PolicyExportOptions& options) {
  const Clock::time_point start = Clock::now();
  if (options.rollouts < 1) throw InputError("export: --rollouts must be at least 1");
  if (!(options.control_hz > 0)) throw InputError("export: --control-hz must be positive");
  if (options.image_size < 8 || options.image_size > 1024)
    throw InputError(
        fmt::format("export: --image-size must be in 8..1024, found {}", options.image_size));
  if (options.method_index < 0 || options.method_index >= static_cast<int>(suite.methods.size()))
    throw InputError(fmt::format("export: the suite has {} methods, found --method {}",
                                 suite.methods.size(), options.method_index));
  int hand = -1;
  for (size_t h = 0; h < suite.hands.size(); ++h)
    if (suite.hands[h].name == options.hand) hand = static_cast<int>(h);
  if (hand < 0) throw InputError(fmt::format("export: the suite has no hand '{}'", options.hand));
  Suite seeded = suite;
  seeded.seeds = options.max_trials > 0 ? options.max_trials : 4 * options.rollouts;
  std::vector<TrialSpec> trials;
  for (const TrialSpec& t : ExpandTrials(seeded))
    if (t.task == options.task && t.hand == hand && t.method == options.method_index)
      trials.push_back(t);
  if (trials.empty())
    throw InputError(fmt::format("export: no trial of task '{}' for hand '{}' and method {} in {}",
                                 options.task, options.hand, options.method_index,
                                 suite.source.string()));
  std::stable_sort(trials.begin(), trials.end(), [](const TrialSpec& a, const TrialSpec& b) {
    return a.seed_index < b.seed_index;
  });

  const MethodSpec& method = suite.methods[options.method_index];
  const metrics::SuccessProtocol& protocol = suite.ProtocolOf(trials.front().benchmark);
  const assets::CameraIntrinsics k =
      render::CenteredIntrinsics(options.image_size, options.image_size, options.fovy_deg);
  const nlohmann::json camera = {
      {"name", "agentview"}, {"width", k.width},
      {"height", k.height},  {"fx", k.fx},
      {"fy", k.fy},          {"cx", k.cx},
      {"cy", k.cy},          {"convention", "OpenCV: x right, y down, z forward"}};
  // robomimic has no environment class for the harness (type 0 is none of
  // its robosuite 1, gym 2, ig_momart 3): its data loaders read the file, its
  // env factory would not.
  const nlohmann::json env_args = {
      {"env_name", fmt::format("gdbench/{}/{}", options.task, options.hand)},
      {"type", 0},
      {"env_kwargs",
       {{"suite", suite.source.string()},
        {"task", options.task},
        {"hand", options.hand},
        {"method", method.name},
        {"variant", method.variant},
        {"protocol", protocol.name},
        {"protocol_version", protocol.version},
        {"timestep", protocol.timestep},
        {"control_hz", options.control_hz},
        {"camera", camera},
        {"actions", "mocap root pose (x y z qw qx qy qz, W) then the actuated joints' targets"},
        {"states", "MuJoCo qpos then qvel"}}}};
  results::RobomimicWriter writer(options.out, env_args, {{"camera", camera.dump()}});
  PolicyExportReport report;
  for (const TrialSpec& trial : trials) {
    if (report.written >= options.rollouts) break;
    RolloutRecorder recorder(options);
    const TrialObserver observer{[&recorder](const assets::CompiledScene& scene, const mjData& d) {
      recorder.OnStep(scene, d);
    }};
    const results::TrialRecord record = RunOneTrial(seeded, trial, &observer);
    ++report.tried;
    if (record.status == results::TrialStatus::kSuccess && recorder.samples() > 1) {
      results::RobomimicDemo demo = recorder.Demo();
      demo.attributes = {{"trial_id", trial.id},
                         {"object", trial.object},
                         {"seed_index", trial.seed_index},
                         {"demos", record.demos},
                         {"camera_X_WC", Matrix(recorder.camera().X_WC).dump()}};
      writer.AddDemo(demo);
      ++report.written;
      report.samples += recorder.samples();
    }
    if (options.on_trial) options.on_trial(report.written, report.tried, record.outcome);
  }
  std::vector<std::string> names;
  for (int i = 0; i < report.written; ++i) names.push_back(fmt::format("demo_{}", i));
  writer.Finish({{"train", names}});
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.bytes = fs::file_size(options.out);
  return report;
}

}  // namespace gd::harness

// GraspDreamer's per-frame stages on the mini suite's synthetic demonstrations:
//  - BM_RetargetFrame: one warm-started SLSQP retargeting frame (stage 4) for
//    Allegro and Shadow, cycling through a 120-frame demonstration of the mug
//    (drink) in order, so each frame starts from the one before, as in a
//    run. Counters: frames_per_second (target >= 5000 per core) and
//    loss_over_reference, the mean over frames of the warm-started final loss
//    over a long reference solve's from the same start (target <= 1.01).
//  - BM_HandTrajectoryFrame: one hand-trajectory-optimisation frame (stage 2)
//    on a rendered scale-drift frame.
//  - BM_ContactRefinement: stage 5 on the retargeted grasp frame.

#include <benchmark/benchmark.h>

#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "retarget/pipeline.h"

namespace {

using gd::retarget::HandKeypoints;

const gd::benchmarks::MiniObject& Mug() {
  static const gd::benchmarks::MiniObject mug = gd::benchmarks::BuildMiniObjects().front();
  return mug;
}

gd::benchmarks::synthetic::SyntheticDemo MakeDemo(const std::string& profile, int frames,
                                                  bool render) {
  gd::benchmarks::synthetic::SyntheticDemoOptions options;
  options.num_frames = frames;
  options.grasp_frame = frames * 2 / 3;
  options.render = render;
  options.corruption = {profile, 1.0};
  return gd::benchmarks::synthetic::MakeSyntheticDemo(Mug(), Mug().tasks.front(), options);
}

std::vector<HandKeypoints> KeypointsInObject(const gd::assets::DemoBundle& bundle) {
  std::vector<HandKeypoints> out;
  const Eigen::Isometry3d X_OC = bundle.frames[0].X_CO->inverse();
  for (const gd::assets::DemoFrame& f : bundle.frames) {
    HandKeypoints k;
    for (int i = 0; i < 21; ++i) k[i] = X_OC * f.keypoints_C[i];
    out.push_back(k);
  }
  return out;
}

void BM_RetargetFrame(benchmark::State& state, const std::string& hand_name) {
  const gd::assets::HandModel hand = gd::assets::LoadHand(hand_name);
  const std::vector<HandKeypoints> frames = KeypointsInObject(MakeDemo("clean", 120, false).bundle);
  gd::retarget::RetargetSetup setup =
      gd::retarget::MakeRetargetSetup(hand, gd::retarget::InferFingerMapping(hand),
                                      gd::retarget::GraspType::kPrismatic3Finger, true);
  std::vector<std::vector<Eigen::Vector3d>> human;
  for (const HandKeypoints& k : frames) human.push_back(gd::retarget::HumanVectors(setup, k, true));
  const gd::retarget::RetargetOptions options;
  gd::retarget::RetargetOptions reference = options;
  reference.ftol_abs = 1e-14;
  reference.max_evaluations = 5000;
  std::vector<double> q = hand.OpenJoints();
  const double scale = 1.2;
  size_t t = 0;
  double ratio_sum = 0;
  int ratios = 0;
  int evaluations = 0;
  for (auto _ : state) {
    const gd::retarget::RetargetFrameResult r =
        setup.retargeter->Solve(human[t], setup.weights, q, scale, options);
    evaluations += r.evaluations;
    state.PauseTiming();
    const gd::retarget::RetargetFrameResult long_solve =
        setup.retargeter->Solve(human[t], setup.weights, q, scale, reference);
    ratio_sum += r.loss / long_solve.loss;
    ++ratios;
    q = r.q;
    t = (t + 1) % human.size();
    if (t == 0) q = hand.OpenJoints();
    state.ResumeTiming();
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["loss_over_reference"] = ratio_sum / ratios;
  state.counters["evaluations"] = static_cast<double>(evaluations) / state.iterations();
}
BENCHMARK_CAPTURE(BM_RetargetFrame, allegro, std::string("allegro"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_RetargetFrame, shadow, std::string("shadow"))->Unit(benchmark::kMicrosecond);

void BM_HandTrajectoryFrame(benchmark::State& state) {
  const gd::benchmarks::synthetic::SyntheticDemo demo = MakeDemo("scale-drift", 24, true);
  const int t = demo.bundle.grasp_frame;
  const gd::render::RaycastImage& image = demo.images[t];
  const gd::retarget::DepthImage depth{image.width, image.height, image.depth};
  gd::retarget::MaskImage mask{image.width, image.height, std::vector<uint8_t>(image.label.size())};
  for (size_t i = 0; i < image.label.size(); ++i)
    mask.in[i] = image.label[i] == gd::benchmarks::synthetic::kSyntheticHandLabel;
  HandKeypoints k;
  for (int i = 0; i < 21; ++i) k[i] = demo.bundle.frames[t].keypoints_C[i];
  gd::retarget::HandFrameCorrection c;
  for (auto _ : state) c = gd::retarget::OptimiseHandFrame({}, demo.bundle.camera, k, depth, mask);
  state.counters["relative_scale_error"] = std::abs(c.scale * demo.truth.hand_scale[t] - 1);
  state.counters["icp_rms_after_mm"] = 1e3 * c.icp_rms_after;
  state.counters["depth_rms_after_mm"] = 1e3 * c.depth_rms_after;
  state.counters["objective_after"] = c.objective_after;
  state.counters["evaluations"] = c.evaluations;
}
BENCHMARK(BM_HandTrajectoryFrame)->Unit(benchmark::kMillisecond);

void BM_ContactRefinement(benchmark::State& state) {
  const gd::assets::HandModel hand = gd::assets::LoadHand("allegro");
  const gd::benchmarks::synthetic::SyntheticDemo demo = MakeDemo("clean", 24, false);
  // The demonstration's camera as the observation's (the object at W's
  // origin); without images the pipeline registers nothing and plans on the
  // mesh (the oracle variant), which is all this needs of it.
  gd::assets::Observation observation;
  observation.camera = demo.bundle.camera;
  observation.X_WC = demo.truth.X_OC;
  const size_t pixels = static_cast<size_t>(observation.camera.width) * observation.camera.height;
  observation.depth.assign(pixels, 0);
  observation.object_mask.assign(pixels, 0);
  gd::retarget::PipelineInput input;
  input.bundle = &demo.bundle;
  input.observation = &observation;
  input.task = Mug().tasks.front().task;
  input.part = Mug().tasks.front().part;
  input.object_category = Mug().category;
  const gd::retarget::PipelineOracle oracle{Mug().pieces, Mug().piece_labels};
  gd::retarget::PipelineOptions options;
  options.contact = false;
  options.object_geometry = "mesh";
  options.part_source = "oracle";
  const gd::retarget::PipelineResult plan =
      gd::retarget::RunGraspDreamer(options, hand, input, &oracle);
  const HandKeypoints k = KeypointsInObject(demo.bundle)[demo.bundle.grasp_frame];
  gd::retarget::HandKinematics kinematics(hand);
  gd::retarget::PenetrationQuery penetration(hand, oracle.pieces_W);
  const gd::retarget::ConvexObject object(oracle.pieces_W, oracle.piece_labels);
  std::vector<gd::retarget::ContactTarget> targets;
  const gd::retarget::FingerMapping mapping = gd::retarget::InferFingerMapping(hand);
  for (int d = 0; d < 4; ++d)
    targets.push_back({kinematics.Fingertip(mapping.fingertip[d]),
                       object.ClosestOnPart(k[4 * d + 4], input.part)});
  gd::retarget::ContactRefinementResult r;
  for (auto _ : state)
    r = gd::retarget::RefineContacts({}, kinematics, penetration, plan.grasp.X_WR, plan.grasp.q,
                                     targets);
  double after = 0;
  for (double d : r.distance_after) after += d / r.distance_after.size();
  state.counters["mean_distance_after_mm"] = 1e3 * after;
  state.counters["penetration_after_mm"] = 1e3 * r.penetration_after;
  state.counters["objective_after"] = r.objective_after;
  state.counters["evaluations"] = r.evaluations;
  state.counters["targets"] = static_cast<double>(targets.size());
}
BENCHMARK(BM_ContactRefinement)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

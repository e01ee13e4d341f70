#include "benchmarks/synthetic/synthetic_demo.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "assets/error.h"
#include "benchmarks/mini/portable_random.h"
#include "benchmarks/synthetic/synthetic_hand.h"

namespace gd::benchmarks::synthetic {
namespace {

const Eigen::Vector3d kSkin{0.87, 0.68, 0.56};
const Eigen::Vector3d kPartColours[] = {{0.35, 0.55, 0.85}, {0.9, 0.55, 0.2}, {0.4, 0.75, 0.4}};

render::RaycastImage RenderFrame(const MiniObject& object, const SyntheticHand& hand,
                                 const TrajectoryFrame& frame,
                                 const assets::CameraIntrinsics& camera,
                                 const Eigen::Isometry3d& X_OC) {
  std::vector<render::RaycastSurface> surfaces;
  for (size_t i = 0; i < object.pieces.size(); ++i) {
    render::RaycastSurface surface;
    surface.mesh_W = object.pieces[i];
    surface.mesh_W.vertices = frame.X_OM * object.pieces[i].vertices;
    const auto part = std::find(object.parts.begin(), object.parts.end(), object.piece_labels[i]);
    const int index = static_cast<int>(part - object.parts.begin());
    surface.rgb = kPartColours[index % std::size(kPartColours)];
    surface.label = 1 + index;
    surfaces.push_back(std::move(surface));
  }
  for (const Capsule& capsule : hand.Pose(frame.X_OW, frame.q).capsules) {
    render::RaycastSurface surface;
    surface.mesh_W = assets::CapsuleMesh(capsule.p_start, capsule.p_end, capsule.radius, 12);
    surface.rgb = kSkin;
    surface.label = kSyntheticHandLabel;
    surfaces.push_back(std::move(surface));
  }
  return render::RaycastScene(std::move(surfaces)).Render(camera, X_OC);
}

}  // namespace

std::vector<std::string> CorruptionProfileNames() {
  return {"clean",        "scale-drift",   "noisy",          "depth-affine",
          "single-frame", "hallucinating", "generator-drift"};
}

SyntheticDemo MakeSyntheticDemo(const MiniObject& object, const MiniTask& task,
                                const SyntheticDemoOptions& options) {
  const CorruptionProfile& corruption = options.corruption;
  const std::vector<std::string> names = CorruptionProfileNames();
  if (std::find(names.begin(), names.end(), corruption.name) == names.end()) {
    throw InputError(fmt::format("unknown corruption profile '{}' (known: {})", corruption.name,
                                 fmt::join(names, ", ")));
  }
  if (!(corruption.strength >= 0)) {
    throw InputError(
        fmt::format("corruption strength: expected >= 0, found {}", corruption.strength));
  }
  PortableRandom draws(options.seed * 0x9E3779B97F4A7C15ull + 0x5eed);
  SyntheticDemo demo;
  SyntheticDemoTruth& truth = demo.truth;

  truth.grasped_part = task.part;
  if (corruption.name == "hallucinating" && draws.Uniform() < corruption.strength) {
    std::vector<std::string> others;
    for (const std::string& part : object.parts)
      if (part != task.part) others.push_back(part);
    if (!others.empty()) {
      truth.grasped_part = others[static_cast<size_t>(draws.Uniform() * others.size())];
      truth.hallucinated = true;
    }
  }
  const SyntheticHand hand;
  GraspOptions grasp_options;
  grasp_options.seed = options.seed;
  const SyntheticGrasp grasp = SynthesizeGrasp(
      hand, {object.pieces, object.piece_labels, task.task, truth.grasped_part}, grasp_options);
  truth.grasp_type = grasp.type;
  truth.grasp_status = grasp.reason.empty()
                           ? std::string(ToString(grasp.status))
                           : fmt::format("{}: {}", ToString(grasp.status), grasp.reason);
  TrajectoryOptions trajectory_options;
  trajectory_options.num_frames = options.num_frames;
  trajectory_options.grasp_frame = options.grasp_frame;
  trajectory_options.lift_height = options.lift_height;
  const SyntheticTrajectory trajectory = MakeTrajectory(hand, grasp, trajectory_options);

  Eigen::AlignedBox3d box;
  for (const assets::TriangleMesh& piece : object.pieces) box.extend(piece.Bounds());
  truth.X_OC =
      options.X_OC
          ? *options.X_OC
          : render::CameraLookingAt(
                box.center() + options.camera_distance * options.view_direction_O.normalized(),
                box.center());
  if (corruption.name == "generator-drift") {
    Eigen::Vector3d direction(draws.Normal(), draws.Normal(), draws.Normal());
    Eigen::Vector3d axis(draws.Normal(), draws.Normal(), draws.Normal());
    const double sign = draws.Uniform() < 0.5 ? -1 : 1;
    const Eigen::Vector3d centre_C = truth.X_OC.inverse() * box.center();
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3 * M_PI / 180 * corruption.strength, axis.normalized())
            .toRotationMatrix();
    truth.X_drift.linear() = R;
    truth.X_drift.translation() =
        centre_C - R * centre_C + 0.005 * corruption.strength * direction.normalized();
    truth.drift_scale = 1 + sign * 0.03 * corruption.strength;
  }
  // The video's camera sees the drifted scene: moving the scene by X_drift is
  // moving the camera by its inverse. Its scale is applied to depth and 3-D below.
  const Eigen::Isometry3d X_OC_video = truth.X_OC * truth.X_drift.inverse();
  const Eigen::Isometry3d X_CO_rest = X_OC_video.inverse();

  assets::DemoBundle& bundle = demo.bundle;
  bundle.instruction = task.instruction;
  bundle.task = task.task;
  bundle.object = object.code;
  bundle.part = task.part;
  bundle.generator = "synthetic";
  bundle.prompt = fmt::format("synthetic demonstration (no video model): {}", task.instruction);
  bundle.camera = {options.width, options.height,      options.focal,
                   options.focal, options.width / 2.0, options.height / 2.0};
  bundle.frame_count = static_cast<int>(trajectory.frames.size());
  bundle.grasp_frame = trajectory.grasp_frame;
  bundle.depth_units = "millimetres";
  bundle.has_rgb = bundle.has_depth = bundle.has_hand_mask = bundle.has_object_mask =
      options.render;
  bundle.notes = fmt::format("synthetic, corruption {} (strength {:g}), seed {}", corruption.name,
                             corruption.strength, options.seed);
  for (const TrajectoryFrame& f : trajectory.frames) {
    assets::DemoFrame frame;
    frame.X_CW = X_CO_rest * f.X_OW;
    for (int k = 0; k < kNumKeypoints; ++k) frame.keypoints_C[k] = X_CO_rest * f.keypoints_O[k];
    frame.X_CO = X_CO_rest * f.X_OM;
    bundle.frames.push_back(frame);
    if (options.render)
      demo.images.push_back(RenderFrame(object, hand, f, bundle.camera, X_OC_video));
  }

  truth.hand_scale.assign(bundle.frames.size(), 1.0);
  const double strength = corruption.strength;
  if (corruption.name == "scale-drift") {
    const double last = std::max(1, bundle.frame_count - 1);
    for (int t = 0; t < bundle.frame_count; ++t) {
      const double s = 1 + strength * (0.5 + 0.5 * t / last);
      truth.hand_scale[t] = s;
      assets::DemoFrame& frame = bundle.frames[t];
      for (Eigen::Vector3d& p : frame.keypoints_C) p *= s;
      frame.X_CW.translation() *= s;
    }
  } else if (corruption.name == "noisy") {
    for (assets::DemoFrame& frame : bundle.frames) {
      for (Eigen::Vector3d& p : frame.keypoints_C)
        for (int k = 0; k < 3; ++k) p[k] += 0.005 * strength * draws.Normal();
      Eigen::Vector3d axis(draws.Normal(), draws.Normal(), draws.Normal());
      const double angle = 3 * M_PI / 180 * strength * draws.Normal();
      if (axis.norm() > 1e-12) {
        frame.X_CW.linear() =
            (frame.X_CW.linear() * Eigen::AngleAxisd(angle, axis.normalized())).eval();
      }
      frame.X_CW.translation() = frame.keypoints_C[0];
    }
  } else if (corruption.name == "depth-affine") {
    truth.depth_scale = 1 + 0.5 * strength * (2 * draws.Uniform() - 1);
    truth.depth_shift = 0.1 * strength * (2 * draws.Uniform() - 1);
    for (render::RaycastImage& image : demo.images) {
      for (float& d : image.depth) {
        if (d > 0) d = static_cast<float>(std::max(0.0, truth.depth_scale * d + truth.depth_shift));
      }
    }
  } else if (corruption.name == "generator-drift") {
    const double s = truth.drift_scale;
    for (assets::DemoFrame& frame : bundle.frames) {
      for (Eigen::Vector3d& p : frame.keypoints_C) p *= s;
      frame.X_CW.translation() *= s;
      frame.X_CO->translation() *= s;
    }
    for (render::RaycastImage& image : demo.images)
      for (float& d : image.depth) d = static_cast<float>(s * d);
  } else if (corruption.name == "single-frame") {
    const int g = bundle.grasp_frame;
    bundle.frames = {bundle.frames[g]};
    if (!demo.images.empty()) demo.images = {demo.images[g]};
    truth.hand_scale = {1.0};
    bundle.frame_count = 1;
    bundle.grasp_frame = 0;
  }
  return demo;
}

void WriteSyntheticDemo(const std::filesystem::path& dir, const SyntheticDemo& demo) {
  assets::WriteDemoBundle(dir, demo.bundle);
  std::vector<int> object_labels;
  for (int label = 1; label < kSyntheticHandLabel; ++label) object_labels.push_back(label);
  for (size_t t = 0; t < demo.images.size(); ++t) {
    const int frame = static_cast<int>(t);
    const render::RaycastImage& image = demo.images[t];
    render::WriteRgbPng(assets::DemoImagePath(dir, assets::DemoImage::kRgb, frame), image);
    render::WriteDepthPng(assets::DemoImagePath(dir, assets::DemoImage::kDepth, frame), image);
    render::WriteMaskPng(assets::DemoImagePath(dir, assets::DemoImage::kHandMask, frame), image,
                         {kSyntheticHandLabel});
    render::WriteMaskPng(assets::DemoImagePath(dir, assets::DemoImage::kObjectMask, frame), image,
                         object_labels);
  }
  const SyntheticDemoTruth& truth = demo.truth;
  nlohmann::ordered_json doc;
  doc["schema"] = 1;
  doc["note"] = "what the synthetic generator knows; not part of the bundle, never read by it";
  doc["grasped_part"] = truth.grasped_part;
  doc["hallucinated"] = truth.hallucinated;
  doc["grasp_type"] = ToString(truth.grasp_type);
  doc["grasp_status"] = truth.grasp_status;
  doc["hand_scale"] = truth.hand_scale;
  doc["depth_scale"] = truth.depth_scale;
  doc["depth_shift_m"] = truth.depth_shift;
  std::vector<double> X;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X.push_back(truth.X_OC.matrix()(r, c));
  doc["X_OC"] = X;
  X.clear();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) X.push_back(truth.X_drift.matrix()(r, c));
  doc["X_drift"] = X;
  doc["drift_scale"] = truth.drift_scale;
  const std::filesystem::path path = dir / "synthetic_truth.json";
  std::ofstream out(path);
  out << doc.dump(2) << "\n";
  if (!out) throw InputError(fmt::format("{}: cannot write", path.string()));
}

}  // namespace gd::benchmarks::synthetic

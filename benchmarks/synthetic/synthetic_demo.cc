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

// The demonstrator's own hand surface, not the optimiser's capsules (which
// share the grasp synthesis' radii): each bone an elliptic tube with
// ellipsoidal ends, 1.12 × the capsule radius across (radial-ulnar) and 0.9 ×
// through (dorsal-palmar), as fingers are wider than thick; the metacarpals
// 1.45 × across and 1.25 × through, so they merge into a palm slab.
assets::TriangleMesh HandSurface(const Capsule& capsule, const Eigen::Vector3d& dorsal_O) {
  const bool metacarpal = (capsule.bone - 1) % 4 == 0;
  const double half_width = capsule.radius * (metacarpal ? 1.45 : 1.12);
  const double half_thickness = capsule.radius * (metacarpal ? 1.25 : 0.9);
  Eigen::Vector3d axis = capsule.p_end - capsule.p_start;
  const double length = axis.norm();
  axis = length > 1e-9 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
  Eigen::Vector3d dorsal = dorsal_O - dorsal_O.dot(axis) * axis;
  if (dorsal.norm() < 1e-6) dorsal = axis.unitOrthogonal();
  dorsal.normalize();
  const Eigen::Vector3d side = dorsal.cross(axis);
  // A unit capsule along z from 0 to 1, its caps reaching z = -1 and 2, mapped
  // onto the tube: caps of depth min(half_width, half_thickness).
  assets::TriangleMesh mesh =
      assets::CapsuleMesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.0, 12);
  const double cap = std::min(half_width, half_thickness);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d u = mesh.vertices.col(v);
    const double along = u.z() < 0   ? u.z() * cap
                         : u.z() > 1 ? length + (u.z() - 1) * cap
                                     : u.z() * length;
    mesh.vertices.col(v) = capsule.p_start + u.x() * half_width * side +
                           u.y() * half_thickness * dorsal + along * axis;
  }
  return mesh;
}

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
  const Eigen::Vector3d dorsal_O = frame.X_OW.linear().col(2);
  for (const Capsule& capsule : hand.Pose(frame.X_OW, frame.q).capsules) {
    render::RaycastSurface surface;
    surface.mesh_W = HandSurface(capsule, dorsal_O);
    surface.rgb = kSkin;
    surface.label = kSyntheticHandLabel;
    surfaces.push_back(std::move(surface));
  }
  return render::RaycastScene(std::move(surfaces)).Render(camera, X_OC);
}

// A segmenter's errors on the label image: the hand's and the object's
// regions grown or shrunk by `grow` px (negative: shrunk; the pixels lost
// become background), then `holes` discs of radius 3 px punched into them.
void CorruptSegmentation(render::RaycastImage& image, int grow, int holes, PortableRandom& draws) {
  const int w = image.width, h = image.height;
  for (int round = 0; round < std::abs(grow); ++round) {
    const std::vector<int> before = image.label;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const int here = before[static_cast<size_t>(v) * w + u];
        const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
          const int there = before[static_cast<size_t>(vv) * w + uu];
          if (there == here) continue;
          if (grow > 0 && there >= 1) image.label[static_cast<size_t>(v) * w + u] = there;
          if (grow < 0 && here >= 1) image.label[static_cast<size_t>(v) * w + u] = -1;
        }
      }
    }
  }
  std::vector<size_t> labelled;
  for (size_t i = 0; i < image.label.size(); ++i)
    if (image.label[i] >= 1) labelled.push_back(i);
  for (int k = 0; k < holes && !labelled.empty(); ++k) {
    const size_t centre = labelled[draws.Index(labelled.size())];
    const int cu = static_cast<int>(centre % w), cv = static_cast<int>(centre / w);
    for (int v = std::max(0, cv - 3); v <= std::min(h - 1, cv + 3); ++v)
      for (int u = std::max(0, cu - 3); u <= std::min(w - 1, cu + 3); ++u)
        if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= 9)
          image.label[static_cast<size_t>(v) * w + u] = -1;
  }
}

}  // namespace

std::vector<std::string> CorruptionProfileNames() {
  return {"clean",           "scale-drift",       "noisy",
          "depth-affine",    "single-frame",      "hallucinating",
          "generator-drift", "video-depth",       "hand-estimator",
          "segmentation",    "implausible-motion"};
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
      hand, {object.pieces, object.piece_labels, task.task, truth.grasped_part, options.obstacles},
      grasp_options);
  truth.grasp_type = grasp.type;
  truth.grasp_status = grasp.reason.empty()
                           ? std::string(ToString(grasp.status))
                           : fmt::format("{}: {}", ToString(grasp.status), grasp.reason);
  TrajectoryOptions trajectory_options;
  trajectory_options.num_frames = options.num_frames;
  trajectory_options.grasp_frame = options.grasp_frame;
  trajectory_options.lift_height = options.lift_height;
  trajectory_options.path_O = options.object_motion;
  if (corruption.name == "implausible-motion") {
    std::vector<Eigen::Vector3d> path = {Eigen::Vector3d::Zero()};
    if (options.object_motion.empty())
      trajectory_options.path_O = {options.lift_height * Eigen::Vector3d::UnitZ()};
    path.insert(path.end(), trajectory_options.path_O.begin(), trajectory_options.path_O.end());
    // A third of the way along, then down through the support.
    const Eigen::Vector3d turn = PointAlongPath(path, 1.0 / 3);
    trajectory_options.path_O = {turn,
                                 Eigen::Vector3d(turn.x(), turn.y(), -0.05 * corruption.strength)};
  }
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
  bundle.object_poses = "truth";  // the generator placed the object: diagnostics only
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
  } else if (corruption.name == "video-depth") {
    // A relative depth model: one affine map per video, then a little of it
    // again per frame (temporal flicker).
    truth.depth_scale = 1 + 0.3 * strength * (2 * draws.Uniform() - 1);
    truth.depth_shift = 0.05 * strength * (2 * draws.Uniform() - 1);
    for (render::RaycastImage& image : demo.images) {
      const double a = truth.depth_scale * (1 + 0.02 * strength * draws.Normal());
      const double b = truth.depth_shift + 0.005 * strength * draws.Normal();
      for (float& d : image.depth)
        if (d > 0) d = static_cast<float>(std::max(0.0, a * d + b));
    }
  } else if (corruption.name == "hand-estimator") {
    // A monocular hand estimator: right in the image, wrong in depth. One
    // scale per video about the camera centre (the hand's size and distance
    // trade off), then per frame the hand slides along its rays by N(0, (1
    // cm · strength)²) and each keypoint moves N(0, (2 px · strength)²) in
    // the image.
    const double video_scale = 1 + 0.15 * strength * (2 * draws.Uniform() - 1);
    for (int t = 0; t < bundle.frame_count; ++t) {
      assets::DemoFrame& frame = bundle.frames[t];
      const double z = frame.keypoints_C[0].z();
      const double s = video_scale * (z > 0 ? (z + 0.01 * strength * draws.Normal()) / z : 1.0);
      truth.hand_scale[t] = s;
      for (Eigen::Vector3d& p : frame.keypoints_C) {
        p *= s;
        const double px = 2 * strength * p.z() / options.focal;
        p.x() += px * draws.Normal();
        p.y() += px * draws.Normal();
      }
      frame.X_CW.translation() = frame.keypoints_C[0];
    }
  } else if (corruption.name == "segmentation") {
    // A video segmenter's masks: per frame grown or shrunk by up to 2 px ·
    // strength, with 3 · strength holes.
    for (render::RaycastImage& image : demo.images) {
      const int grow = static_cast<int>(std::lround(2 * strength * (2 * draws.Uniform() - 1)));
      CorruptSegmentation(image, grow, static_cast<int>(std::lround(3 * strength)), draws);
    }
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

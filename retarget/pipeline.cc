#include "retarget/pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include "assets/error.h"
#include "retarget/object_geometry.h"

namespace gd::retarget {
namespace {

using Clock = std::chrono::steady_clock;
using Eigen::Vector3d;

StageReport NewStage(const char* name) {
  StageReport report;
  report.name = name;
  return report;
}

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The vectors of the retargeting loss for a finger mapping (see
// RetargetHumanMotion): robot points and, per vector, the human keypoints
// it stands for (−1: the palm frame's origin) and what kind it is.
enum class VectorKind { kPalmToTip, kPalmToJoint, kThumbToTip };
struct VectorSet {
  std::vector<HandPoint> points;
  std::vector<RetargetVector> vectors;
  std::vector<std::pair<int, int>> human;  // (origin keypoint, task keypoint)
  std::vector<VectorKind> kinds;
  std::vector<int> digits;
};

VectorSet BuildVectors(HandKinematics& kinematics, const FingerMapping& mapping) {
  VectorSet set;
  set.points.push_back({-1, Vector3d::Zero()});  // the palm: G's origin
  const mjModel* m = kinematics.model();
  int thumb_tip = -1;
  const char* kDigitNames[] = {"thumb", "index", "middle", "ring", "little"};
  for (int d = 0; d < kNumHumanDigits; ++d) {
    const int f = mapping.fingertip[d];
    if (f < 0) continue;
    // Two fingers of one jaw share a fingertip: one set of vectors for it.
    bool seen = false;
    for (int e = 0; e < d; ++e) seen |= mapping.fingertip[e] == f;
    if (seen) continue;
    const int tip = static_cast<int>(set.points.size());
    set.points.push_back(kinematics.Fingertip(f));
    auto add = [&](int origin, int task, std::pair<int, int> human, VectorKind kind,
                   const std::string& label) {
      set.vectors.push_back({origin, task, label});
      set.human.push_back(human);
      set.kinds.push_back(kind);
      set.digits.push_back(d);
    };
    add(0, tip, {-1, 4 * d + 4}, VectorKind::kPalmToTip,
        fmt::format("palm→{} tip", kDigitNames[d]));
    // The finger's last two jointed bodies' origins stand for its DIP and PIP
    // (the thumb's IP and MCP): where its chain bends.
    std::vector<int> jointed;
    for (int b : kinematics.Chain(f))
      if (m->body_jntnum[b] > 0) jointed.push_back(b);
    for (int k = 0; k < 2 && k < static_cast<int>(jointed.size()); ++k) {
      const int point = static_cast<int>(set.points.size());
      set.points.push_back({jointed[jointed.size() - 1 - k], Vector3d::Zero()});
      add(0, point, {-1, 4 * d + 3 - k}, VectorKind::kPalmToJoint,
          fmt::format("palm→{} {}", kDigitNames[d], k == 0 ? "distal joint" : "middle joint"));
    }
    if (d == 0) {
      thumb_tip = tip;
    } else if (thumb_tip >= 0) {
      add(thumb_tip, tip, {4, 4 * d + 4}, VectorKind::kThumbToTip,
          fmt::format("thumb tip→{} tip", kDigitNames[d]));
    }
  }
  return set;
}

// w_i(c): the grasp type says which digits oppose what. Palm opposition
// (wraps): each VF2 finger's shape relative to the palm counts; pad
// opposition: the thumb-to-finger vectors of VF2 count most, as the pads
// must meet across the object. Digits outside VF2 are nearly free. An
// adducted thumb lies along the hand, so its pairings matter little.
std::vector<double> VectorWeights(const VectorSet& set, const GraspTypeInfo& type, bool taxonomy) {
  std::vector<double> w(set.vectors.size(), 1.0);
  if (!taxonomy) return w;
  for (size_t i = 0; i < w.size(); ++i) {
    const int d = set.digits[i];
    const bool active = d == 0 || type.vf2[d];
    double weight = 1;
    switch (set.kinds[i]) {
      case VectorKind::kPalmToTip:
        weight = type.palm_opposition ? 1.0 : 0.5;
        break;
      case VectorKind::kPalmToJoint:
        weight = type.palm_opposition ? 0.5 : 0.2;
        break;
      case VectorKind::kThumbToTip:
        weight = type.palm_opposition ? 0.3 : 3.0;
        break;
    }
    if (!active) weight *= 0.2;
    if (set.kinds[i] == VectorKind::kThumbToTip && !type.thumb_abducted) weight *= 0.1;
    w[i] = weight;
  }
  return w;
}

// Stages 1-2 for a recording with estimated object poses: each frame's hand
// goes through its own estimated object pose, X_WO · X_CO(t)⁻¹, so the hand
// is where the recording saw it relative to the object, frame by frame (the
// object may move). No depth: no hand optimisation.
HumanMotion ThroughObjectPoses(const PipelineOptions& options, const PipelineInput& input,
                               HumanMotion motion) {
  const assets::DemoBundle& bundle = *input.bundle;
  if (bundle.object_poses.rfind("estimate:", 0) != 0) {
    throw InputError(fmt::format(
        "registration through object poses needs a bundle whose object poses a pose estimator "
        "made (object_poses estimate:<tool>), found '{}'",
        bundle.object_poses));
  }
  if (!input.X_WO)
    throw InputError("registration through object poses needs the scene's object pose");
  StageReport registration = NewStage("registration");
  registration.ran = true;
  registration.note = fmt::format("through the demonstration's object poses ({}) and the scene's",
                                  bundle.object_poses);
  for (const assets::DemoFrame& frame : bundle.frames) {
    const Eigen::Isometry3d X_WC = *input.X_WO * frame.X_CO->inverse();
    HandKeypoints k_W;
    for (int i = 0; i < 21; ++i) k_W[i] = X_WC * frame.keypoints_C[i];
    motion.keypoints_W.push_back(k_W);
    motion.valid.push_back(frame.hand_valid);
  }
  motion.stages.push_back(registration);
  StageReport hand_opt = NewStage("hand_opt");
  hand_opt.note = options.hand_opt ? "the demonstration has no depth or hand mask" : "off";
  motion.stages.push_back(hand_opt);
  if (std::none_of(motion.valid.begin(), motion.valid.end(), [](bool v) { return v; }))
    throw InputError("no frame of the demonstration has a valid hand");
  return motion;
}

}  // namespace

HumanMotion ExtractHumanMotion(const PipelineOptions& options, const PipelineInput& input) {
  const assets::DemoBundle& bundle = *input.bundle;
  HumanMotion motion;
  motion.grasp_frame = bundle.grasp_frame;
  motion.right_hand = bundle.hand_side != "left";
  const int T = bundle.frame_count;
  if (T == 0) throw InputError("the demonstration has no frames");
  if (input.observation == nullptr)
    throw InputError("no observation: the demonstration cannot be registered to the scene");
  const assets::Observation& observation = *input.observation;
  const size_t pixels = static_cast<size_t>(observation.camera.width) * observation.camera.height;
  if (pixels == 0 || observation.depth.size() != pixels || observation.object_mask.size() != pixels)
    throw InputError("the observation's depth or mask does not have its camera's size");

  if (options.registration_source == "object_poses")
    return ThroughObjectPoses(options, input, motion);
  if (!(bundle.camera.fx > 0) || bundle.camera.width < 1) {
    throw InputError(
        "the demonstration's camera is unknown (all zero): only registration through its object "
        "poses (registration: object_poses) can place it in the scene");
  }

  // The video's pixel grid seen through the observation's camera: a generated
  // video starts from the observation image, at its own resolution.
  const assets::CameraIntrinsics& k_obs = observation.camera;
  const int w = bundle.camera.width, h = bundle.camera.height;
  const double rw = static_cast<double>(w) / k_obs.width;
  const double rh = static_cast<double>(h) / k_obs.height;
  const assets::CameraIntrinsics camera{
      w, h, k_obs.fx * rw, k_obs.fy * rh, (k_obs.cx + 0.5) * rw - 0.5, (k_obs.cy + 0.5) * rh - 0.5};
  DepthImage observed_depth{w, h, std::vector<float>(static_cast<size_t>(w) * h)};
  MaskImage observed_mask{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h)};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const int uo = std::clamp(static_cast<int>((u + 0.5) / rw), 0, k_obs.width - 1);
      const int vo = std::clamp(static_cast<int>((v + 0.5) / rh), 0, k_obs.height - 1);
      observed_depth.depth[static_cast<size_t>(v) * w + u] = observation.DepthAt(uo, vo);
      observed_mask.in[static_cast<size_t>(v) * w + u] = observation.MaskAt(uo, vo);
    }
  }
  // The hand estimator assumed its own focal length: its hand's shape is
  // metric, its place is the wrist's pixel at a depth that makes the hand's
  // size in the image right for that focal length. Through the true camera
  // the wrist keeps its pixel and its depth scales; the shape moves with it.
  const double focal_ratio = camera.fx / bundle.camera.fx;
  auto to_camera = [&](const HandKeypoints& k) {
    const Vector3d& root = k[0];
    Vector3d root_C = focal_ratio * root;
    if (root.z() > 0) {
      root_C = BackProject(camera, bundle.camera.fx * root.x() / root.z() + bundle.camera.cx,
                           bundle.camera.fy * root.y() / root.z() + bundle.camera.cy,
                           focal_ratio * root.z());
    }
    HandKeypoints out;
    for (int i = 0; i < 21; ++i) out[i] = k[i] - root + root_C;
    return out;
  };

  // Stage 1.
  StageReport registration = NewStage("registration");
  const auto t1 = Clock::now();
  std::vector<DepthImage> depth = input.depth;
  std::vector<MaskImage> hand_mask = input.hand_mask;
  Similarity S;
  if (depth.empty()) {
    registration.note =
        "the demonstration has no depth: frame 0's camera taken as the observation's, at the "
        "hand estimator's depth";
  } else {
    const bool own_mask = !input.object_mask.empty();
    const RegistrationResult fit = RegisterToObservation(
        options.registration, camera, depth[0], own_mask ? input.object_mask[0] : observed_mask,
        observed_depth, observed_mask);
    registration.ran = fit.registered;
    registration.note = fit.registered
                            ? (own_mask ? "frame 0's object mask"
                                        : "the observation's object mask stands for frame 0's")
                            : fit.reason;
    const Eigen::AngleAxisd turn(fit.video_to_observation.R);
    registration.values = {{"scale", fit.video_to_observation.scale},
                           {"rotation_deg", turn.angle() * 180 / M_PI},
                           {"translation_mm", 1e3 * fit.video_to_observation.t.norm()},
                           {"points", fit.num_points},
                           {"pairs", fit.num_pairs},
                           {"iterations", fit.iterations},
                           {"rms_before_mm", 1e3 * fit.rms_before},
                           {"rms_after_mm", 1e3 * fit.rms_after}};
    if (fit.registered) {
      S = fit.video_to_observation;
      for (size_t t = 0; t < depth.size(); ++t) {
        std::vector<MaskImage*> masks;
        if (t < hand_mask.size()) masks.push_back(&hand_mask[t]);
        depth[t] = ApplyDepthCalibration(S, camera, depth[t], masks);
      }
    }
  }
  registration.seconds = Since(t1);
  motion.stages.push_back(registration);

  // Stage 2.
  StageReport hand_opt = NewStage("hand_opt");
  const auto t2 = Clock::now();
  const bool can_optimise = !depth.empty() && !hand_mask.empty();
  if (!options.hand_opt)
    hand_opt.note = "off";
  else if (!can_optimise)
    hand_opt.note = "the demonstration has no depth or hand mask";
  HandFrameCorrection previous;
  double scale_sum = 0, icp_before = 0, icp_after = 0, depth_before = 0, depth_after = 0;
  int optimised = 0, evaluations = 0;
  for (int t = 0; t < T; ++t) {
    const assets::DemoFrame& frame = bundle.frames[t];
    HandKeypoints k_C = to_camera(frame.keypoints_C);
    for (Vector3d& p : k_C) p = S(p);
    motion.valid.push_back(frame.hand_valid);
    if (frame.hand_valid && options.hand_opt && can_optimise) {
      const HandFrameCorrection c =
          OptimiseHandFrame(options.hand, camera, k_C, depth[t], hand_mask[t], &previous);
      if (c.optimised) {
        for (Vector3d& p : k_C) p = c.Apply(p);
        previous = c;
        ++optimised;
        scale_sum += c.scale;
        icp_before += c.icp_rms_before;
        icp_after += c.icp_rms_after;
        depth_before += c.depth_rms_before;
        depth_after += c.depth_rms_after;
        evaluations += c.evaluations;
      }
    }
    HandKeypoints k_W;
    for (int i = 0; i < 21; ++i) k_W[i] = observation.X_WC * k_C[i];
    motion.keypoints_W.push_back(k_W);
  }
  if (options.hand_opt && can_optimise) {
    hand_opt.ran = optimised > 0;
    if (optimised == 0) hand_opt.note = "no frame had enough hand pixels with depth";
    const double n = std::max(1, optimised);
    hand_opt.values = {{"frames", optimised},
                       {"mean_scale", scale_sum / n},
                       {"icp_rms_before_mm", 1e3 * icp_before / n},
                       {"icp_rms_after_mm", 1e3 * icp_after / n},
                       {"depth_rms_before_mm", 1e3 * depth_before / n},
                       {"depth_rms_after_mm", 1e3 * depth_after / n},
                       {"evaluations", evaluations}};
  }
  hand_opt.seconds = Since(t2);
  motion.stages.push_back(hand_opt);
  bool any = false;
  for (bool v : motion.valid) any |= v;
  if (!any) throw InputError("no frame of the demonstration has a valid hand");
  return motion;
}

PipelineResult RetargetHumanMotion(const PipelineOptions& options, const assets::HandModel& hand,
                                   const PipelineInput& input, const HumanMotion& motion,
                                   const PipelineOracle* oracle) {
  PipelineResult result;
  const int T = static_cast<int>(motion.keypoints_W.size());
  // The frames with a hand; invalid ones reuse the last valid one.
  std::vector<int> source(T, -1);
  for (int t = 0, last = -1; t < T; ++t) {
    if (motion.valid[t]) last = t;
    source[t] = last;
  }
  for (int t = T - 1, next = -1; t >= 0; --t) {
    if (motion.valid[t]) next = t;
    if (source[t] < 0) source[t] = next;
  }
  const int grasp_frame = std::clamp(motion.grasp_frame, 0, T - 1);

  // Stage 3.
  StageReport affordance = NewStage("affordance");
  const auto t3 = Clock::now();
  const TaxonomyTable table = input.taxonomy ? *input.taxonomy : BuiltinTaxonomyTable();
  if (input.grasp_type) {
    result.grasp_type = *input.grasp_type;
    result.grasp_type_source = "provider";
  } else {
    const TaxonomyDecision decision =
        DecideGraspType(table, input.task, input.object_category, input.part);
    result.grasp_type = decision.type;
    result.grasp_type_source = decision.source;
  }
  result.mapping = InferFingerMapping(hand);
  affordance.ran = true;
  affordance.note = fmt::format("{} ({}); fingers by {}{}", Info(result.grasp_type).name,
                                result.grasp_type_source, result.mapping.how,
                                options.taxonomy ? "" : "; taxonomy off: uniform weights");
  affordance.values = {{"feix_number", Info(result.grasp_type).feix_number}};
  affordance.seconds = Since(t3);
  result.stages.push_back(affordance);

  // What the method knows of the object: pieces in W and the task part among them.
  StageReport knowledge = NewStage("object");
  const auto t_object = Clock::now();
  auto need_oracle = [&](const std::string& what) {
    if (oracle == nullptr)
      throw InputError(
          fmt::format("{} is an oracle variant, and this trial gave no ground truth", what));
  };
  std::vector<assets::TriangleMesh> pieces_W;
  std::vector<bool> on_part_mask;
  if (options.part_source == "provider" && input.part_masks.empty())
    throw InputError("part_source=provider: the part segmenter gave no masks");
  if (options.object_geometry == "mesh") {
    need_oracle("object_geometry=mesh");
    if (options.part_source == "provider")
      throw InputError(
          "part_source=provider labels observed pieces: use object_geometry=observation");
    pieces_W = oracle->pieces_W;
  } else if (options.object_geometry == "observation") {
    if (input.observation == nullptr)
      throw InputError("object_geometry=observation: no observation");
    ObservedPieces observed = ObservePieces(options.observed, *input.observation, input.part_masks);
    pieces_W = std::move(observed.pieces_W);
    on_part_mask = std::move(observed.on_part_mask);
  } else {
    throw InputError(fmt::format("object_geometry: expected observation or mesh, found '{}'",
                                 options.object_geometry));
  }
  std::vector<std::string> labels;
  if (options.part_source == "oracle") {
    need_oracle("part_source=oracle");
    if (options.object_geometry == "mesh") {
      labels = oracle->piece_labels;
    } else {  // each observed piece takes the part of the nearest true piece
      const ConvexObject truth(oracle->pieces_W, oracle->piece_labels);
      std::vector<std::string> parts = oracle->piece_labels;
      std::sort(parts.begin(), parts.end());
      parts.erase(std::unique(parts.begin(), parts.end()), parts.end());
      for (const assets::TriangleMesh& piece : pieces_W) {
        const Vector3d centre = piece.vertices.rowwise().mean();
        double best = std::numeric_limits<double>::infinity();
        std::string label;
        for (const std::string& part : parts) {
          double d = 0;
          truth.ClosestOnPart(centre, part, &d);
          if (d < best) best = d, label = part;
        }
        labels.push_back(label);
      }
    }
  } else if (options.part_source == "demo") {
    const HandKeypoints& k = motion.keypoints_W[source[grasp_frame]];
    std::vector<Vector3d> tips;
    for (int d = 0; d < kNumHumanDigits; ++d) tips.push_back(k[4 * d + 4]);
    labels = LabelByTouch(pieces_W, tips, input.part, options.contact_distance);
  } else if (options.part_source == "provider") {
    for (bool on : on_part_mask) labels.push_back(on ? input.part : "");
  } else {
    throw InputError(fmt::format("part_source: expected demo, provider or oracle, found '{}'",
                                 options.part_source));
  }
  const ConvexObject object(pieces_W, labels);
  knowledge.ran = true;
  knowledge.note = fmt::format("geometry from the {}, part from the {}", options.object_geometry,
                               options.part_source);
  knowledge.values = {
      {"pieces", static_cast<double>(pieces_W.size())},
      {"part_pieces", static_cast<double>(std::count(labels.begin(), labels.end(), input.part))}};
  knowledge.seconds = Since(t_object);
  result.stages.push_back(knowledge);
  const Eigen::Isometry3d X_GR = hand.X_RG.inverse();
  auto palm_frame = [&](int t) {
    return PalmFrame(motion.keypoints_W[source[t]], motion.right_hand);
  };

  if (result.mapping.parallel_jaw) {
    // A jaw copies the pinch: the thumb and index tips' midpoint, closing
    // from thumb to index, approaching along the palm normal.
    auto pinch = [&](int t) {
      const HandKeypoints& k = motion.keypoints_W[source[t]];
      const Vector3d y = (k[8] - k[4]).normalized();
      Vector3d z = palm_frame(t).linear().col(2);
      z = (z - z.dot(y) * y).normalized();
      Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();
      X_OG.linear().col(0) = y.cross(z);
      X_OG.linear().col(1) = y;
      X_OG.linear().col(2) = z;
      X_OG.translation() = 0.5 * (k[4] + k[8]);
      return X_OG;
    };
    StageReport retarget = NewStage("retarget");
    retarget.ran = true;
    retarget.note = "parallel jaw: the pinch frame of thumb and index";
    result.stages.push_back(retarget);
    Eigen::Isometry3d X_OG = pinch(grasp_frame);
    StageReport contact = NewStage("contact");
    const auto t5 = Clock::now();
    if (!options.contact) {
      contact.note = "off";
    } else {
      const AntipodalResult antipodal =
          RefineAntipodal(options.antipodal, object, input.part, X_OG);
      contact.ran = antipodal.found;
      contact.note = antipodal.found ? "antipodal" : antipodal.reason;
      contact.values = {
          {"candidates", antipodal.candidates},
          {"width_mm", 1e3 * antipodal.width},
          {"antipodal_angle_deg", antipodal.antipodal_angle * 180 / M_PI},
          {"moved_mm", 1e3 * (antipodal.X_OG.translation() - X_OG.translation()).norm()}};
      if (antipodal.found) X_OG = antipodal.X_OG;
    }
    contact.seconds = Since(t5);
    result.stages.push_back(contact);
    const Eigen::Isometry3d correction = X_OG * pinch(grasp_frame).inverse();
    result.pregrasp = {correction * pinch(0) * X_GR, hand.OpenJoints()};
    result.grasp = {X_OG * X_GR, {}};
    for (int t = grasp_frame + 1; t < T; ++t)
      result.postgrasp.push_back({correction * pinch(t) * X_GR, {}});
    return result;
  }

  // Stage 4: vectors in the palm frame P (human) and G (robot).
  StageReport retarget = NewStage("retarget");
  const auto t4 = Clock::now();
  RetargetSetup setup =
      MakeRetargetSetup(hand, result.mapping, result.grasp_type, options.taxonomy);
  KinematicRetargeter& retargeter = *setup.retargeter;
  HandKinematics& kinematics = retargeter.kinematics();
  const std::vector<double>& weights = setup.weights;
  auto human_vectors = [&](int t) {
    return HumanVectors(setup, motion.keypoints_W[source[t]], motion.right_hand);
  };
  // The global scale, from the grasp frame; then every frame in order, each
  // warm-started from the one before.
  RetargetOptions scale_options = options.retarget;
  scale_options.optimise_scale = true;
  scale_options.smoothness = 0;
  scale_options.max_evaluations = std::max(options.retarget.max_evaluations, 500);
  const RetargetFrameResult at_grasp = retargeter.Solve(
      human_vectors(grasp_frame), weights, hand.OpenJoints(), options.initial_scale, scale_options);
  result.retarget_scale = at_grasp.scale;
  RetargetOptions frame_options = options.retarget;
  frame_options.optimise_scale = false;
  std::vector<std::vector<double>> q(T);
  std::vector<double> q_prev = hand.OpenJoints();
  double loss_sum = 0;
  int evaluations = at_grasp.evaluations;
  double tip_error_at_grasp = 0;
  for (int t = 0; t < T; ++t) {
    const RetargetFrameResult r =
        retargeter.Solve(human_vectors(t), weights, q_prev, result.retarget_scale, frame_options);
    q[t] = r.q;
    q_prev = r.q;
    loss_sum += r.vector_loss;
    evaluations += r.evaluations;
    if (t == grasp_frame) {
      double sum = 0;
      int n = 0;
      for (size_t i = 0; i < r.errors.size(); ++i)
        if (setup.tip_vectors[i]) sum += r.errors[i], ++n;
      tip_error_at_grasp = n > 0 ? sum / n : 0;
    }
  }
  retarget.ran = true;
  retarget.values = {{"scale", result.retarget_scale},
                     {"vectors", static_cast<double>(weights.size())},
                     {"mean_loss", loss_sum / T},
                     {"grasp_tip_error_mm", 1e3 * tip_error_at_grasp},
                     {"evaluations", evaluations}};
  retarget.seconds = Since(t4);
  result.stages.push_back(retarget);

  auto root_pose = [&](int t) { return palm_frame(t) * X_GR; };
  Eigen::Isometry3d X_OR = root_pose(grasp_frame);
  std::vector<double> q_grasp = q[grasp_frame];

  // Stage 5.
  StageReport contact = NewStage("contact");
  const auto t5 = Clock::now();
  if (!options.contact) {
    contact.note = "off";
  } else {
    const HandKeypoints& k = motion.keypoints_W[source[grasp_frame]];
    const GraspTypeInfo& type = Info(result.grasp_type);
    std::vector<ContactTarget> targets;
    for (int d = 0; d < kNumHumanDigits; ++d) {
      const int f = result.mapping.fingertip[d];
      if (f < 0 || (options.taxonomy && d > 0 && !type.vf2[d])) continue;
      double distance = 0;
      const Vector3d on_part = object.ClosestOnPart(k[4 * d + 4], input.part, &distance);
      if (distance <= options.contact_distance)
        targets.push_back({kinematics.Fingertip(f), on_part});
    }
    // Palm opposition (the wraps): the palm is the first virtual finger and
    // must stay on the part too, or the fingertips alone drag the wrist off it.
    if (options.taxonomy && type.palm_opposition && !targets.empty()) {
      double distance = 0;
      const Vector3d palm = PalmFrame(k, motion.right_hand).translation();
      const Vector3d on_part = object.ClosestOnPart(palm, input.part, &distance);
      if (distance <= options.contact_distance)
        targets.push_back({{-1, Vector3d::Zero()}, on_part});
    }
    if (targets.empty()) {
      contact.note = "no human fingertip in the task region";
    } else {
      PenetrationQuery penetration(hand, pieces_W, input.support_z);
      const ContactRefinementResult refined = RefineContacts(options.contact_refinement, kinematics,
                                                             penetration, X_OR, q_grasp, targets);
      contact.ran = true;
      double before = 0, after = 0;
      for (size_t i = 0; i < targets.size(); ++i) {
        before += refined.distance_before[i] / targets.size();
        after += refined.distance_after[i] / targets.size();
      }
      contact.values = {{"targets", static_cast<double>(targets.size())},
                        {"distance_before_mm", 1e3 * before},
                        {"distance_after_mm", 1e3 * after},
                        {"penetration_before_mm", 1e3 * refined.penetration_before},
                        {"penetration_after_mm", 1e3 * refined.penetration_after},
                        {"evaluations", refined.evaluations}};
      X_OR = refined.X_OR;
      q_grasp = refined.q;
    }
  }
  contact.seconds = Since(t5);
  result.stages.push_back(contact);
  const Eigen::Isometry3d correction = X_OR * root_pose(grasp_frame).inverse();
  result.pregrasp = {correction * root_pose(0), q[0]};
  result.grasp = {X_OR, q_grasp};
  for (int t = grasp_frame + 1; t < T; ++t) {
    PlanStep step{correction * root_pose(t), q_grasp};
    for (size_t j = 0; j < step.q.size(); ++j) step.q[j] += q[t][j] - q[grasp_frame][j];
    result.postgrasp.push_back(std::move(step));
  }
  return result;
}

RetargetSetup MakeRetargetSetup(const assets::HandModel& hand, const FingerMapping& mapping,
                                GraspType type, bool taxonomy) {
  HandKinematics kinematics(hand);
  const VectorSet set = BuildVectors(kinematics, mapping);
  RetargetSetup setup;
  setup.retargeter =
      std::make_unique<KinematicRetargeter>(std::move(kinematics), set.points, set.vectors);
  setup.weights = VectorWeights(set, Info(type), taxonomy);
  setup.human = set.human;
  for (VectorKind kind : set.kinds) setup.tip_vectors.push_back(kind == VectorKind::kPalmToTip);
  return setup;
}

std::vector<Vector3d> HumanVectors(const RetargetSetup& setup, const HandKeypoints& k,
                                   bool right_hand) {
  const Eigen::Isometry3d X_PO = PalmFrame(k, right_hand).inverse();
  std::vector<Vector3d> v;
  for (const auto& [origin, task] : setup.human)
    v.push_back(X_PO * k[task] - (origin < 0 ? Vector3d::Zero() : Vector3d(X_PO * k[origin])));
  return v;
}

PipelineResult RunGraspDreamer(const PipelineOptions& options, const assets::HandModel& hand,
                               const PipelineInput& input, const PipelineOracle* oracle) {
  const HumanMotion motion = ExtractHumanMotion(options, input);
  PipelineResult result = RetargetHumanMotion(options, hand, input, motion, oracle);
  result.stages.insert(result.stages.begin(), motion.stages.begin(), motion.stages.end());
  return result;
}

}  // namespace gd::retarget

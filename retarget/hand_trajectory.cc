#include "retarget/hand_trajectory.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "assets/error.h"

namespace gd::retarget {
namespace {

using Eigen::Vector3d;

double Huber(double r, double delta) {
  const double a = std::abs(r);
  return a < delta ? 0.5 * a * a : delta * (a - 0.5 * delta);
}

// One Embree device per thread, made on first use: a device costs far more
// to make than a frame's skin scene.
RTCDevice ThreadDevice() {
  struct Holder {
    RTCDevice device = rtcNewDevice("threads=1");
    ~Holder() {
      if (device) rtcReleaseDevice(device);
    }
  };
  thread_local Holder holder;
  if (!holder.device) throw InputError("Embree: cannot create a device");
  return holder.device;
}

// The skin in one Embree scene, ray-cast through a similarity: what a camera
// at the identity sees of T(σ skin) is what a camera at (T∘σ)⁻¹ sees of the
// skin, with depths times σ, so the BVH is built once per frame.
class SkinRaycaster {
 public:
  explicit SkinRaycaster(const assets::TriangleMesh& mesh) {
    RTCDevice device = ThreadDevice();
    scene_ = rtcNewScene(device);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.num_vertices()));
    for (int i = 0; i < mesh.num_vertices(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices(k, i));
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh.num_faces()));
    for (int i = 0; i < mesh.num_faces(); ++i)
      for (int k = 0; k < 3; ++k) f[3 * i + k] = static_cast<unsigned>(mesh.faces(k, i));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
  }
  ~SkinRaycaster() { rtcReleaseScene(scene_); }
  SkinRaycaster(const SkinRaycaster&) = delete;
  SkinRaycaster& operator=(const SkinRaycaster&) = delete;

  // Depth (camera z, m) of T(σ skin) along the camera ray `d_C`; 0 on a miss.
  double Depth(const Vector3d& d_C, double scale, const Eigen::Isometry3d& T) const {
    const Eigen::Matrix3d Rt = T.linear().transpose();
    const Vector3d o = -(Rt * T.translation()) / scale;
    const Vector3d d = Rt * d_C;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit hit;
    hit.ray.org_x = static_cast<float>(o.x());
    hit.ray.org_y = static_cast<float>(o.y());
    hit.ray.org_z = static_cast<float>(o.z());
    hit.ray.dir_x = static_cast<float>(d.x());
    hit.ray.dir_y = static_cast<float>(d.y());
    hit.ray.dir_z = static_cast<float>(d.z());
    hit.ray.tnear = 0;
    hit.ray.tfar = std::numeric_limits<float>::infinity();
    hit.ray.mask = 0xFFFFFFFF;
    hit.ray.flags = 0;
    hit.ray.time = 0;
    hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &hit);
    if (hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0;
    const Vector3d p_S = o + static_cast<double>(hit.ray.tfar) * d;
    return (T * (scale * p_S)).z();
  }

 private:
  RTCScene scene_ = nullptr;
};

// The closest point of the skin to q: bone b, the axis point a and the unit
// direction n from it toward q (the outward normal there).
struct Correspondence {
  int bone = 0;
  double along = 0;  // in [0, 1] on the bone's axis
  Vector3d normal = Vector3d::UnitZ();
};

Correspondence Closest(const KeypointSkin& skin, const Vector3d& q, double* distance) {
  Correspondence best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int b = 0; b < 20; ++b) {
    const Vector3d ab = skin.end[b] - skin.start[b];
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((q - skin.start[b]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vector3d axis = skin.start[b] + s * ab;
    const Vector3d diff = q - axis;
    const double d = diff.norm() - skin.radius[b];
    if (d < best_d) {
      best_d = d;
      best.bone = b;
      best.along = s;
      best.normal = diff.norm() > 1e-12 ? Vector3d(diff / diff.norm()) : Vector3d::UnitZ();
    }
  }
  if (distance) *distance = best_d;
  return best;
}

Eigen::Isometry3d FromParameters(const double* z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Vector3d omega(z[1], z[2], z[3]);
  if (omega.norm() > 0)
    T.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  T.translation() = Vector3d(z[4], z[5], z[6]);
  return T;
}

struct Problem {
  const HandTrajectoryOptions* options;
  const KeypointSkin* skin;
  const SkinRaycaster* raycaster;
  std::vector<Vector3d> points;         // observed hand points, C
  std::vector<Correspondence> matches;  // per point, this round's
  std::vector<Vector3d> rays;           // per depth pixel, camera ray (z = 1)
  std::vector<double> observed_depth;   // per depth pixel
  int evaluations = 0;

  double IcpTerm(double scale, const Eigen::Isometry3d& T) const {
    double sum = 0;
    for (size_t j = 0; j < points.size(); ++j) {
      const Correspondence& c = matches[j];
      const int b = c.bone;
      const Vector3d axis = skin->start[b] + c.along * (skin->end[b] - skin->start[b]);
      const Vector3d p = T * (scale * (axis + skin->radius[b] * c.normal));
      const Vector3d n = T.linear() * c.normal;
      sum += Huber(n.dot(points[j] - p), options->huber_delta);
    }
    return points.empty() ? 0 : sum / static_cast<double>(points.size());
  }
  double DepthTerm(double scale, const Eigen::Isometry3d& T, double* rms = nullptr) const {
    double sum = 0, squares = 0;
    int covered = 0;
    for (size_t u = 0; u < rays.size(); ++u) {
      const double d = raycaster->Depth(rays[u], scale, T);
      if (d <= 0) {
        sum += Huber(options->miss_residual, options->huber_delta);
        continue;
      }
      const double r = d - observed_depth[u];
      sum += Huber(r, options->huber_delta);
      squares += r * r;
      ++covered;
    }
    if (rms) *rms = covered > 0 ? std::sqrt(squares / covered) : 0;
    return rays.empty() ? 0 : sum / static_cast<double>(rays.size());
  }
  double Objective(const double* z) {
    ++evaluations;
    const double scale = std::exp(z[0]);
    const Eigen::Isometry3d T = FromParameters(z);
    const Vector3d omega(z[1], z[2], z[3]), t(z[4], z[5], z[6]);
    return IcpTerm(scale, T) + options->depth_weight * DepthTerm(scale, T) +
           options->rotation_prior * omega.squaredNorm() +
           options->translation_prior * t.squaredNorm();
  }
  void Rematch(double scale, const Eigen::Isometry3d& T) {
    // Correspondences are found on the untransformed skin, for the observed
    // points brought back through (T∘σ)⁻¹.
    const Eigen::Isometry3d T_inv = T.inverse();
    matches.resize(points.size());
    for (size_t j = 0; j < points.size(); ++j)
      matches[j] = Closest(*skin, (T_inv * points[j]) / scale, nullptr);
  }
  double IcpRms(double scale, const Eigen::Isometry3d& T) const {
    const Eigen::Isometry3d T_inv = T.inverse();
    double squares = 0;
    for (const Vector3d& q : points) {
      double d = 0;
      Closest(*skin, (T_inv * q) / scale, &d);
      squares += (scale * d) * (scale * d);
    }
    return points.empty() ? 0 : std::sqrt(squares / points.size());
  }
};

}  // namespace

HandFrameCorrection OptimiseHandFrame(const HandTrajectoryOptions& options,
                                      const assets::CameraIntrinsics& camera,
                                      const HandKeypoints& keypoints_C, const DepthImage& depth,
                                      const MaskImage& hand_mask,
                                      const HandFrameCorrection* previous) {
  const auto start = std::chrono::steady_clock::now();
  HandFrameCorrection result;
  if (depth.width != camera.width || depth.height != camera.height ||
      hand_mask.width != camera.width || hand_mask.height != camera.height) {
    result.reason = "no depth and hand mask of the camera's size";
    return result;
  }
  std::vector<std::pair<int, int>> pixels;
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u)
      if (hand_mask.At(u, v) && depth.At(u, v) > 0) pixels.emplace_back(u, v);
  if (pixels.size() < 20) {
    result.reason = fmt::format("{} hand pixels with depth; at least 20 needed", pixels.size());
    return result;
  }
  const KeypointSkin skin = MakeKeypointSkin(keypoints_C);
  const SkinRaycaster raycaster(SkinMesh(skin));
  Problem problem{&options, &skin, &raycaster, {}, {}, {}, {}, 0};
  const size_t n_points = std::min<size_t>(options.max_points, pixels.size());
  for (size_t i = 0; i < n_points; ++i) {
    const auto [u, v] = pixels[i * pixels.size() / n_points];
    problem.points.push_back(BackProject(camera, u, v, depth.At(u, v)));
  }
  const size_t n_rays = std::min<size_t>(options.max_depth_pixels, pixels.size());
  for (size_t i = 0; i < n_rays; ++i) {
    // Offset from the points' sampling, so the two terms see different pixels.
    const auto [u, v] = pixels[(i * pixels.size() + pixels.size() / 2) / n_rays % pixels.size()];
    problem.rays.push_back(BackProject(camera, u, v, 1.0));
    problem.observed_depth.push_back(depth.At(u, v));
  }
  result.num_points = static_cast<int>(problem.points.size());
  result.num_depth_pixels = static_cast<int>(problem.rays.size());

  // σ's start: the median ratio of observed to skin depth on covered pixels.
  std::vector<double> ratios;
  for (size_t u = 0; u < problem.rays.size(); ++u) {
    const double d = raycaster.Depth(problem.rays[u], 1.0, Eigen::Isometry3d::Identity());
    if (d > 0) ratios.push_back(problem.observed_depth[u] / d);
  }
  double z[7] = {0, 0, 0, 0, 0, 0, 0};
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    z[0] =
        std::log(std::clamp(ratios[ratios.size() / 2], options.scale_lower, options.scale_upper));
  }
  problem.Rematch(1.0, Eigen::Isometry3d::Identity());
  result.icp_rms_before = problem.IcpRms(1.0, Eigen::Isometry3d::Identity());
  problem.DepthTerm(1.0, Eigen::Isometry3d::Identity(), &result.depth_rms_before);
  if (previous != nullptr && previous->optimised) {
    double zp[7] = {std::log(previous->scale), 0, 0, 0, 0, 0, 0};
    const Eigen::AngleAxisd aa(previous->T.linear());
    const Vector3d omega = aa.angle() * aa.axis();
    for (int k = 0; k < 3; ++k) {
      zp[1 + k] = omega[k];
      zp[4 + k] = previous->T.translation()[k];
    }
    problem.Rematch(std::exp(z[0]), FromParameters(z));
    const double from_ratio = problem.Objective(z);
    problem.Rematch(std::exp(zp[0]), FromParameters(zp));
    if (problem.Objective(zp) < from_ratio) std::copy(zp, zp + 7, z);
  }

  std::vector<double> x(z, z + 7);
  const std::vector<double> lower = {
      std::log(options.scale_lower), -0.5, -0.5, -0.5, -0.2, -0.2, -0.2};
  const std::vector<double> upper = {std::log(options.scale_upper), 0.5, 0.5, 0.5, 0.2, 0.2, 0.2};
  for (int k = 0; k < 7; ++k) x[k] = std::clamp(x[k], lower[k], upper[k]);
  for (int round = 0; round < options.icp_iterations; ++round) {
    problem.Rematch(std::exp(x[0]), FromParameters(x.data()));
    nlopt::opt opt(nlopt::LN_BOBYQA, 7);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_initial_step(std::vector<double>{0.05, 0.05, 0.05, 0.05, 0.01, 0.01, 0.01});
    opt.set_maxeval(options.evaluations_per_iteration);
    opt.set_xtol_abs(1e-6);
    opt.set_min_objective([](unsigned, const double* zz, double*,
                             void* data) { return static_cast<Problem*>(data)->Objective(zz); },
                          &problem);
    double value = 0;
    try {
      opt.optimize(x, value);
    } catch (const std::exception&) {
      // BOBYQA's round-off stop leaves x at its best point, which is kept.
    }
  }
  result.objective_after = problem.Objective(x.data());
  --problem.evaluations;  // a report, not part of the search
  result.scale = std::exp(x[0]);
  result.T = FromParameters(x.data());
  result.icp_rms_after = problem.IcpRms(result.scale, result.T);
  problem.DepthTerm(result.scale, result.T, &result.depth_rms_after);
  result.evaluations = problem.evaluations;
  result.optimised = true;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace gd::retarget

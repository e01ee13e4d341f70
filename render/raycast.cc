#include "render/raycast.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "assets/error.h"

namespace gd::render {

struct RaycastScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<RaycastSurface> surfaces;  // by Embree geometry id
};

RaycastScene::RaycastScene(std::vector<RaycastSurface> surfaces) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr) {
    throw InputError(fmt::format("Embree: cannot create a device (error {})",
                                 static_cast<int>(rtcGetDeviceError(nullptr))));
  }
  impl_->scene = rtcNewScene(impl_->device);
  for (RaycastSurface& surface : surfaces) {
    const assets::TriangleMesh& mesh = surface.mesh_W;
    if (mesh.num_faces() == 0) continue;
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), static_cast<size_t>(mesh.num_vertices())));
    for (int v = 0; v < mesh.num_vertices(); ++v)
      for (int k = 0; k < 3; ++k) vertices[3 * v + k] = static_cast<float>(mesh.vertices(k, v));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), static_cast<size_t>(mesh.num_faces())));
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(mesh.faces(k, f));
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
    rtcReleaseGeometry(geometry);
    if (impl_->surfaces.size() <= id) impl_->surfaces.resize(id + 1);
    impl_->surfaces[id] = std::move(surface);
  }
  rtcCommitScene(impl_->scene);
}

Eigen::Isometry3d CameraLookingAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W) {
  const Eigen::Vector3d forward = (target_W - eye_W).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-6) right = Eigen::Vector3d::UnitX();
  right.normalize();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << right, forward.cross(right), forward;
  X_WC.translation() = eye_W;
  return X_WC;
}

RaycastScene::~RaycastScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RaycastImage RaycastScene::Render(const assets::CameraIntrinsics& camera,
                                  const Eigen::Isometry3d& X_WC,
                                  const RaycastOptions& options) const {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0)) {
    throw InputError(
        fmt::format("ray cast: expected a positive image size and focal lengths, "
                    "found {}×{} px, fx {} fy {}",
                    camera.width, camera.height, camera.fx, camera.fy));
  }
  RaycastImage image;
  image.width = camera.width;
  image.height = camera.height;
  const size_t n = static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  image.depth.assign(n, 0.0f);
  image.label.assign(n, -1);
  image.rgb.resize(3 * n);
  const Eigen::Vector3d origin = X_WC.translation();
  const Eigen::Matrix3d R_WC = X_WC.linear();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const size_t i = static_cast<size_t>(v) * camera.width + u;
      // Through the pixel's centre; the ray's length per unit of camera z is 1.
      const Eigen::Vector3d d_C((u + 0.5 - camera.cx) / camera.fx,
                                (v + 0.5 - camera.cy) / camera.fy, 1.0);
      const Eigen::Vector3d d_W = R_WC * d_C;
      RTCRayHit hit{};
      hit.ray.org_x = static_cast<float>(origin.x());
      hit.ray.org_y = static_cast<float>(origin.y());
      hit.ray.org_z = static_cast<float>(origin.z());
      hit.ray.dir_x = static_cast<float>(d_W.x());
      hit.ray.dir_y = static_cast<float>(d_W.y());
      hit.ray.dir_z = static_cast<float>(d_W.z());
      hit.ray.tnear = 0;
      hit.ray.tfar = std::numeric_limits<float>::infinity();
      hit.ray.mask = ~0u;
      hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(impl_->scene, &context, &hit);
      Eigen::Vector3d colour = options.background;
      if (hit.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        const RaycastSurface& surface = impl_->surfaces[hit.hit.geomID];
        // tfar is in units of d_W, whose camera-z component is 1: it is the depth.
        image.depth[i] = hit.ray.tfar;
        image.label[i] = surface.label;
        const Eigen::Vector3d normal =
            Eigen::Vector3d(hit.hit.Ng_x, hit.hit.Ng_y, hit.hit.Ng_z).normalized();
        const double lambert = std::abs(normal.dot(d_W.normalized()));
        colour = surface.rgb * (options.ambient + (1 - options.ambient) * lambert);
      }
      for (int k = 0; k < 3; ++k) {
        image.rgb[3 * i + k] =
            static_cast<uint8_t>(std::lround(255 * std::clamp(colour[k], 0.0, 1.0)));
      }
    }
  }
  return image;
}

namespace {

void Write(const std::filesystem::path& path, const cv::Mat& mat) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), mat);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: cannot write the image: {}", path.string(), e.what()));
  }
  if (!ok) throw InputError(fmt::format("{}: cannot write the image", path.string()));
}

}  // namespace

void WriteRgbPng(const std::filesystem::path& path, const RaycastImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const size_t i = static_cast<size_t>(v) * image.width + u;
      // OpenCV stores BGR.
      mat.at<cv::Vec3b>(v, u) = {image.rgb[3 * i + 2], image.rgb[3 * i + 1], image.rgb[3 * i]};
    }
  }
  Write(path, mat);
}

RaycastImage ReadRgbPng(const std::filesystem::path& path) {
  const cv::Mat mat = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (mat.empty()) throw InputError(fmt::format("{}: missing or not an image", path.string()));
  RaycastImage image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.rgb.resize(3 * static_cast<size_t>(mat.cols) * mat.rows);
  for (int v = 0; v < mat.rows; ++v) {
    for (int u = 0; u < mat.cols; ++u) {
      const cv::Vec3b bgr = mat.at<cv::Vec3b>(v, u);
      const size_t i = static_cast<size_t>(v) * mat.cols + u;
      image.rgb[3 * i] = bgr[2];
      image.rgb[3 * i + 1] = bgr[1];
      image.rgb[3 * i + 2] = bgr[0];
    }
  }
  return image;
}

void WriteDepthPng(const std::filesystem::path& path, const RaycastImage& image) {
  cv::Mat mat(image.height, image.width, CV_16UC1);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const double mm = 1e3 * image.depth[static_cast<size_t>(v) * image.width + u];
      if (mm > 65535) {
        throw InputError(
            fmt::format("{}: depth {:.3f} m at pixel ({}, {}) is beyond 16-bit "
                        "millimetres (65.535 m)",
                        path.string(), mm / 1e3, u, v));
      }
      mat.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(mm));
    }
  }
  Write(path, mat);
}

void WriteMaskPng(const std::filesystem::path& path, const RaycastImage& image,
                  const std::vector<int>& labels) {
  cv::Mat mat(image.height, image.width, CV_8UC1);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const int label = image.label[static_cast<size_t>(v) * image.width + u];
      mat.at<uint8_t>(v, u) =
          std::find(labels.begin(), labels.end(), label) != labels.end() ? 255 : 0;
    }
  }
  Write(path, mat);
}

}  // namespace gd::render

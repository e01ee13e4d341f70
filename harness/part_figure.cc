#include "harness/part_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "assets/error.h"
#include "render/figures.h"

namespace gd::harness {
namespace {

// The object's triangles grouped by part: per piece, or per face when the
// labels are per face (faces numbered through the pieces in order).
std::map<std::string, assets::TriangleMesh> MeshPerPart(const assets::DexGraspNetObject& object) {
  std::map<std::string, assets::TriangleMesh> parts;
  size_t face_index = 0;
  for (size_t p = 0; p < object.pieces.size(); ++p) {
    const assets::TriangleMesh& piece = object.pieces[p];
    for (int f = 0; f < piece.faces.cols(); ++f, ++face_index) {
      const std::string label = !object.piece_labels.empty() ? object.piece_labels[p]
                                : face_index < object.face_labels.size()
                                    ? object.face_labels[face_index]
                                    : "";
      assets::TriangleMesh& mesh = parts[label];
      const int base = static_cast<int>(mesh.vertices.cols());
      mesh.vertices.conservativeResize(3, base + 3);
      mesh.faces.conservativeResize(3, mesh.faces.cols() + 1);
      for (int k = 0; k < 3; ++k)
        mesh.vertices.col(base + k) = piece.vertices.col(piece.faces(k, f));
      mesh.faces.col(mesh.faces.cols() - 1) = Eigen::Vector3i(base, base + 1, base + 2);
    }
  }
  return parts;
}

}  // namespace

PartFigure RenderPartFigure(const assets::DexGraspNetObject& object,
                            const PartFigureOptions& options) {
  if (object.piece_labels.empty() && object.face_labels.empty())
    throw InputError(fmt::format("{}: no part labels (parts.json) to draw", object.code));
  PartFigure figure;
  std::vector<render::RaycastSurface> surfaces;
  Eigen::AlignedBox3d box;
  int next = 0;
  for (const auto& [part, mesh] : MeshPerPart(object)) {
    const Eigen::Vector3d rgb = part.empty() ? render::kUnlabelledRgb : render::PartColour(next++);
    std::array<uint8_t, 3> colour;
    for (int c = 0; c < 3; ++c) colour[c] = static_cast<uint8_t>(std::lround(255 * rgb[c]));
    figure.legend.emplace_back(part.empty() ? "(no part)" : part, colour);
    surfaces.push_back({mesh, Eigen::Vector3d(colour[0], colour[1], colour[2]) / 255.0,
                        static_cast<int>(surfaces.size())});
    box.extend(mesh.Bounds());
  }
  const render::RaycastScene scene(std::move(surfaces));
  const int n = options.view_px;
  const double radius = 0.5 * box.diagonal().norm();
  // The whole object fits a 40° field of view from this distance.
  const double distance = radius / std::sin(20 * M_PI / 180) * 1.1;
  const double focal = 0.5 * n / std::tan(20 * M_PI / 180);
  const assets::CameraIntrinsics camera{n, n, focal, focal, n / 2.0, n / 2.0};

  std::vector<std::string> lines;
  for (const auto& [part, colour] : figure.legend) lines.push_back(part);
  if (object.tasks) {
    for (const assets::ObjectTask& task : object.tasks->tasks)
      lines.push_back(fmt::format("{} -> {}: {}", task.task, task.part, task.instruction));
  }
  const int line_px = 22;
  const int width = n * static_cast<int>(options.azimuths_deg.size());
  const int height = n + 10 + line_px * static_cast<int>(lines.size());
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t v = 0; v < options.azimuths_deg.size(); ++v) {
    const double a = options.azimuths_deg[v] * M_PI / 180, e = options.elevation_deg * M_PI / 180;
    const Eigen::Vector3d eye =
        box.center() + distance * Eigen::Vector3d(std::cos(e) * std::cos(a),
                                                  std::cos(e) * std::sin(a), std::sin(e));
    const render::RaycastImage view =
        scene.Render(camera, render::CameraLookingAt(eye, box.center()));
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (int k = 0; k < 3; ++k)
          canvas.at<cv::Vec3b>(y, static_cast<int>(v) * n + x)[k] =
              view.rgb[3 * (static_cast<size_t>(y) * n + x) + k];
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    const int y = n + 10 + line_px * static_cast<int>(i);
    if (i < figure.legend.size()) {
      const auto& c = figure.legend[i].second;
      cv::rectangle(canvas, cv::Rect(8, y, 16, 16), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    }
    cv::putText(canvas, lines[i], cv::Point(32, y + 14), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  figure.image.width = width;
  figure.image.height = height;
  figure.image.rgb.assign(canvas.data, canvas.data + canvas.total() * 3);
  return figure;
}

}  // namespace gd::harness

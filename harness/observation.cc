#include "harness/observation.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "assets/error.h"
#include "assets/yaml_input.h"
#include "render/raycast.h"

namespace gd::harness {

using assets::FailAtKey;
using assets::YamlAs;

ObservationOptions ParseObservationOptions(const YAML::Node& node, const std::string& source,
                                           const std::string& where,
                                           const std::filesystem::path& base_dir) {
  ObservationOptions options;
  if (!node.IsMap()) FailAtKey(source, node, where, "expected a mapping");
  assets::CheckYamlKeys(node,
                        {"width", "height", "focal", "distance", "azimuth_deg", "elevation_deg",
                         "noise", "perception", "capture"},
                        source, where);
  auto key = [&](const std::string& name) { return where + "." + name; };
  auto number = [&](const YAML::Node& n, const std::string& name, double& value, bool positive) {
    if (!n[name]) return;
    value = YamlAs<double>(n[name], source, key(name), "a number");
    if (!std::isfinite(value) || (positive && !(value > 0)))
      FailAtKey(source, n[name], key(name), fmt::format("expected > 0, found {}", value));
  };
  if (node["width"]) options.width = YamlAs<int>(node["width"], source, key("width"), "pixels");
  if (node["height"]) options.height = YamlAs<int>(node["height"], source, key("height"), "pixels");
  if (options.width < 8 || options.height < 8 || options.width > 4096 || options.height > 4096) {
    FailAtKey(source, node, where,
              fmt::format("expected width and height in 8..4096, found {}×{}", options.width,
                          options.height));
  }
  number(node, "focal", options.focal, true);
  number(node, "distance", options.distance, true);
  number(node, "azimuth_deg", options.azimuth_deg, false);
  number(node, "elevation_deg", options.elevation_deg, false);
  if (std::abs(options.elevation_deg) >= 90) {
    FailAtKey(source, node["elevation_deg"], key("elevation_deg"),
              fmt::format("expected -90 < elevation_deg < 90, found {}", options.elevation_deg));
  }
  if (const YAML::Node noise = node["noise"]) {
    const std::string where_noise = key("noise");
    if (noise.IsScalar()) {
      options.noise.model = YamlAs<std::string>(noise, source, where_noise, "a noise model");
    } else {
      assets::CheckYamlKeys(
          noise,
          {"model", "relative_sigma", "baseline", "disparity_step", "edge_jump", "edge_dropout"},
          source, where_noise);
      if (noise["model"])
        options.noise.model =
            YamlAs<std::string>(noise["model"], source, where_noise + ".model", "a noise model");
      auto field = [&](const char* name, double& value) {
        if (noise[name])
          value = YamlAs<double>(noise[name], source, where_noise + "." + name, "a number");
      };
      field("relative_sigma", options.noise.relative_sigma);
      field("baseline", options.noise.baseline);
      field("disparity_step", options.noise.disparity_step);
      field("edge_jump", options.noise.edge_jump);
      field("edge_dropout", options.noise.edge_dropout);
    }
    try {  // the model's own checks, reported at the key
      assets::CameraIntrinsics tiny{1, 1, 1, 1, 0, 0};
      render::ApplyDepthNoise(options.noise, tiny, {0.5f}, 0);
    } catch (const InputError& e) {
      FailAtKey(source, noise, where_noise, e.what());
    }
  }
  if (node["capture"]) {
    const std::filesystem::path path(
        YamlAs<std::string>(node["capture"], source, key("capture"), "a folder"));
    options.capture = path.is_absolute() ? path : (base_dir / path).lexically_normal();
  }
  if (node["perception"]) {
    options.perception =
        YamlAs<std::string>(node["perception"], source, key("perception"), "oracle");
    if (options.perception != "oracle") {
      FailAtKey(source, node["perception"], key("perception"),
                fmt::format("expected oracle (the renderer's labels; no segmenter provider is "
                            "wired in yet), found '{}'",
                            options.perception));
    }
  }
  return options;
}

void EmitObservationOptions(YAML::Emitter& out, const ObservationOptions& o) {
  out << YAML::BeginMap << YAML::Key << "width" << YAML::Value << o.width << YAML::Key << "height"
      << YAML::Value << o.height << YAML::Key << "focal" << YAML::Value << o.focal << YAML::Key
      << "distance" << YAML::Value << o.distance << YAML::Key << "azimuth_deg" << YAML::Value
      << o.azimuth_deg << YAML::Key << "elevation_deg" << YAML::Value << o.elevation_deg
      << YAML::Key << "noise" << YAML::Value << YAML::BeginMap << YAML::Key << "model"
      << YAML::Value << o.noise.model << YAML::Key << "relative_sigma" << YAML::Value
      << o.noise.relative_sigma << YAML::Key << "baseline" << YAML::Value << o.noise.baseline
      << YAML::Key << "disparity_step" << YAML::Value << o.noise.disparity_step << YAML::Key
      << "edge_jump" << YAML::Value << o.noise.edge_jump << YAML::Key << "edge_dropout"
      << YAML::Value << o.noise.edge_dropout << YAML::EndMap << YAML::Key << "perception"
      << YAML::Value << o.perception;
  if (!o.capture.empty()) out << YAML::Key << "capture" << YAML::Value << o.capture.string();
  out << YAML::EndMap;
}

Eigen::Isometry3d ObservationCamera_WC(const ObservationOptions& options,
                                       const std::vector<assets::TriangleMesh>& pieces_W) {
  Eigen::AlignedBox3d box;
  for (const assets::TriangleMesh& piece : pieces_W) box.extend(piece.Bounds());
  const double azimuth = options.azimuth_deg * M_PI / 180;
  const double elevation = options.elevation_deg * M_PI / 180;
  const Eigen::Vector3d direction(std::cos(elevation) * std::cos(azimuth),
                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return render::CameraLookingAt(box.center() + options.distance * direction, box.center());
}

assets::Observation RenderObservation(const ObservationOptions& options,
                                      const std::vector<assets::TriangleMesh>& pieces_W,
                                      std::optional<double> support_z, uint64_t seed) {
  constexpr int kObjectLabel = 1, kTableLabel = 2;
  std::vector<render::RaycastSurface> surfaces;
  for (const assets::TriangleMesh& piece : pieces_W)
    surfaces.push_back({piece, {0.75, 0.7, 0.6}, kObjectLabel});
  if (support_z) {
    assets::TriangleMesh table;
    const double z = *support_z, r = 2;
    table.vertices.resize(3, 4);
    table.vertices << -r, r, r, -r, -r, -r, r, r, z, z, z, z;
    table.faces.resize(3, 2);
    table.faces << 0, 0, 1, 2, 2, 3;
    surfaces.push_back({table, {0.55, 0.45, 0.35}, kTableLabel});
  }
  assets::Observation observation;
  observation.camera = {options.width, options.height,      options.focal,
                        options.focal, options.width / 2.0, options.height / 2.0};
  observation.X_WC = ObservationCamera_WC(options, pieces_W);
  const render::RaycastImage image =
      render::RaycastScene(std::move(surfaces)).Render(observation.camera, observation.X_WC);
  observation.depth = render::ApplyDepthNoise(options.noise, observation.camera, image.depth, seed);
  observation.rgb = image.rgb;
  observation.object_mask.resize(image.label.size());
  for (size_t i = 0; i < image.label.size(); ++i)
    observation.object_mask[i] = image.label[i] == kObjectLabel;
  observation.source = "rendered";
  observation.perception = options.perception;
  return observation;
}

}  // namespace gd::harness

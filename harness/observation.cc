#include "harness/observation.h"

#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <thread>

#include "assets/error.h"
#include "assets/yaml_input.h"
#include "harness/suite.h"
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
                         "more_views", "noise", "perception", "segmenter", "capture"},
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
  auto view_pose = [&](const YAML::Node& n, const std::string& at, ViewPose& view) {
    auto field = [&](const char* name, double& value, bool positive) {
      if (!n[name]) return;
      value = YamlAs<double>(n[name], source, at + name, "a number");
      if (!std::isfinite(value) || (positive && !(value > 0)))
        FailAtKey(source, n[name], at + name, fmt::format("expected > 0, found {}", value));
    };
    field("distance", view.distance, true);
    field("azimuth_deg", view.azimuth_deg, false);
    field("elevation_deg", view.elevation_deg, false);
    if (std::abs(view.elevation_deg) >= 90) {
      FailAtKey(source, n["elevation_deg"], at + "elevation_deg",
                fmt::format("expected -90 < elevation_deg < 90, found {}", view.elevation_deg));
    }
  };
  view_pose(node, where + ".", options.view);
  if (const YAML::Node views = node["more_views"]) {
    if (!views.IsSequence())
      FailAtKey(source, views, key("more_views"), "expected a list of views");
    for (size_t i = 0; i < views.size(); ++i) {
      const std::string at = fmt::format("{}.{}", key("more_views"), i);
      if (!views[i].IsMap())
        FailAtKey(source, views[i], at, "expected {distance, azimuth_deg, elevation_deg}");
      assets::CheckYamlKeys(views[i], {"distance", "azimuth_deg", "elevation_deg"}, source, at);
      ViewPose view = options.view;
      view_pose(views[i], at + ".", view);
      options.more_views.push_back(view);
    }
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
      auto field = [&](const char* name, double& value, double min, double max, const char* unit) {
        if (noise[name])
          value =
              assets::YamlNumberIn(noise[name], source, where_noise + "." + name, min, max, unit);
      };
      field("relative_sigma", options.noise.relative_sigma, 0, 1, "");
      field("baseline", options.noise.baseline, 1e-3, 1, "m");
      field("disparity_step", options.noise.disparity_step, 0, 10, "px");
      field("edge_jump", options.noise.edge_jump, 1e-4, 1, "m");
      field("edge_dropout", options.noise.edge_dropout, 0, 1, "");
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
        YamlAs<std::string>(node["perception"], source, key("perception"), "oracle or provider");
    if (options.perception != "oracle" && options.perception != "provider") {
      FailAtKey(source, node["perception"], key("perception"),
                fmt::format("expected oracle (the renderer's labels) or provider (the "
                            "segmenter's masks), found '{}'",
                            options.perception));
    }
  }
  if (node["segmenter"])
    options.segmenter = ParseProviderSpec(node["segmenter"], source, key("segmenter"));
  if ((options.perception == "provider") != options.segmenter.has_value()) {
    FailAtKey(source, node, where,
              options.segmenter ? "a segmenter is given but perception is not provider"
                                : "perception: provider needs a segmenter: {command: ...}");
  }
  return options;
}

void EmitObservationOptions(YAML::Emitter& out, const ObservationOptions& o) {
  out << YAML::BeginMap << YAML::Key << "width" << YAML::Value << o.width << YAML::Key << "height"
      << YAML::Value << o.height << YAML::Key << "focal" << YAML::Value << o.focal;
  auto view_pose = [&](const ViewPose& view) {
    out << YAML::Key << "distance" << YAML::Value << view.distance << YAML::Key << "azimuth_deg"
        << YAML::Value << view.azimuth_deg << YAML::Key << "elevation_deg" << YAML::Value
        << view.elevation_deg;
  };
  view_pose(o.view);
  if (!o.more_views.empty()) {
    out << YAML::Key << "more_views" << YAML::Value << YAML::BeginSeq;
    for (const ViewPose& view : o.more_views) {
      out << YAML::Flow << YAML::BeginMap;
      view_pose(view);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "noise" << YAML::Value << YAML::BeginMap << YAML::Key << "model"
      << YAML::Value << o.noise.model << YAML::Key << "relative_sigma" << YAML::Value
      << o.noise.relative_sigma << YAML::Key << "baseline" << YAML::Value << o.noise.baseline
      << YAML::Key << "disparity_step" << YAML::Value << o.noise.disparity_step << YAML::Key
      << "edge_jump" << YAML::Value << o.noise.edge_jump << YAML::Key << "edge_dropout"
      << YAML::Value << o.noise.edge_dropout << YAML::EndMap << YAML::Key << "perception"
      << YAML::Value << o.perception;
  if (o.segmenter) {
    out << YAML::Key << "segmenter" << YAML::Value;
    EmitProviderSpec(out, *o.segmenter);
  }
  if (!o.capture.empty()) out << YAML::Key << "capture" << YAML::Value << o.capture.string();
  out << YAML::EndMap;
}

Eigen::Isometry3d ObservationCamera_WC(const ViewPose& view,
                                       const std::vector<assets::TriangleMesh>& pieces_W) {
  Eigen::AlignedBox3d box;
  for (const assets::TriangleMesh& piece : pieces_W) box.extend(piece.Bounds());
  const double azimuth = view.azimuth_deg * M_PI / 180;
  const double elevation = view.elevation_deg * M_PI / 180;
  const Eigen::Vector3d direction(std::cos(elevation) * std::cos(azimuth),
                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return render::CameraLookingAt(box.center() + view.distance * direction, box.center());
}

assets::Observation RenderObservation(const ObservationOptions& options,
                                      const std::vector<assets::TriangleMesh>& pieces_W,
                                      std::optional<double> support_z, uint64_t seed,
                                      const std::vector<assets::TriangleMesh>& fixtures_W) {
  constexpr int kObjectLabel = 1, kTableLabel = 2;
  std::vector<render::RaycastSurface> surfaces;
  for (const assets::TriangleMesh& piece : pieces_W)
    surfaces.push_back({piece, {0.75, 0.7, 0.6}, kObjectLabel});
  for (const assets::TriangleMesh& piece : fixtures_W)
    surfaces.push_back({piece, {0.45, 0.55, 0.7}, kTableLabel});
  if (support_z) {
    assets::TriangleMesh table;
    const double z = *support_z, r = 2;
    table.vertices.resize(3, 4);
    table.vertices << -r, r, r, -r, -r, -r, r, r, z, z, z, z;
    table.faces.resize(3, 2);
    table.faces << 0, 0, 1, 2, 2, 3;
    surfaces.push_back({table, {0.55, 0.45, 0.35}, kTableLabel});
  }
  const render::RaycastScene scene(std::move(surfaces));
  auto render_view = [&](const ViewPose& pose, uint64_t view_seed) {
    assets::Observation view;
    view.camera = {options.width, options.height,      options.focal,
                   options.focal, options.width / 2.0, options.height / 2.0};
    view.X_WC = ObservationCamera_WC(pose, pieces_W);
    const render::RaycastImage image = scene.Render(view.camera, view.X_WC);
    view.depth = render::ApplyDepthNoise(options.noise, view.camera, image.depth, view_seed);
    view.rgb = image.rgb;
    view.object_mask.resize(image.label.size());
    for (size_t i = 0; i < image.label.size(); ++i)
      view.object_mask[i] = image.label[i] == kObjectLabel;
    view.source = "rendered";
    view.perception = "oracle";
    return view;
  };
  assets::Observation observation = render_view(options.view, seed);
  for (size_t i = 0; i < options.more_views.size(); ++i)
    observation.other_views.push_back(render_view(options.more_views[i], seed + 7919 * (i + 1)));
  return observation;
}

std::filesystem::path StoreObservation(const assets::Observation& observation,
                                       const std::filesystem::path& cache_dir) {
  std::string contents;
  for (const assets::Observation* view : observation.Views()) {
    const assets::CameraIntrinsics& k = view->camera;
    contents += fmt::format("{}|{}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{}|", k.width, k.height, k.fx,
                            k.fy, k.cx, k.cy, view->perception);
    for (int i = 0; i < 16; ++i) contents += fmt::format("{:.17g},", view->X_WC.matrix().data()[i]);
    contents.append(reinterpret_cast<const char*>(view->depth.data()),
                    view->depth.size() * sizeof(float));
    contents.append(view->object_mask.begin(), view->object_mask.end());
    contents.append(view->rgb.begin(), view->rgb.end());
  }
  const std::filesystem::path dir = cache_dir / "observations" / StableHash(contents);
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir / "done", ec)) return dir;
  // Written beside and renamed into place: concurrent trials never see half a folder.
  const std::filesystem::path partial =
      dir.string() + fmt::format(".partial-{}-{}", ::getpid(),
                                 std::hash<std::thread::id>()(std::this_thread::get_id()));
  std::filesystem::remove_all(partial, ec);
  assets::WriteObservationCapture(partial, observation);
  std::ofstream(partial / "done") << "";
  std::filesystem::rename(partial, dir, ec);
  if (ec) std::filesystem::remove_all(partial, ec);  // another writer won: its copy is the same
  return dir;
}

std::vector<std::vector<uint8_t>> AskMaskPerView(const ProviderSpec& provider,
                                                 const std::string& what,
                                                 const std::vector<assets::Observation>& views,
                                                 const nlohmann::json& request,
                                                 const std::string& file,
                                                 const std::filesystem::path& cache_dir) {
  std::vector<std::vector<uint8_t>> masks;
  for (size_t i = 0; i < views.size(); ++i) {
    nlohmann::json asked = request;
    asked["observation"] = StoreObservation(views[i], cache_dir).string();
    const int w = views[i].camera.width, h = views[i].camera.height;
    ProviderRunOptions options;
    options.cache_dir = cache_dir;
    options.validate = [&](const std::filesystem::path& out) -> std::string {
      try {
        assets::ReadMaskPng(out / file, w, h);
      } catch (const InputError& e) {
        return e.what();
      }
      return "";
    };
    const ProviderResult result = RunProvider(provider, asked, options);
    if (!result.ok()) {
      throw ProviderFailure(
          fmt::format("{} '{}' on view {}: {}{}", what, provider.name, i, result.reason,
                      result.stderr_tail.empty() ? "" : "; stderr: " + result.stderr_tail));
    }
    masks.push_back(assets::ReadMaskPng(result.out / file, w, h));
  }
  return masks;
}

void SegmentObservation(const ProviderSpec& segmenter, const std::string& object_category,
                        const std::filesystem::path& cache_dir, assets::Observation& observation) {
  std::vector<assets::Observation*> views = {&observation};
  for (assets::Observation& view : observation.other_views) views.push_back(&view);
  std::vector<assets::Observation> bare;
  for (const assets::Observation* view : views) {
    assets::Observation& one = bare.emplace_back(*view);
    one.other_views.clear();
    std::fill(one.object_mask.begin(), one.object_mask.end(), 0);
    one.perception = "none";
  }
  std::vector<std::vector<uint8_t>> masks = AskMaskPerView(
      segmenter, "segmenter", bare, {{"object", object_category}}, "mask.png", cache_dir);
  for (size_t i = 0; i < views.size(); ++i) {
    views[i]->object_mask = std::move(masks[i]);
    views[i]->perception = "provider:" + segmenter.name;
  }
}

}  // namespace gd::harness

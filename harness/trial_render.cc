#include "harness/trial_render.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "assets/error.h"
#include "assets/yaml_input.h"
#include "render/figures.h"
#include "render/mujoco_renderer.h"
#include "results/run_dir.h"
#include "results/run_store.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;
using assets::FailAtKey;
using assets::YamlAs;

// This thread's renderer for the last scene it rendered: trials of one
// (hand, object) come in runs, and a new mjr context uploads every mesh.
struct ThreadRenderer {
  std::shared_ptr<const assets::CompiledScene> scene;
  int width = 0, height = 0;
  std::unique_ptr<render::MujocoRenderer> renderer;
  assets::DataPtr data;
};

ThreadRenderer& RendererFor(const std::shared_ptr<const assets::CompiledScene>& scene,
                            const RenderSpec& spec) {
  // The EGL context first: thread_locals die in reverse order of
  // construction, so the mjr context below is freed while it is current.
  render::ThreadEglContext();
  thread_local ThreadRenderer cached;
  if (cached.scene != scene || cached.width != spec.width || cached.height != spec.height) {
    cached.renderer.reset();  // free the old mjr context before making the new one
    cached.data.reset();
    cached.scene.reset();
    render::MujocoRenderOptions options;
    options.geom_groups = render::VisibleGroups(scene->model.get(), render::GeomLabels(*scene));
    options.width = spec.width;
    options.height = spec.height;
    options.segmentation = spec.labels;
    cached.renderer = std::make_unique<render::MujocoRenderer>(scene->model.get(), options);
    cached.data.reset(mj_makeData(scene->model.get()));
    cached.scene = scene;
    cached.width = spec.width;
    cached.height = spec.height;
  }
  return cached;
}

void CopyPose(const mjModel* m, const mjData& from, mjData* to) {
  std::copy_n(from.qpos, m->nq, to->qpos);
  std::copy_n(from.mocap_pos, 3 * m->nmocap, to->mocap_pos);
  std::copy_n(from.mocap_quat, 4 * m->nmocap, to->mocap_quat);
}

void WriteLabelPng(const fs::path& path, const render::RaycastImage& image) {
  // label + 1 as grey values: 0 background, 1 other, 2 hand, 3 object, 4 part.
  render::RaycastImage shifted = image;
  for (size_t i = 0; i < shifted.label.size(); ++i) {
    const uint8_t value = static_cast<uint8_t>(image.label[i] + 1);
    std::fill_n(shifted.rgb.begin() + 3 * i, 3, value);
  }
  render::WriteRgbPng(path, shifted);
}

// The lowest point of `geoms` with every joint at qpos0 (the object at rest:
// W is its frame then), m; nullopt without geoms. Mesh geoms by their
// vertices, others by their bounding sphere.
std::optional<double> LowestPointAtRest(const mjModel* m, mjData* d,
                                        const std::vector<int>& geoms) {
  if (geoms.empty()) return std::nullopt;
  std::copy_n(m->qpos0, m->nq, d->qpos);
  mj_kinematics(m, d);
  double lowest = INFINITY;
  for (int g : geoms) {
    const Eigen::Map<const Eigen::Vector3d> p(d->geom_xpos + 3 * g);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const int mesh = m->geom_dataid[g];
    if (m->geom_type[g] != mjGEOM_MESH || mesh < 0) {
      lowest = std::min(lowest, p.z() - m->geom_rbound[g]);
      continue;
    }
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* x = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      lowest = std::min(lowest, (p + R * Eigen::Vector3d(x[0], x[1], x[2])).z());
    }
  }
  return lowest;
}

// The hand-object contacts at `d`'s poses (after mj_fwdPosition).
std::vector<Eigen::Vector3d> HandObjectContacts(const mjData* d, const std::vector<int>& labels) {
  std::vector<Eigen::Vector3d> points;
  auto is_object = [&](int g) {
    return labels[g] == render::kLabelObject || labels[g] == render::kLabelTaskPart;
  };
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool hand_object = (labels[c.geom1] == render::kLabelHand && is_object(c.geom2)) ||
                             (labels[c.geom2] == render::kLabelHand && is_object(c.geom1));
    if (hand_object) points.emplace_back(c.pos[0], c.pos[1], c.pos[2]);
  }
  return points;
}

}  // namespace

RenderSpec ParseRenderSpec(const YAML::Node& node, const std::string& source,
                           const std::string& where) {
  RenderSpec spec;
  if (!node.IsMap()) FailAtKey(source, node, where, "expected a mapping");
  assets::CheckYamlKeys(node,
                        {"enabled", "width", "height", "fovy", "cameras", "margin", "state",
                         "depth", "labels", "video", "video_camera", "video_fps"},
                        source, where);
  auto key = [&](const char* name) { return where + "." + name; };
  if (node["enabled"])
    spec.enabled = YamlAs<bool>(node["enabled"], source, key("enabled"), "true or false");
  if (node["width"]) spec.width = YamlAs<int>(node["width"], source, key("width"), "an integer");
  if (node["height"])
    spec.height = YamlAs<int>(node["height"], source, key("height"), "an integer");
  if (node["fovy"]) spec.fovy_deg = YamlAs<double>(node["fovy"], source, key("fovy"), "degrees");
  if (node["margin"])
    spec.margin = YamlAs<double>(node["margin"], source, key("margin"), "a number");
  if (node["state"])
    spec.state = YamlAs<std::string>(node["state"], source, key("state"), "final or grasp");
  if (node["depth"])
    spec.depth = YamlAs<bool>(node["depth"], source, key("depth"), "true or false");
  if (node["labels"])
    spec.labels = YamlAs<bool>(node["labels"], source, key("labels"), "true or false");
  if (node["video"])
    spec.video = YamlAs<bool>(node["video"], source, key("video"), "true or false");
  if (node["video_camera"])
    spec.video_camera =
        YamlAs<std::string>(node["video_camera"], source, key("video_camera"), "a camera name");
  if (node["video_fps"])
    spec.video_fps =
        YamlAs<double>(node["video_fps"], source, key("video_fps"), "frames per second");
  if (node["cameras"]) {
    spec.cameras = YamlAs<std::vector<std::string>>(node["cameras"], source, key("cameras"),
                                                    "a list of camera names");
  }
  if (spec.width < 1 || spec.height < 1 || spec.width > 8192 || spec.height > 8192) {
    FailAtKey(
        source, node, where,
        fmt::format("expected width and height in 1..8192, found {}×{}", spec.width, spec.height));
  }
  if (!(spec.fovy_deg > 0 && spec.fovy_deg < 180))
    FailAtKey(source, node["fovy"], key("fovy"),
              fmt::format("expected 0 < fovy < 180, found {}", spec.fovy_deg));
  if (!(spec.margin > 0))
    FailAtKey(source, node["margin"], key("margin"),
              fmt::format("expected > 0, found {}", spec.margin));
  if (spec.state != "final" && spec.state != "grasp")
    FailAtKey(source, node["state"], key("state"),
              fmt::format("expected final or grasp, found '{}'", spec.state));
  if (!(spec.video_fps > 0))
    FailAtKey(source, node["video_fps"], key("video_fps"),
              fmt::format("expected > 0, found {}", spec.video_fps));
  std::vector<std::string> all = spec.cameras;
  all.push_back(spec.video_camera);
  for (const std::string& name : all) {
    try {
      render::OrbitRig(Eigen::Vector3d::Zero(), 1, {name}, render::CenteredIntrinsics(2, 2, 45));
    } catch (const render::RenderError& e) {
      FailAtKey(source, node["cameras"], key("cameras"), e.what());
    }
  }
  return spec;
}

void EmitRenderSpec(YAML::Emitter& out, const RenderSpec& spec) {
  out << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << spec.enabled;
  out << YAML::Key << "width" << YAML::Value << spec.width;
  out << YAML::Key << "height" << YAML::Value << spec.height;
  out << YAML::Key << "fovy" << YAML::Value << spec.fovy_deg;
  out << YAML::Key << "cameras" << YAML::Value << YAML::Flow << spec.cameras;
  out << YAML::Key << "margin" << YAML::Value << spec.margin;
  out << YAML::Key << "state" << YAML::Value << spec.state;
  out << YAML::Key << "depth" << YAML::Value << spec.depth;
  out << YAML::Key << "labels" << YAML::Value << spec.labels;
  out << YAML::Key << "video" << YAML::Value << spec.video;
  out << YAML::Key << "video_camera" << YAML::Value << spec.video_camera;
  out << YAML::Key << "video_fps" << YAML::Value << spec.video_fps;
  out << YAML::EndMap;
}

std::vector<int> TaskPartGeoms(const assets::CompiledScene& scene,
                               const std::vector<std::string>& piece_labels,
                               const std::string& part) {
  std::vector<int> geoms;
  if (part.empty()) return geoms;
  const std::vector<int>& object_geoms = scene.layout.object_geoms;
  for (size_t i = 0; i < piece_labels.size() && i < object_geoms.size(); ++i)
    if (piece_labels[i] == part) geoms.push_back(object_geoms[i]);
  return geoms;
}

SimulationRecorder::SimulationRecorder(const mjModel* m, double frames_per_second)
    : nq_(m->nq), period_(1 / frames_per_second) {}

void SimulationRecorder::OnStep(const mjData& d) {
  // Each pull direction restarts from the squeeze's end, back in time: a frame
  // at each restart, then one a period.
  if (d.time < last_time_) next_time_ = d.time;
  last_time_ = d.time;
  if (d.time + 1e-12 < next_time_) return;
  next_time_ += period_;
  qpos_.emplace_back(d.qpos, d.qpos + nq_);
}

void RenderTrialViews(const RenderSpec& spec, const TrialRenderInput& input,
                      nlohmann::ordered_json& details) {
  const auto start = std::chrono::steady_clock::now();
  nlohmann::ordered_json info;
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  try {
    if (!input.scene || input.final_state == nullptr)
      throw InputError("RenderTrialViews: expected a scene and its final state");
    ThreadRenderer& r = RendererFor(input.scene, spec);
    const assets::CompiledScene& scene = *input.scene;
    const mjModel* m = scene.model.get();
    mjData* d = r.data.get();
    const std::vector<int> object_geoms =
        input.scene_has_object ? scene.layout.object_geoms : std::vector<int>();
    const bool cloud =
        input.cloud_W != nullptr && input.cloud_rgb != nullptr && input.cloud_W->cols() > 0;
    render::FigureDecor decor;
    std::set<std::string> part_names(input.piece_labels.begin(), input.piece_labels.end());
    part_names.erase("");
    for (size_t i = 0; i < input.piece_labels.size() && i < object_geoms.size(); ++i) {
      const auto part = part_names.find(input.piece_labels[i]);
      if (part != part_names.end())
        decor.geom_rgb[object_geoms[i]] =
            render::PartColour(static_cast<int>(std::distance(part_names.begin(), part)));
    }
    decor.ground_z = LowestPointAtRest(m, d, object_geoms);
    if (!decor.ground_z && cloud) decor.ground_z = input.cloud_W->row(2).minCoeff();

    CopyPose(m, *input.final_state, d);
    if (spec.state == "grasp") {
      if (!input.grasp) throw InputError("render.state: grasp, but the trial has no grasp");
      assets::SetHandState(scene, *input.grasp, d);
    }
    mj_fwdPosition(m, d);  // kinematics and the contacts to mark
    info["platform"] = r.renderer->description();
    const std::vector<int> labels = render::GeomLabels(scene, input.part_geoms);
    Eigen::Vector3d center;
    double radius = 0;
    if (object_geoms.empty() && cloud) {
      const Eigen::Vector3d lo = input.cloud_W->rowwise().minCoeff(),
                            hi = input.cloud_W->rowwise().maxCoeff();
      center = (lo + hi) / 2;
      radius = (hi - lo).norm() / 2;
    } else {
      std::tie(center, radius) = render::BoundingBall(m, d, object_geoms);
    }
    decor.ground_center_W = center;
    decor.ground_half_extent_m = 20 * radius;  // past the cameras, which stand ~4 radii off
    if (scene.layout.support_geom >= 0) decor.hidden_geoms.push_back(scene.layout.support_geom);
    if (!input.scene_has_object)
      decor.hidden_geoms.insert(decor.hidden_geoms.end(), scene.layout.object_geoms.begin(),
                                scene.layout.object_geoms.end());
    const std::vector<Eigen::Vector3d> contacts = HandObjectContacts(d, labels);
    info["contacts_marked"] = contacts.size();
    const int point_px = std::max(1, spec.width / 320);
    const int marker_px = std::max(3, spec.width / 120);
    const assets::CameraIntrinsics k =
        render::CenteredIntrinsics(spec.width, spec.height, spec.fovy_deg);
    const fs::path dir = input.out / "renders" / input.trial_id;
    for (const render::RigCamera& camera :
         render::OrbitRig(center, radius, spec.cameras, k, spec.margin)) {
      render::RaycastImage image = r.renderer->Render(d, camera, &labels, {}, &decor);
      if (cloud && object_geoms.empty())
        render::DrawPoints(image, camera, *input.cloud_W, *input.cloud_rgb, point_px);
      render::DrawMarkers(image, camera, contacts, {0.85, 0.05, 0.05}, marker_px);
      const fs::path base = dir / camera.name;
      render::WriteRgbPng(base.string() + ".png", image);
      files.push_back((fs::path("renders") / input.trial_id / (camera.name + ".png")).string());
      if (!spec.depth && !spec.labels) continue;
      const render::RaycastImage plain = r.renderer->Render(d, camera, &labels);
      if (spec.depth) {
        render::WriteDepthPng(base.string() + "_depth.png", plain);
        files.push_back(
            (fs::path("renders") / input.trial_id / (camera.name + "_depth.png")).string());
      }
      if (spec.labels) {
        WriteLabelPng(base.string() + "_label.png", plain);
        files.push_back(
            (fs::path("renders") / input.trial_id / (camera.name + "_label.png")).string());
      }
    }
    if (!input.matches.empty() && input.grasp) {
      // TaskGrasp's figure: the scan as points where there is one, the grasp
      // and its matches open, in the paper's colours.
      std::vector<assets::HandState> grasps = {*input.grasp};
      grasps.insert(grasps.end(), input.matches.begin(), input.matches.end());
      render::FigureDecor figure = decor;
      if (cloud)
        figure.hidden_geoms.insert(figure.hidden_geoms.end(), object_geoms.begin(),
                                   object_geoms.end());
      std::vector<Eigen::Vector3d> tints = render::TaskGraspFigureTints();
      for (size_t i = tints.size(); i < grasps.size(); ++i)
        tints.push_back(render::FigureTint(int(i)));
      for (const render::RigCamera& camera :
           render::OrbitRig(center, radius, spec.cameras, k, spec.margin)) {
        render::RaycastImage image =
            render::RenderGraspsFigure(*r.renderer, scene, grasps, camera, d, tints, &figure);
        if (cloud) render::DrawPoints(image, camera, *input.cloud_W, *input.cloud_rgb, point_px);
        const std::string name = camera.name + "_matches.png";
        render::WriteRgbPng(dir / name, image);
        files.push_back((fs::path("renders") / input.trial_id / name).string());
      }
    }
    if (spec.video && input.video != nullptr && !input.video->frames().empty()) {
      // The camera stays where the rig puts it at the trial's end: a still
      // camera shows the object moving against the hand.
      const render::RigCamera camera =
          render::OrbitRig(center, radius, {spec.video_camera}, k, spec.margin).front();
      std::vector<render::RaycastImage> frames;
      for (const std::vector<double>& qpos : input.video->frames()) {
        std::copy(qpos.begin(), qpos.end(), d->qpos);
        mj_kinematics(m, d);
        frames.push_back(r.renderer->Render(d, camera, &labels, {}, &decor));
      }
      render::WriteAnimation(dir / "video", frames, spec.video_fps);
      files.push_back((fs::path("renders") / input.trial_id / "video/animation.png").string());
      info["video_frames"] = frames.size();
    }
  } catch (const std::exception& e) {
    // Rendering is output, not a result: the trial stands without its views.
    info["warning"] = fmt::format("rendering failed: {}", e.what());
  }
  info["files"] = files;
  info["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  details["render"] = info;
}

std::vector<std::filesystem::path> WriteAcrossHandsFigures(const std::filesystem::path& dir,
                                                           const std::string& camera) {
  namespace fs = std::filesystem;
  std::vector<results::TrialRecord> records;
  try {
    records = results::OpenRun(dir).LoadAll();
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  using Key = std::tuple<std::string, std::string, std::string, std::string, std::string,
                         std::string, std::string>;
  std::map<Key, std::vector<const results::TrialRecord*>> groups;
  for (const results::TrialRecord& r : records) {
    if (fs::is_regular_file(dir / "renders" / r.trial_id / (camera + ".png")))
      groups[{r.benchmark, r.split, r.method, r.variant, r.demos, r.object, r.task}].push_back(&r);
  }
  if (groups.empty())
    throw InputError(
        fmt::format("{}: no trial has a '{}' view under renders/ (render.enabled, "
                    "render.cameras)",
                    dir.string(), camera));
  std::vector<fs::path> written;
  for (auto& [key, trials] : groups) {
    std::sort(trials.begin(), trials.end(),
              [](const auto* a, const auto* b) { return a->hand < b->hand; });
    std::vector<render::RaycastImage> tiles;
    std::vector<std::string> captions;
    for (const results::TrialRecord* r : trials) {
      tiles.push_back(render::ReadRgbPng(dir / "renders" / r->trial_id / (camera + ".png")));
      captions.push_back(fmt::format("{}: {}", r->hand, r->outcome));
    }
    const auto& [benchmark, split, method, variant, demos, object, task] = key;
    std::string name = fmt::format("{}_{}_{}_{}{}", object, task, method, variant,
                                   demos.empty() ? "" : "_" + demos);
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '-';
    const fs::path file = dir / "renders" / "figures" / (name + ".png");
    fs::create_directories(file.parent_path());
    render::WriteRgbPng(file, render::ComposeGrid(tiles, captions, static_cast<int>(tiles.size())));
    written.push_back(file);
  }
  return written;
}

}  // namespace gd::harness

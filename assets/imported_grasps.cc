#include "assets/imported_grasps.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "assets/error.h"

namespace gd::assets {
namespace {

using Json = nlohmann::json;

[[noreturn]] void Fail(const std::filesystem::path& path, int line, const std::string& key,
                       const std::string& message) {
  throw InputError(fmt::format("{}: line {}: {}{}", path.string(), line,
                               key.empty() ? "" : "key '" + key + "': ", message));
}

std::string Found(const Json& value) {
  std::string text = value.dump();
  return text.size() > 80 ? text.substr(0, 77) + "..." : text;
}

}  // namespace

std::vector<ImportedGrasp> ReadImportedGrasps(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot be read", path.string()));
  std::vector<ImportedGrasp> grasps;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    Json j;
    try {
      j = Json::parse(text);
    } catch (const Json::exception& e) {
      Fail(path, line, "", fmt::format("expected one JSON object per line: {}", e.what()));
    }
    if (!j.is_object()) Fail(path, line, "", "expected a JSON object, found " + Found(j));
    static const std::set<std::string> kKeys = {"schema",     "object",   "task",   "hand",
                                                "pose",       "grasp_id", "joints", "score",
                                                "seed_index", "scale",    "source"};
    for (const auto& [key, value] : j.items())
      if (!kKeys.count(key)) Fail(path, line, key, "unknown key (docs/imported.md lists the keys)");
    ImportedGrasp g;
    g.line = line;
    auto text_of = [&](const char* key, bool required) {
      if (!j.contains(key)) {
        if (required) Fail(path, line, key, "missing: expected a string");
        return std::string();
      }
      if (!j[key].is_string() || j[key].get<std::string>().empty())
        Fail(path, line, key, "expected a non-empty string, found " + Found(j[key]));
      return j[key].get<std::string>();
    };
    g.object = text_of("object", true);
    g.task = text_of("task", false);
    g.hand = text_of("hand", false);
    if (j.contains("grasp_id")) {
      if (j.contains("pose") || j.contains("joints"))
        Fail(path, line, "grasp_id", "a line gives a candidate's grasp_id or a pose, not both");
      if (!j["grasp_id"].is_number_integer() || j["grasp_id"].get<int64_t>() < 0 ||
          j["grasp_id"].get<int64_t>() > 1000000)
        Fail(path, line, "grasp_id",
             "expected a candidate id (an integer >= 0), found " + Found(j["grasp_id"]));
      g.grasp_id = j["grasp_id"].get<int>();
    }
    const Json& pose = j.contains("pose") ? j["pose"] : Json();
    const char* pose_form = "7 numbers [x, y, z, qw, qx, qy, qz] (m, a unit quaternion)";
    if (!g.grasp_id && (!pose.is_array() || pose.size() != 7))
      Fail(path, line, "pose", fmt::format("expected {}, found {}", pose_form, Found(pose)));
    double p[7] = {0, 0, 0, 1, 0, 0, 0};
    for (int i = 0; i < 7 && !g.grasp_id; ++i) {
      if (!pose[i].is_number() || !std::isfinite(pose[i].get<double>()))
        Fail(path, line, "pose", fmt::format("expected {}, found {}", pose_form, Found(pose)));
      p[i] = pose[i].get<double>();
    }
    const Eigen::Quaterniond q(p[3], p[4], p[5], p[6]);
    if (std::abs(q.norm() - 1) > 1e-3)
      Fail(path, line, "pose", fmt::format("the quaternion has norm {:.6f}, expected 1", q.norm()));
    g.X_OR.translation() << p[0], p[1], p[2];
    g.X_OR.linear() = q.normalized().toRotationMatrix();
    const Json& joints = j.contains("joints") || !g.grasp_id ? j["joints"] : Json::object();
    if (!joints.is_object())
      Fail(path, line, "joints",
           "expected an object of joint name to angle, found " + Found(joints));
    for (const auto& [name, value] : joints.items()) {
      if (!value.is_number() || !std::isfinite(value.get<double>()))
        Fail(path, line, "joints." + name, "expected a finite number, found " + Found(value));
      g.joints.emplace_back(name, value.get<double>());
    }
    if (j.contains("score")) {
      if (!j["score"].is_number() || !std::isfinite(j["score"].get<double>()))
        Fail(path, line, "score", "expected a finite number, found " + Found(j["score"]));
      g.score = j["score"].get<double>();
    }
    if (j.contains("seed_index")) {
      if (!j["seed_index"].is_number_integer() || j["seed_index"].get<int64_t>() < 0 ||
          j["seed_index"].get<int64_t>() > 1000)
        Fail(path, line, "seed_index",
             "expected an integer in [0, 1000], found " + Found(j["seed_index"]));
      g.seed_index = j["seed_index"].get<int>();
    }
    if (j.contains("scale")) {
      if (!j["scale"].is_number() || !(j["scale"].get<double>() > 0) ||
          !std::isfinite(j["scale"].get<double>()))
        Fail(path, line, "scale", "expected a positive number, found " + Found(j["scale"]));
      g.scale = j["scale"].get<double>();
    }
    grasps.push_back(std::move(g));
  }
  if (grasps.empty()) throw InputError(fmt::format("{}: holds no grasp", path.string()));
  return grasps;
}

const ImportedGrasp* FindImportedGrasp(const std::vector<ImportedGrasp>& grasps,
                                       const std::string& object, const std::string& task,
                                       const std::string& hand, int seed_index, double scale) {
  const ImportedGrasp* best = nullptr;
  auto rank = [&](const ImportedGrasp& g) {
    return std::make_pair(g.seed_index == seed_index, g.score.value_or(-INFINITY));
  };
  for (const ImportedGrasp& g : grasps) {
    if (g.object != object || (!g.task.empty() && g.task != task) ||
        (!g.hand.empty() && g.hand != hand))
      continue;
    // DexGraspNet's scales are given to two or three digits.
    if (g.scale && std::abs(*g.scale - scale) > 1e-3 * scale) continue;
    if (!best || rank(g) > rank(*best)) best = &g;
  }
  return best;
}

std::string ImportedGraspLine(const ImportedGrasp& grasp) {
  nlohmann::ordered_json j;
  j["object"] = grasp.object;
  if (!grasp.task.empty()) j["task"] = grasp.task;
  if (!grasp.hand.empty()) j["hand"] = grasp.hand;
  if (grasp.grasp_id) {
    j["grasp_id"] = *grasp.grasp_id;
  } else {
    const Eigen::Quaterniond q(grasp.X_OR.linear());
    const Eigen::Vector3d t = grasp.X_OR.translation();
    j["pose"] = {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
    j["joints"] = nlohmann::ordered_json::object();
    for (const auto& [name, value] : grasp.joints) j["joints"][name] = value;
  }
  if (grasp.score) j["score"] = *grasp.score;
  if (grasp.seed_index) j["seed_index"] = *grasp.seed_index;
  if (grasp.scale) j["scale"] = *grasp.scale;
  return j.dump();
}

}  // namespace gd::assets

#include "metrics/taskgrasp_protocol.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "assets/error.h"

namespace gd::metrics {
namespace {

using assets::kTaskGraspGraspsPerObject;
using assets::TaskGraspLabel;
using Json = nlohmann::json;
using Key = std::pair<std::string, std::string>;  // (object, task)

std::vector<double> NumberList(const Json& value, size_t expected, const char* key,
                               const std::string& where) {
  if (!value.is_array() || value.size() != expected) {
    throw InputError(fmt::format("{}: key '{}': expected a list of {} numbers, found {}", where,
                                 key, expected, value.dump()));
  }
  std::vector<double> out;
  for (const Json& item : value) {
    if (!item.is_number() || !std::isfinite(item.get<double>())) {
      throw InputError(
          fmt::format("{}: key '{}': expected finite numbers, found {}", where, key, item.dump()));
    }
    out.push_back(item.get<double>());
  }
  return out;
}

TaskGraspPrediction ParsePrediction(const std::string& line, const std::string& where) {
  Json j;
  try {
    j = Json::parse(line);
  } catch (const Json::exception& e) {
    throw InputError(fmt::format("{}: malformed JSON: {}", where, e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", where));
  TaskGraspPrediction p;
  for (const char* key : {"object", "task"}) {
    if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty()) {
      throw InputError(fmt::format("{}: key '{}': expected a non-empty string", where, key));
    }
  }
  p.object = j["object"].get<std::string>();
  p.task = j["task"].get<std::string>();
  const int shapes = j.contains("grasp_id") + j.contains("scores") + j.contains("pose");
  if (shapes != 1) {
    throw InputError(fmt::format(
        "{}: expected exactly one of 'grasp_id', 'scores', 'pose', found {}", where, shapes));
  }
  if (j.contains("grasp_id")) {
    const Json& id = j["grasp_id"];
    if (!id.is_number_integer() || id.get<int64_t>() < 0 ||
        id.get<int64_t>() >= kTaskGraspGraspsPerObject) {
      throw InputError(fmt::format("{}: key 'grasp_id': expected an integer in 0..{}, found {}",
                                   where, kTaskGraspGraspsPerObject - 1, id.dump()));
    }
    p.kind = TaskGraspPrediction::Kind::kGraspId;
    p.grasp_id = id.get<int>();
  } else if (j.contains("scores")) {
    p.kind = TaskGraspPrediction::Kind::kScores;
    p.scores = NumberList(j["scores"], kTaskGraspGraspsPerObject, "scores", where);
  } else {
    p.kind = TaskGraspPrediction::Kind::kPose;
    const std::vector<double> v = NumberList(j["pose"], 16, "pose", where);
    const Eigen::Matrix4d m =
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    constexpr double kTolerance = 1e-3;
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > kTolerance ||
        (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > kTolerance ||
        r.determinant() < 0) {
      throw InputError(fmt::format(
          "{}: key 'pose': expected a rigid transform (rotation, translation; last row 0 0 0 1)",
          where));
    }
    // Finite is not enough: a grasp 10³⁰⁰ m from its object breaks the
    // scene it is scored in, and no grasp of an object is 100 m from it.
    constexpr double kMaxOffset = 100;  // m
    const double offset = m.topRightCorner<3, 1>().lpNorm<Eigen::Infinity>();
    if (offset > kMaxOffset) {
      throw InputError(fmt::format(
          "{}: key 'pose': translation {:g} m from the object; expected at most {:g} m per axis",
          where, offset, kMaxOffset));
    }
    p.X_OG.linear() = r;
    p.X_OG.translation() = m.topRightCorner<3, 1>();
  }
  return p;
}

std::pair<double, double> Wilson95(int successes, int n) {
  if (n == 0) return {0, 0};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(successes) / n;
  const double denom = 1 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// Mean AP over the keys of `pools` that have a positive; {mean, count}.
std::pair<double, int> MeanAp(
    const std::map<std::string, std::vector<std::pair<double, bool>>>& pools) {
  double sum = 0;
  int count = 0;
  for (const auto& [key, pool] : pools) {
    if (const std::optional<double> ap = AveragePrecision(pool)) {
      sum += *ap;
      ++count;
    }
  }
  return {count > 0 ? sum / count : 0.0, count};
}

}  // namespace

std::vector<TaskGraspPrediction> ReadTaskGraspPredictions(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::vector<TaskGraspPrediction> predictions;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    predictions.push_back(ParsePrediction(line, fmt::format("{}:{}", path.string(), number)));
    predictions.back().line = number;
  }
  return predictions;
}

TaskGraspEvalSet BuildTaskGraspEvalSet(const std::vector<TaskGraspLabel>& train,
                                       const std::vector<TaskGraspLabel>& val,
                                       const std::vector<TaskGraspLabel>& test) {
  std::set<std::tuple<std::string, int, std::string>> train_positives;
  for (const TaskGraspLabel& l : train) {
    if (l.positive()) train_positives.emplace(l.object, l.grasp_id, l.task);
  }
  std::map<Key, std::map<int, int>> labels;
  TaskGraspEvalSet set;
  for (const auto* part : {&val, &test}) {
    for (const TaskGraspLabel& l : *part) {
      if (l.positive() && train_positives.count({l.object, l.grasp_id, l.task})) {
        ++set.removed_train_positives;
        continue;
      }
      labels[{l.object, l.task}].emplace(l.grasp_id, l.label);  // the first line counts
    }
  }
  for (auto& [key, by_id] : labels) {
    TaskGraspSample sample{key.first, key.second, {}, std::move(by_id)};
    for (const auto& [id, label] : sample.labels) {
      if (label == 1) sample.positives.insert(id);
    }
    if (!sample.positives.empty()) set.samples.push_back(std::move(sample));
  }
  return set;
}

double TaskGraspPoseDistance(const Eigen::Isometry3d& X_OA, const Eigen::Isometry3d& X_OB,
                             double rotation_length_scale) {
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d R_AB = X_OA.linear().transpose() * X_OB.linear();
  const double angle =
      std::min(Eigen::AngleAxisd(R_AB).angle(), Eigen::AngleAxisd(R_AB * flip).angle());
  return (X_OA.translation() - X_OB.translation()).norm() + rotation_length_scale * angle;
}

std::vector<std::pair<int, double>> NearestTaskGraspCandidates(
    const Eigen::Isometry3d& X_OG, const std::map<int, Eigen::Isometry3d>& candidates,
    double rotation_length_scale) {
  std::vector<std::pair<int, double>> matches;
  for (const auto& [id, X_OC] : candidates)
    matches.emplace_back(id, TaskGraspPoseDistance(X_OG, X_OC, rotation_length_scale));
  std::stable_sort(matches.begin(), matches.end(),
                   [](const auto& a, const auto& b) { return a.second < b.second; });
  return matches;
}

std::optional<double> AveragePrecision(const std::vector<std::pair<double, bool>>& scored) {
  std::vector<std::pair<double, bool>> sorted = scored;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  const auto total =
      std::count_if(sorted.begin(), sorted.end(), [](const auto& s) { return s.second; });
  if (total == 0) return std::nullopt;
  double ap = 0;
  double previous_recall = 0;
  int true_positives = 0;
  for (size_t i = 0; i < sorted.size(); ++i) {
    true_positives += sorted[i].second;
    if (i + 1 < sorted.size() && sorted[i + 1].first == sorted[i].first) continue;
    const double recall = static_cast<double>(true_positives) / total;
    const double precision = static_cast<double>(true_positives) / (i + 1);
    ap += (recall - previous_recall) * precision;
    previous_recall = recall;
  }
  return ap;
}

TaskGraspProtocolResult RunTaskGraspProtocol(const TaskGraspProtocolRequest& request) {
  const TaskGraspEvalSet& set = request.eval_set;
  std::map<Key, size_t> index;
  std::set<std::string> objects;
  std::set<std::string> tasks;
  for (size_t i = 0; i < set.samples.size(); ++i) {
    index[{set.samples[i].object, set.samples[i].task}] = i;
    objects.insert(set.samples[i].object);
    tasks.insert(set.samples[i].task);
  }

  TaskGraspProtocolResult result;
  std::vector<const TaskGraspPrediction*> chosen(set.samples.size(), nullptr);
  for (const TaskGraspPrediction& p : request.predictions) {
    const auto it = index.find({p.object, p.task});
    if (it == index.end()) {
      const char* reason = !objects.count(p.object) ? "unknown object"
                           : !tasks.count(p.task)   ? "unknown task"
                                                    : "not a sample";
      result.unknown.push_back({p.line, p.object, p.task, reason});
    } else if (chosen[it->second] != nullptr) {
      result.duplicates.push_back({p.line, p.object, p.task,
                                   fmt::format("duplicate of line {}", chosen[it->second]->line)});
    } else {
      chosen[it->second] = &p;
    }
  }

  std::map<std::string, std::vector<std::pair<double, bool>>> by_instance, by_class, by_task;
  int n_scored = 0;
  double chance_sum = 0;
  for (size_t i = 0; i < set.samples.size(); ++i) {
    const TaskGraspSample& sample = set.samples[i];
    TaskGraspSampleResult& r = result.samples.emplace_back();
    r.object = sample.object;
    r.task = sample.task;
    r.n_positives = static_cast<int>(sample.positives.size());
    chance_sum += static_cast<double>(r.n_positives) / kTaskGraspGraspsPerObject;
    const TaskGraspPrediction* p = chosen[i];
    if (p == nullptr) {
      result.missing.emplace_back(sample.object, sample.task);
      continue;
    }
    r.predicted = true;
    r.prediction_line = p->line;
    switch (p->kind) {
      case TaskGraspPrediction::Kind::kGraspId:
        r.chosen_id = p->grasp_id;
        break;
      case TaskGraspPrediction::Kind::kScores: {
        r.chosen_id = static_cast<int>(std::max_element(p->scores.begin(), p->scores.end()) -
                                       p->scores.begin());
        ++n_scored;
        const auto class_it = request.object_classes.find(sample.object);
        if (!request.object_classes.empty() && class_it == request.object_classes.end()) {
          throw InputError(fmt::format("object classes: no class for object '{}'", sample.object));
        }
        for (const auto& [id, label] : sample.labels) {
          const std::pair<double, bool> entry{p->scores[id], label == 1};
          by_instance[sample.object].push_back(entry);
          by_task[sample.task].push_back(entry);
          if (class_it != request.object_classes.end()) by_class[class_it->second].push_back(entry);
        }
        break;
      }
      case TaskGraspPrediction::Kind::kPose: {
        const auto cand = request.candidates.find(sample.object);
        if (cand == request.candidates.end() || cand->second.empty()) {
          throw InputError(fmt::format("{}:{}: no candidate grasps for object '{}' to match a pose",
                                       request.predictions_source, p->line, sample.object));
        }
        std::vector<std::pair<int, double>> matches = NearestTaskGraspCandidates(
            p->X_OG, cand->second, request.options.rotation_length_scale);
        r.chosen_id = matches.front().first;
        r.match_distance = matches.front().second;
        matches.resize(std::min<size_t>(matches.size(), std::max(request.options.top_matches, 1)));
        r.top_matches = std::move(matches);
        break;
      }
    }
    r.success = sample.positives.count(r.chosen_id) > 0;
    result.n_successes += r.success;
  }

  result.n_samples = static_cast<int>(set.samples.size());
  if (result.n_samples > 0) {
    result.rate = static_cast<double>(result.n_successes) / result.n_samples;
    result.chance_rate = chance_sum / result.n_samples;
  }
  result.rate_ci95 = Wilson95(result.n_successes, result.n_samples);
  if (n_scored > 0) {
    TaskGraspAveragePrecision ap;
    ap.n_samples_scored = n_scored;
    std::tie(ap.instance_map, ap.n_instances) = MeanAp(by_instance);
    std::tie(ap.task_map, ap.n_tasks) = MeanAp(by_task);
    if (!request.object_classes.empty()) {
      double class_map = 0;
      std::tie(class_map, ap.n_classes) = MeanAp(by_class);
      ap.class_map = class_map;
    }
    result.ap = ap;
  }
  return result;
}

TaskGraspEvalSet LoadTaskGraspEvalSet(const assets::TaskGraspDataset& dataset, char mode,
                                      int fold) {
  using assets::TaskGraspSplitPart;
  return BuildTaskGraspEvalSet(dataset.LoadSplit(mode, fold, TaskGraspSplitPart::kTrain),
                               dataset.LoadSplit(mode, fold, TaskGraspSplitPart::kVal),
                               dataset.LoadSplit(mode, fold, TaskGraspSplitPart::kTest));
}

std::map<std::string, std::map<int, Eigen::Isometry3d>> LoadTaskGraspCandidates(
    const assets::TaskGraspDataset& dataset, const TaskGraspEvalSet& eval_set) {
  std::map<std::string, std::map<int, Eigen::Isometry3d>> candidates;
  for (const TaskGraspSample& sample : eval_set.samples) {
    if (candidates.count(sample.object)) continue;
    auto& poses = candidates[sample.object];
    for (int id = 0; id < kTaskGraspGraspsPerObject; ++id) {
      poses[id] = dataset.LoadGrasp(sample.object, id);
    }
  }
  return candidates;
}

}  // namespace gd::metrics

#include "assets/taskgrasp.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/npy.h"
#include "assets/part_labels.h"
#include "assets/pickle.h"
#include "assets/py_value.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

bool ParseInt(std::string_view s, int& value) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

// Calls `parse(line, "file:n")` for every non-blank line, numbered from 1.
void ForEachLine(const fs::path& path,
                 const std::function<void(std::string_view, const std::string&)>& parse) {
  const std::string text = ReadFileBytes(path);
  int number = 0;
  for (std::string_view line : Split(text, '\n')) {
    ++number;
    if (Trim(line).empty()) continue;
    parse(Trim(line), fmt::format("{}:{}", path.string(), number));
  }
}

std::vector<TaskGraspLabel> ReadLabelFile(const fs::path& path) {
  std::vector<TaskGraspLabel> labels;
  ForEachLine(path, [&](std::string_view line, const std::string& where) {
    labels.push_back(ParseTaskGraspLabelLine(line, where));
  });
  return labels;
}

const char* PartFileName(TaskGraspSplitPart part) {
  switch (part) {
    case TaskGraspSplitPart::kTrain:
      return "train_split.txt";
    case TaskGraspSplitPart::kVal:
      return "val_split.txt";
    case TaskGraspSplitPart::kTest:
      return "test_split.txt";
  }
  return "";
}

}  // namespace

TaskGraspLabel ParseTaskGraspLabelLine(std::string_view line, const std::string& where) {
  const auto fail = [&](const std::string& why) -> TaskGraspLabel {
    throw InputError(fmt::format(
        "{}: expected '<object>-<grasp id>-<task>:<label>', {}; found '{}'", where, why, line));
  };
  const std::vector<std::string_view> halves = Split(line, ':');
  if (halves.size() != 2) return fail("one ':'");
  const std::vector<std::string_view> fields = Split(halves[0], '-');
  if (fields.size() != 3) return fail("three '-'-separated fields before ':'");
  TaskGraspLabel label;
  label.object = std::string(Trim(fields[0]));
  label.task = std::string(Trim(fields[2]));
  if (label.object.empty() || label.task.empty()) return fail("a non-empty object and task");
  if (!ParseInt(Trim(fields[1]), label.grasp_id) || label.grasp_id < 0 ||
      label.grasp_id >= kTaskGraspGraspsPerObject) {
    return fail(fmt::format("a grasp id in 0..{}", kTaskGraspGraspsPerObject - 1));
  }
  if (!ParseInt(Trim(halves[1]), label.label) ||
      (label.label != 1 && label.label != -1 && label.label != 0 && label.label != -2)) {
    return fail("a label 1, -1, 0 or -2");
  }
  return label;
}

TaskGraspDataset::TaskGraspDataset(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  if (!fs::is_directory(root_ / "scans", ec)) {
    throw InputError(
        fmt::format("{}: expected a TaskGrasp folder with 'scans/', found none", root_.string()));
  }
}

std::vector<std::string> TaskGraspDataset::ObjectIds() const {
  std::vector<std::string> ids;
  for (const auto& entry : fs::directory_iterator(root_ / "scans")) {
    if (entry.is_directory()) ids.push_back(entry.path().filename().string());
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

TaskGraspCloud TaskGraspDataset::LoadCloud(const std::string& object) const {
  const fs::path path = root_ / "scans" / object / "fused_pc_clean.npy";
  const NdArray array = ReadNpy(path);
  if (array.IsObject() || array.shape.size() != 2 || array.shape[1] != 6 || array.shape[0] < 1) {
    throw InputError(fmt::format("{}: expected a numeric (N, 6) array, N ≥ 1, found {} {}",
                                 path.string(), array.dtype, array.ShapeString()));
  }
  const std::vector<double> values = array.ToDoubles();
  const Eigen::Index n = array.shape[0];
  const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>> rows(values.data(), 6, n);
  TaskGraspCloud cloud;
  cloud.mean = rows.topRows<3>().rowwise().mean();
  cloud.points = rows.topRows<3>().colwise() - cloud.mean;
  cloud.colors = rows.bottomRows<3>() / 255.0;
  if (!cloud.points.allFinite()) {
    throw InputError(fmt::format("{}: non-finite coordinates", path.string()));
  }
  const fs::path parts = root_ / "scans" / object / "parts.json";
  std::error_code ec;
  if (fs::is_regular_file(parts, ec)) {
    PartLabels labels = ReadPartLabels(parts, "point", static_cast<size_t>(cloud.points.cols()));
    cloud.point_labels = std::move(labels.labels);
    cloud.part_names = std::move(labels.parts);
  }
  return cloud;
}

Eigen::Isometry3d TaskGraspDataset::LoadGrasp(const std::string& object, int grasp_id) const {
  const fs::path path =
      root_ / "scans" / object / "grasps" / std::to_string(grasp_id) / "grasp.npy";
  const NdArray array = ReadNpy(path);
  if (array.IsObject() || array.shape != std::vector<int64_t>{4, 4}) {
    throw InputError(fmt::format("{}: expected a numeric (4, 4) array, found {} {}", path.string(),
                                 array.dtype, array.ShapeString()));
  }
  const std::vector<double> values = array.ToDoubles();
  const Eigen::Matrix4d m =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(values.data());
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  // Released grasps are float32: anything much beyond that rounding is not a rigid pose.
  constexpr double kTolerance = 1e-3;
  if (!m.allFinite() || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > kTolerance ||
      (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > kTolerance ||
      r.determinant() < 0) {
    throw InputError(fmt::format("{}: expected a rigid 4×4 transform, found {}", path.string(),
                                 fmt::join(values, ", ")));
  }
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();
  X_OG.linear() = r;
  X_OG.translation() = m.topRightCorner<3, 1>();
  return X_OG;
}

std::vector<TaskGraspLabel> TaskGraspDataset::Labels() const {
  return ReadLabelFile(root_ / "task2_results.txt");
}

std::vector<TaskGraspStage1Entry> TaskGraspDataset::Stage1() const {
  std::vector<TaskGraspStage1Entry> entries;
  ForEachLine(root_ / "task1_results.txt", [&](std::string_view line, const std::string& where) {
    const std::vector<std::string_view> fields = Split(line, '-');
    const std::string_view verdict = fields.size() == 3 ? Trim(fields[2]) : "";
    TaskGraspStage1Entry entry;
    if (verdict == "True") {
      entry.label = TaskGraspStage1Label::kTrue;
    } else if (verdict == "Weak True") {
      entry.label = TaskGraspStage1Label::kWeakTrue;
    } else if (verdict == "False") {
      entry.label = TaskGraspStage1Label::kFalse;
    } else if (verdict == "Weak False") {
      entry.label = TaskGraspStage1Label::kWeakFalse;
    } else {
      throw InputError(fmt::format(
          "{}: expected '<object>-<task>-<True|Weak True|False|Weak False>', found '{}'", where,
          line));
    }
    entry.object = std::string(Trim(fields[0]));
    entry.task = std::string(Trim(fields[1]));
    if (entry.object.empty() || entry.task.empty()) {
      throw InputError(
          fmt::format("{}: expected a non-empty object and task, found '{}'", where, line));
    }
    entries.push_back(std::move(entry));
  });
  return entries;
}

std::optional<TaskGraspMesh> TaskGraspDataset::LoadMesh(const std::string& object,
                                                        const Eigen::Vector3d& mean) const {
  const fs::path folder = root_ / "scans" / object;
  std::error_code ec;
  if (!fs::is_regular_file(folder / "mesh.obj", ec)) return std::nullopt;
  TaskGraspMesh mesh;
  mesh.path = folder / "mesh.obj";
  mesh.pieces = ReadMeshGroups(mesh.path);
  for (TriangleMesh& piece : mesh.pieces) piece.vertices.colwise() -= mean;
  if (fs::is_regular_file(folder / "mesh_parts.json", ec)) {
    PartLabels labels = ReadMeshPartLabels(folder / "mesh_parts.json", mesh.pieces);
    (labels.per == "face" ? mesh.face_labels : mesh.piece_labels) = std::move(labels.labels);
  }
  return mesh;
}

std::map<std::string, std::map<std::string, std::string>> TaskGraspDataset::TaskParts() const {
  const fs::path path = root_ / "task_parts.json";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return {};
  const nlohmann::json doc = ReadJsonFile(path);
  if (!HasSchema(doc, 1) || !doc.contains("objects") ||
      !doc["objects"].is_object()) {
    throw InputError(fmt::format(
        "{}: expected {{\"schema\": 1, \"objects\": {{object: {{task: part}}}}}}", path.string()));
  }
  std::map<std::string, std::map<std::string, std::string>> parts;
  for (const auto& [object, tasks] : doc["objects"].items()) {
    if (!tasks.is_object()) {
      throw InputError(fmt::format("{}: key 'objects.{}': expected {{task: part}}, found {}",
                                   path.string(), object, tasks.dump()));
    }
    for (const auto& [task, part] : tasks.items()) {
      if (!part.is_string()) {
        throw InputError(fmt::format("{}: key 'objects.{}.{}': expected a part name, found {}",
                                     path.string(), object, task, part.dump()));
      }
      parts[object][task] = part.get<std::string>();
    }
  }
  return parts;
}

std::map<std::string, std::string> TaskGraspDataset::WordNetClasses() const {
  const fs::path path = root_ / "misc.pkl";
  const PyValue misc = Unpickle(ReadFileBytes(path), path.string());
  const auto fail = [&](const std::string& found) {
    throw InputError(fmt::format(
        "{}: expected a 4-tuple whose 4th item maps instance ids to WordNet synsets, found {}",
        path.string(), found));
  };
  if (misc.kind() != PyValue::Kind::kTuple && misc.kind() != PyValue::Kind::kList) {
    fail(misc.TypeName());
  }
  if (misc.Items().size() != 4) fail(fmt::format("{} items", misc.Items().size()));
  const PyValue& name2wn = misc.Items()[3];
  if (name2wn.kind() != PyValue::Kind::kDict)
    fail(fmt::format("a {} 4th item", name2wn.TypeName()));
  std::map<std::string, std::string> classes;
  for (const auto& [key, value] : name2wn.Entries()) {
    if (key.kind() != PyValue::Kind::kStr || value.kind() != PyValue::Kind::kStr) {
      fail(fmt::format("the entry {}: {}", key.DebugString(), value.DebugString()));
    }
    classes[key.AsString()] = value.AsString();
  }
  return classes;
}

std::string TaskGraspDataset::ClassOf(const std::string& object) const {
  const std::map<std::string, std::string> classes = WordNetClasses();
  const auto it = classes.find(object);
  if (it == classes.end()) {
    throw InputError(
        fmt::format("{}: no WordNet class for object '{}'", (root_ / "misc.pkl").string(), object));
  }
  return it->second;
}

std::vector<TaskGraspLabel> TaskGraspDataset::LoadSplit(char mode, int fold,
                                                        TaskGraspSplitPart part) const {
  if (mode != 't' && mode != 'o' && mode != 'i') {
    throw InputError(
        fmt::format("TaskGrasp split mode: expected 't', 'o' or 'i', found '{}'", mode));
  }
  if (fold < 0 || fold > 3) {
    throw InputError(fmt::format("TaskGrasp split fold: expected 0..3, found {}", fold));
  }
  return ReadLabelFile(root_ / "splits_final" / std::string(1, mode) / std::to_string(fold) /
                       PartFileName(part));
}

Eigen::Isometry3d X_TG() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << 0, 0, 1,  //
      0, 1, 0,            //
      -1, 0, 0;
  return X;
}

}  // namespace gd::assets

#include "assets/dexgraspnet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/npy.h"
#include "assets/part_labels.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

const char* kWristKeys[] = {"WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz"};
const char* kEnergyKeys[] = {"energy", "E_fc", "E_dis", "E_pen", "E_spen", "E_joints"};

bool IsWristKey(const std::string& key) {
  return std::find(std::begin(kWristKeys), std::end(kWristKeys), key) != std::end(kWristKeys);
}

}  // namespace

Eigen::Matrix3d RotationFromStaticXyz(double x, double y, double z) {
  return (Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(x, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

GraspRecord ParseGraspRecord(const PyValue& record, int index, const std::string& where) {
  GraspRecord grasp;
  grasp.index = index;
  if (record.kind() != PyValue::Kind::kDict) {
    throw InputError(fmt::format("{}: expected a dict with 'qpos' and 'scale', found {}", where,
                                 record.TypeName()));
  }
  const PyValue* qpos = record.Find("qpos");
  const PyValue* scale = record.Find("scale");
  if (qpos == nullptr || scale == nullptr) {
    grasp.invalid_reason =
        fmt::format("{}: missing key '{}'", where, qpos == nullptr ? "qpos" : "scale");
    return grasp;
  }
  grasp.scale = scale->AsDouble();
  if (qpos->kind() != PyValue::Kind::kDict) {
    throw InputError(fmt::format("{}: key 'qpos': expected a dict of joint names, found {}", where,
                                 qpos->TypeName()));
  }
  std::map<std::string, double> wrist;
  for (const auto& [key, value] : qpos->Entries()) {
    const std::string& name = key.AsString();
    const double v = value.AsDouble();
    if (!std::isfinite(v) && grasp.invalid_reason.empty()) {
      grasp.invalid_reason = fmt::format("{}: qpos['{}'] is {}", where, name, v);
    }
    if (IsWristKey(name))
      wrist[name] = v;
    else
      grasp.joints.emplace_back(name, v);
  }
  for (const char* key : kWristKeys) {
    if (!wrist.count(key) && grasp.invalid_reason.empty()) {
      grasp.invalid_reason = fmt::format("{}: qpos has no '{}'", where, key);
    }
  }
  if (!(grasp.scale > 0) && grasp.invalid_reason.empty()) {
    grasp.invalid_reason = fmt::format("{}: scale is {}, expected > 0", where, grasp.scale);
  }
  if (grasp.invalid_reason.empty()) {
    grasp.X_OR.translation() << wrist["WRJTx"], wrist["WRJTy"], wrist["WRJTz"];
    grasp.X_OR.linear() = RotationFromStaticXyz(wrist["WRJRx"], wrist["WRJRy"], wrist["WRJRz"]);
  }
  grasp.pre_validation = record.Find("qpos_st") != nullptr;
  for (const char* key : kEnergyKeys) {
    if (const PyValue* e = record.Find(key)) grasp.energies[key] = e->AsDouble();
  }
  return grasp;
}

std::vector<TriangleMesh> DexGraspNetObject::ScaledPieces(double scale) const {
  std::vector<TriangleMesh> scaled = pieces;
  for (TriangleMesh& piece : scaled) piece.vertices *= scale;
  return scaled;
}

DexGraspNetDataset::DexGraspNetDataset(fs::path root, fs::path annotations)
    : root_(std::move(root)), annotations_(std::move(annotations)) {
  std::error_code ec;
  if (!fs::is_directory(root_ / "meshdata", ec)) {
    throw InputError(
        fmt::format("{}: not a DexGraspNet tree: expected a 'meshdata' folder", root_.string()));
  }
}

std::vector<std::string> DexGraspNetDataset::ObjectCodes() const {
  std::vector<std::string> codes;
  for (const auto& entry : fs::directory_iterator(root_ / "meshdata")) {
    if (entry.is_directory()) codes.push_back(entry.path().filename().string());
  }
  std::sort(codes.begin(), codes.end());
  return codes;
}

fs::path DexGraspNetDataset::GraspFile(const std::string& code) const {
  return root_ / "dataset" / (code + ".npy");
}

bool DexGraspNetDataset::HasGrasps(const std::string& code) const {
  std::error_code ec;
  return fs::is_regular_file(GraspFile(code), ec);
}

DexGraspNetObject DexGraspNetDataset::LoadObject(const std::string& code) const {
  DexGraspNetObject object;
  object.code = code;
  object.mesh_path = root_ / "meshdata" / code / "coacd" / "decomposed.obj";
  object.pieces = ReadMeshGroups(object.mesh_path);
  std::error_code ec;
  auto annotation = [&](const char* name) {
    if (!annotations_.empty() && fs::is_regular_file(annotations_ / code / name, ec))
      return annotations_ / code / name;
    return object.mesh_path.parent_path() / name;
  };
  const fs::path parts = annotation("parts.json");
  if (fs::is_regular_file(parts, ec)) {
    PartLabels labels = ReadMeshPartLabels(parts, object.pieces);
    (labels.per == "face" ? object.face_labels : object.piece_labels) = std::move(labels.labels);
    object.part_names = std::move(labels.parts);
  }
  const fs::path tasks = annotation("tasks.json");
  if (fs::is_regular_file(tasks, ec)) object.tasks = ReadObjectTasks(tasks, object.part_names);
  return object;
}

std::vector<GraspRecord> DexGraspNetDataset::LoadGrasps(const std::string& code) const {
  const fs::path path = GraspFile(code);
  const NdArray array = ReadNpy(path);
  if (!array.IsObject()) {
    throw InputError(
        fmt::format("{}: expected an object array of grasp dicts, found dtype {} shape {}",
                    path.string(), array.dtype, array.ShapeString()));
  }
  // Released files are 1-D arrays of dicts; some tools save a 0-d array holding a list.
  std::vector<PyValue> records = array.objects;
  if (array.shape.empty() && records.size() == 1 && records[0].kind() != PyValue::Kind::kDict) {
    records = records[0].Items();
  }
  std::vector<GraspRecord> grasps;
  for (size_t i = 0; i < records.size(); ++i) {
    grasps.push_back(ParseGraspRecord(records[i], static_cast<int>(i),
                                      fmt::format("{}: record {}", path.string(), i)));
  }
  return grasps;
}

}  // namespace gd::assets

#include "assets/dexgraspbench.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <tuple>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/npy.h"
#include "assets/py_value.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

const char* kQposKeys[] = {"pregrasp_qpos", "grasp_qpos", "squeeze_qpos"};
const char* kUsedKeys[] = {"obj_pose",      "obj_scale",  "obj_path",
                           "pregrasp_qpos", "grasp_qpos", "squeeze_qpos"};

// Prefixes every message with the file and key, as the header promises.
struct KeyContext {
  const fs::path& file;
  const char* key;

  [[noreturn]] void Fail(const std::string& message) const {
    throw InputError(fmt::format("{}: key '{}': {}", file.string(), key, message));
  }
};

// The numbers of a 1-D numeric value: a NumPy array of rank 1 (or of one
// row, `(1, n)`, when `allow_row`), or a list/tuple of numbers.
std::vector<double> Numbers(const PyValue& value, const KeyContext& at, bool allow_row) {
  std::vector<double> numbers;
  if (value.kind() == PyValue::Kind::kNdArray) {
    const NdArray& array = value.AsNdArray();
    const bool vector =
        array.shape.size() == 1 || (allow_row && array.shape.size() == 2 && array.shape[0] == 1);
    if (!vector || array.dtype == "|b1") {
      at.Fail(fmt::format("expected a 1-D numeric array, found dtype {} shape {}", array.dtype,
                          array.ShapeString()));
    }
    try {
      numbers = array.ToDoubles();
    } catch (const InputError& e) {
      at.Fail(e.what());
    }
  } else if (value.kind() == PyValue::Kind::kList || value.kind() == PyValue::Kind::kTuple) {
    for (const PyValue& item : value.Items()) {
      if (item.kind() != PyValue::Kind::kInt && item.kind() != PyValue::Kind::kFloat) {
        at.Fail(fmt::format("expected a list of numbers, found an element {}", item.TypeName()));
      }
      numbers.push_back(item.AsDouble());
    }
  } else {
    at.Fail(fmt::format("expected a 1-D numeric array, found {}", value.TypeName()));
  }
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (!std::isfinite(numbers[i])) at.Fail(fmt::format("element {} is {}", i, numbers[i]));
  }
  return numbers;
}

// MuJoCo's free-joint layout: position, then a wxyz quaternion MuJoCo
// normalises itself, so only a zero one is meaningless.
Eigen::Isometry3d PoseFromQpos(const std::vector<double>& q, const KeyContext& at) {
  Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
  if (!(quat.norm() > 1e-12)) {
    at.Fail(
        fmt::format("the quaternion (elements 3..6, wxyz) is [{}, {}, {}, {}], expected a "
                    "non-zero one",
                    q[3], q[4], q[5], q[6]));
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << q[0], q[1], q[2];
  X.linear() = quat.normalized().toRotationMatrix();
  return X;
}

double Scale(const PyValue& value, const KeyContext& at) {
  double scale = 0;
  switch (value.kind()) {
    case PyValue::Kind::kInt:
    case PyValue::Kind::kFloat:
      scale = value.AsDouble();
      break;
    case PyValue::Kind::kNdArray: {
      const NdArray& array = value.AsNdArray();
      if (array.size() != 1 || array.IsObject() || array.dtype == "|b1") {
        at.Fail(fmt::format("expected a number, found an array of dtype {} shape {}", array.dtype,
                            array.ShapeString()));
      }
      scale = array.ToDoubles()[0];
      break;
    }
    default:
      at.Fail(fmt::format("expected a number, found {}", value.TypeName()));
  }
  if (!(std::isfinite(scale) && scale > 0)) {
    at.Fail(fmt::format("expected a finite number > 0, found {}", scale));
  }
  return scale;
}

// Volume enclosed by a triangle mesh: the sum of the tetrahedra from the
// origin to each face, positive when faces wind outward.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

double JsonNumber(const nlohmann::json& j, const char* key, const fs::path& file) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(fmt::format("{}: missing key '{}'", file.string(), key));
  if (!it->is_number() || !(it->get<double>() > 0)) {
    throw InputError(fmt::format("{}: key '{}': expected a number > 0, found {}", file.string(),
                                 key, it->dump()));
  }
  return it->get<double>();
}

Eigen::Vector3d JsonVector3(const nlohmann::json& j, const char* key, const fs::path& file) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(fmt::format("{}: missing key '{}'", file.string(), key));
  const bool ok = it->is_array() && it->size() == 3 &&
                  std::all_of(it->begin(), it->end(), [](const auto& x) { return x.is_number(); });
  if (!ok) {
    throw InputError(
        fmt::format("{}: key '{}': expected 3 numbers, found {}", file.string(), key, it->dump()));
  }
  return Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
}

MeshProcessInfo ReadMeshProcessInfo(const fs::path& file) {
  const nlohmann::json j = ReadJsonFile(file);
  if (!j.is_object()) {
    throw InputError(
        fmt::format("{}: expected a JSON object, found {}", file.string(), j.type_name()));
  }
  MeshProcessInfo info;
  info.mass = JsonNumber(j, "mass", file);
  info.density = JsonNumber(j, "density", file);
  info.scale = JsonNumber(j, "scale", file);
  info.gravity_center = JsonVector3(j, "gravity_center", file);
  info.obb = JsonVector3(j, "obb", file);
  return info;
}

}  // namespace

DexGraspBenchGrasp ReadDexGraspBenchGrasp(const fs::path& file) {
  const NdArray array = ReadNpy(file);
  if (!array.IsObject() || !array.shape.empty() || array.objects.size() != 1 ||
      array.objects[0].kind() != PyValue::Kind::kDict) {
    throw InputError(fmt::format(
        "{}: expected np.save of a dict (a 0-d object array), found dtype {} shape {}{}",
        file.string(), array.dtype, array.ShapeString(),
        array.IsObject() && array.objects.size() == 1
            ? fmt::format(" holding a {}", array.objects[0].TypeName())
            : ""));
  }
  const PyValue& dict = array.objects[0];
  auto require = [&](const char* key) -> const PyValue& {
    const PyValue* value = dict.Find(key);
    if (value == nullptr) throw InputError(fmt::format("{}: missing key '{}'", file.string(), key));
    return *value;
  };

  DexGraspBenchGrasp grasp;
  grasp.source = file;

  const KeyContext pose_at{file, "obj_pose"};
  const std::vector<double> pose = Numbers(require("obj_pose"), pose_at, /*allow_row=*/true);
  if (pose.size() != 7) {
    pose_at.Fail(fmt::format("expected 7 numbers [x y z qw qx qy qz], found {}", pose.size()));
  }
  grasp.X_WO = PoseFromQpos(pose, pose_at);

  grasp.obj_scale = Scale(require("obj_scale"), KeyContext{file, "obj_scale"});

  const PyValue& path = require("obj_path");
  if (path.kind() != PyValue::Kind::kStr) {
    KeyContext{file, "obj_path"}.Fail(fmt::format("expected a str, found {}", path.TypeName()));
  }
  grasp.obj_path = path.AsString();

  DexGraspBenchHandPose* poses[] = {&grasp.pregrasp, &grasp.grasp, &grasp.squeeze};
  size_t length = 0;
  for (int k = 0; k < 3; ++k) {
    const KeyContext at{file, kQposKeys[k]};
    const std::vector<double> q = Numbers(require(kQposKeys[k]), at, /*allow_row=*/false);
    if (q.size() < 7) {
      at.Fail(fmt::format(
          "expected ≥ 7 numbers (root position, root quaternion wxyz, joint angles), found {}",
          q.size()));
    }
    if (k > 0 && q.size() != length) {
      at.Fail(fmt::format("{} numbers, but '{}' has {}", q.size(), kQposKeys[0], length));
    }
    length = q.size();
    poses[k]->X_WR = PoseFromQpos(q, at);
    poses[k]->joints.assign(q.begin() + 7, q.end());
  }

  for (const auto& [key, value] : dict.Entries()) {
    const std::string name = key.kind() == PyValue::Kind::kStr ? key.AsString() : key.DebugString();
    if (std::find(std::begin(kUsedKeys), std::end(kUsedKeys), name) == std::end(kUsedKeys)) {
      grasp.extra_keys.push_back(name);
    }
  }
  return grasp;
}

std::vector<DexGraspBenchGraspFile> ListDexGraspBenchGrasps(const fs::path& graspdata) {
  std::error_code ec;
  if (!fs::is_directory(graspdata, ec)) {
    throw InputError(fmt::format(
        "{}: not a folder: expected DexGraspBench's graspdata/<obj_id>/<subdir>/<i>.npy",
        graspdata.string()));
  }
  std::vector<DexGraspBenchGraspFile> files;
  for (const auto& object : fs::directory_iterator(graspdata)) {
    if (!object.is_directory()) continue;
    for (const auto& subdir : fs::directory_iterator(object.path())) {
      if (!subdir.is_directory()) continue;
      for (const auto& entry : fs::directory_iterator(subdir.path())) {
        if (!entry.is_regular_file() || entry.path().extension() != ".npy") continue;
        const std::string stem = entry.path().stem().string();
        int index = -1;
        const auto [end, error] = std::from_chars(stem.data(), stem.data() + stem.size(), index);
        if (stem.empty() || error != std::errc() || end != stem.data() + stem.size() || index < 0) {
          throw InputError(
              fmt::format("{}: expected a grasp file named <i>.npy, i ≥ 0", entry.path().string()));
        }
        files.push_back({entry.path(), object.path().filename().string(),
                         subdir.path().filename().string(), index});
      }
    }
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
    return std::tie(a.obj_id, a.subdir, a.index) < std::tie(b.obj_id, b.subdir, b.index);
  });
  return files;
}

std::vector<TriangleMesh> DexGraspBenchObject::ScaledPieces(double obj_scale) const {
  std::vector<TriangleMesh> scaled = pieces;
  for (TriangleMesh& piece : scaled) piece.vertices *= obj_scale;
  return scaled;
}

DexGraspBenchObject ReadMeshProcessObject(const fs::path& folder) {
  DexGraspBenchObject object;
  object.folder = folder;
  const fs::path meshes = folder / "urdf" / "meshes";
  std::error_code ec;
  if (!fs::is_directory(meshes, ec)) {
    throw InputError(fmt::format("{}: not a MeshProcess object folder: expected urdf/meshes/*.obj",
                                 folder.string()));
  }
  for (const auto& entry : fs::directory_iterator(meshes)) {
    if (entry.is_regular_file() && entry.path().extension() == ".obj") {
      object.piece_files.push_back(entry.path());
    }
  }
  if (object.piece_files.empty()) {
    throw InputError(fmt::format("{}: no .obj convex pieces", meshes.string()));
  }
  std::sort(object.piece_files.begin(), object.piece_files.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  for (const fs::path& file : object.piece_files) object.pieces.push_back(ReadMesh(file));
  object.info = ReadMeshProcessInfo(folder / "info" / "simplified.json");
  return object;
}

fs::path ResolveDexGraspBenchObject(const fs::path& obj_path, const fs::path& root) {
  // "assets/DGNObj/x/" has an empty filename(); the last named component is wanted.
  fs::path last;
  for (const fs::path& part : obj_path.lexically_normal()) {
    if (!part.empty() && part != "." && part != "..") last = part;
  }
  std::vector<fs::path> tried = {root / obj_path};
  if (!last.empty() && root / last != tried[0]) tried.push_back(root / last);
  std::error_code ec;
  for (const fs::path& candidate : tried) {
    if (!obj_path.empty() && fs::is_directory(candidate, ec)) return candidate;
  }
  std::string list;
  for (const fs::path& candidate : tried) list += (list.empty() ? "" : ", ") + candidate.string();
  throw InputError(fmt::format("object '{}': no folder at {}", obj_path.string(), list));
}

double DexGraspBenchObjectDensity(const MeshProcessInfo& info, double obj_scale, double obj_mass) {
  const double obj_coef = info.mass / (info.density * std::pow(info.scale, 3));
  if (!(std::isfinite(obj_scale) && obj_scale > 0) || !(std::isfinite(obj_coef) && obj_coef > 0) ||
      !(std::isfinite(obj_mass) && obj_mass > 0)) {
    throw InputError(fmt::format(
        "DexGraspBench object density: expected obj_scale, obj_mass and simplified.json's "
        "mass/(density·scale³) finite and > 0, found {}, {} and {}",
        obj_scale, obj_mass, obj_coef));
  }
  return obj_mass / (obj_coef * std::pow(obj_scale, 3));
}

double DexGraspBenchObjectMass(const DexGraspBenchObject& object, double obj_scale,
                               double obj_mass) {
  const double density = DexGraspBenchObjectDensity(object.info, obj_scale, obj_mass);
  double volume = 0;
  for (const TriangleMesh& piece : object.pieces) volume += std::abs(SignedVolume(piece));
  return density * volume * std::pow(obj_scale, 3);
}

}  // namespace gd::assets

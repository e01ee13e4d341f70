#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/object_task.h"
#include "assets/py_value.h"

namespace gd::assets {

// One grasp of a DexGraspNet record file (`dataset/<code>.npy`).
struct GraspRecord {
  int index = 0;     // position in the file
  double scale = 0;  // the object is the normalised mesh times this
  // The hand's root (ShadowHand `robot0:palm`, Allegro `base_link`) in the
  // object frame O, metres: WRJT{x,y,z} and R = Rz(WRJRz)·Ry(WRJRy)·Rx(WRJRx).
  Eigen::Isometry3d X_OR = Eigen::Isometry3d::Identity();
  // Joint angles (rad) under the dataset's names (`robot0:FFJ3`, `joint_0.0`), in record order.
  std::vector<std::pair<std::string, double>> joints;
  // Pre-validation records also carry the initial pose and the energies.
  bool pre_validation = false;
  std::map<std::string, double> energies;  // E_fc, E_dis, E_pen, E_spen, E_joints, energy
  // Non-empty when the record cannot be used (a missing key, a NaN); the
  // other records of the file stay usable.
  std::string invalid_reason;
};

// R = Rz(z)·Ry(y)·Rx(x): DexGraspNet's static x-y-z Euler angles.
Eigen::Matrix3d RotationFromStaticXyz(double x, double y, double z);

// Parses one record dict; `where` names it in messages ("file.npy: record 7").
GraspRecord ParseGraspRecord(const PyValue& record, int index, const std::string& where);

// One object: CoACD's convex pieces of the normalised mesh (about the unit
// sphere), and a part label per piece when `parts.json` sits beside them.
struct DexGraspNetObject {
  std::string code;
  std::filesystem::path mesh_path;
  std::vector<TriangleMesh> pieces;
  // From parts.json beside the mesh: a label per piece, or per face (then
  // piece_labels is empty); both empty without the file.
  std::vector<std::string> piece_labels;
  std::vector<std::string> face_labels;
  std::vector<std::string> part_names;
  // From tasks.json (beside parts.json); none without the file.
  std::optional<ObjectTasks> tasks;

  std::vector<TriangleMesh> ScaledPieces(double scale) const;
};

// A DexGraspNet tree: `meshdata/<code>/coacd/decomposed.obj` and
// `dataset/<code>.npy`. The embedded mini suite uses the same layout.
class DexGraspNetDataset {
 public:
  // Throws gd::InputError when `root` has no `meshdata` folder.
  // `annotations`, when set, holds `<code>/parts.json` and `<code>/tasks.json`,
  // read instead of the ones beside the mesh (labels kept apart from a
  // read-only dataset).
  explicit DexGraspNetDataset(std::filesystem::path root, std::filesystem::path annotations = {});

  const std::filesystem::path& root() const { return root_; }
  std::vector<std::string> ObjectCodes() const;  // sorted
  bool HasGrasps(const std::string& code) const;
  std::filesystem::path GraspFile(const std::string& code) const;

  DexGraspNetObject LoadObject(const std::string& code) const;
  // Every record of `dataset/<code>.npy`. A malformed file throws; a bad
  // record is returned with its invalid_reason set.
  std::vector<GraspRecord> LoadGrasps(const std::string& code) const;

 private:
  std::filesystem::path root_, annotations_;
};

}  // namespace gd::assets

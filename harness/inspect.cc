#include "harness/inspect.h"

#include <fmt/format.h>

#include <map>
#include <set>

#include "assets/dexgraspnet.h"
#include "assets/error.h"
#include "assets/hand_model.h"
#include "assets/npy.h"
#include "assets/object_set.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

std::string Bounds(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d lo = box.min(), hi = box.max(), size = box.sizes();
  return fmt::format(
      "[{:.4f} {:.4f} {:.4f}] .. [{:.4f} {:.4f} {:.4f}] (size {:.4f} x {:.4f} x {:.4f})", lo.x(),
      lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), size.x(), size.y(), size.z());
}

std::string DescribeRecords(const std::vector<assets::GraspRecord>& grasps) {
  std::map<double, int> scales;
  int invalid = 0, pre_validation = 0;
  std::set<size_t> joint_counts;
  for (const assets::GraspRecord& g : grasps) {
    if (!g.invalid_reason.empty()) {
      ++invalid;
      continue;
    }
    scales[g.scale]++;
    pre_validation += g.pre_validation;
    joint_counts.insert(g.joints.size());
  }
  std::string out = fmt::format("{} grasp records", grasps.size());
  std::string scale_list;
  for (const auto& [scale, count] : scales)
    scale_list += fmt::format("{}{:g} ({})", scale_list.empty() ? "" : ", ", scale, count);
  if (!scale_list.empty()) out += "; scales " + scale_list;
  for (size_t n : joint_counts) out += fmt::format("; {} joints", n);
  if (pre_validation) out += fmt::format("; {} pre-validation (with energies)", pre_validation);
  if (invalid) {
    out += fmt::format("; {} invalid, first: {}", invalid,
                       std::find_if(grasps.begin(), grasps.end(), [](const auto& g) {
                         return !g.invalid_reason.empty();
                       })->invalid_reason);
  }
  return out;
}

std::string DescribeMeshGroups(const std::vector<assets::TriangleMesh>& pieces) {
  int vertices = 0, faces = 0;
  Eigen::AlignedBox3d box;
  for (const assets::TriangleMesh& p : pieces) {
    vertices += p.num_vertices();
    faces += p.num_faces();
    box.extend(p.Bounds());
  }
  return fmt::format("{} pieces, {} vertices, {} triangles, bounds {}", pieces.size(), vertices,
                     faces, Bounds(box));
}

std::string DescribeRealObject(const assets::RealObject& object) {
  std::string out = fmt::format("  {} ({})\n    files: ", object.code, object.form);
  for (size_t i = 0; i < object.files.size() && i < 3; ++i)
    out += (i ? ", " : "") + object.files[i].filename().string();
  if (object.files.size() > 3) out += fmt::format(", ... ({} in all)", object.files.size());
  out += fmt::format("\n    unit: {:g} m per unit, from {}\n    pieces: {}: {}\n",
                     object.meters_per_unit, object.unit_source, object.pieces_source,
                     DescribeMeshGroups(object.pieces));
  if (!object.piece_labels.empty()) {
    std::map<std::string, int> counts;
    for (const std::string& label : object.piece_labels) counts[label]++;
    std::string parts;
    for (const std::string& part : object.part_names)
      parts += fmt::format("{}{} ({} pieces)", parts.empty() ? "" : ", ", part, counts[part]);
    out += fmt::format("    parts: {}; from {}\n", parts, object.labels_source);
  } else {
    out += "    parts: none (no parts.json or regions.yaml)\n";
  }
  if (object.tasks) {
    std::string tasks;
    for (const assets::ObjectTask& t : object.tasks->tasks)
      tasks += fmt::format("{}{} ({})", tasks.empty() ? "" : ", ", t.task, t.part);
    out += fmt::format("    category: {}; tasks: {}\n", object.tasks->category, tasks);
  } else {
    out += "    tasks: none (no tasks.json)\n";
  }
  out +=
      object.mass
          ? fmt::format("    mass: {:.4f} kg, centre of mass [{:.4f} {:.4f} {:.4f}] m, from {}\n",
                        object.mass->mass_kg, object.mass->p_OC.x(), object.mass->p_OC.y(),
                        object.mass->p_OC.z(), object.mass_source)
          : std::string("    mass: the protocol's density (the object has no Inertia.yaml)\n");
  double worst = 0;
  int worst_piece = -1;
  for (size_t i = 0; i < object.hulls.size(); ++i) {
    if (object.hulls[i].Excess() > worst) {
      worst = object.hulls[i].Excess();
      worst_piece = static_cast<int>(i);
    }
  }
  out += worst_piece < 0 ? std::string("    hulls: every piece convex\n")
                         : fmt::format("    hulls: largest excess {:.1f}% (piece {})\n",
                                       100 * worst, worst_piece);
  for (const std::string& w : object.warnings) out += "    warning: " + w + "\n";
  return out;
}

}  // namespace

std::string InspectAssets(const fs::path& path, const fs::path& annotations) {
  std::error_code ec;
  if (fs::is_directory(path / "meshdata", ec)) {
    const assets::DexGraspNetDataset dataset(path, annotations);
    const std::vector<std::string> codes = dataset.ObjectCodes();
    std::string out =
        fmt::format("DexGraspNet layout at {}: {} objects\n", path.string(), codes.size());
    for (const std::string& code : codes) {
      const assets::DexGraspNetObject object = dataset.LoadObject(code);
      out += fmt::format("  {}\n    mesh: {}\n", code, DescribeMeshGroups(object.pieces));
      const bool per_face = !object.face_labels.empty();
      if (per_face || !object.piece_labels.empty()) {
        std::map<std::string, int> counts;
        for (const std::string& label : per_face ? object.face_labels : object.piece_labels)
          counts[label]++;
        std::string parts;
        for (const auto& [label, n] : counts) {
          parts += fmt::format("{}{} ({} {})", parts.empty() ? "" : ", ", label, n,
                               per_face ? "faces" : "pieces");
        }
        out += "    parts: " + parts + "\n";
      }
      out += "    grasps: " +
             (dataset.HasGrasps(code) ? DescribeRecords(dataset.LoadGrasps(code))
                                      : std::string("none")) +
             "\n";
    }
    return out;
  }
  if (fs::is_directory(path, ec)) {
    const assets::ObjectSet set(path, annotations);
    if (assets::HoldsObject(path)) {
      // One object's folder; --annotations is that object's annotation folder.
      fs::path folder = path.lexically_normal();
      if (folder.filename().empty()) folder = folder.parent_path();
      const assets::RealObject object =
          assets::ObjectSet(folder.parent_path(),
                            annotations.empty() ? fs::path() : annotations.parent_path())
              .LoadObject(folder.filename().string());
      return fmt::format("object folder {}\n", path.string()) + DescribeRealObject(object);
    }
    const std::vector<std::string> codes = set.ObjectCodes();
    if (codes.empty())
      throw InputError(fmt::format(
          "{}: holds no object (expected coacd/decomposed.obj, an MJCF or URDF, or OBJ/STL/PLY "
          "meshes, here or in its folders)",
          path.string()));
    std::string out = fmt::format("object set at {}: {} objects\n", path.string(), codes.size());
    for (const std::string& code : codes) out += DescribeRealObject(set.LoadObject(code));
    return out;
  }
  if (fs::is_regular_file(path, ec)) {
    if (path.extension() == ".npy") {
      const assets::NdArray array = assets::ReadNpy(path);
      std::string out = fmt::format("{}: NumPy array, dtype {}, shape {}\n", path.string(),
                                    array.dtype, array.ShapeString());
      if (array.IsObject() && !array.objects.empty() &&
          array.objects[0].kind() == assets::PyValue::Kind::kDict &&
          array.objects[0].Find("qpos")) {
        std::vector<assets::GraspRecord> grasps;
        for (size_t i = 0; i < array.objects.size(); ++i) {
          grasps.push_back(
              assets::ParseGraspRecord(array.objects[i], static_cast<int>(i),
                                       fmt::format("{}: record {}", path.string(), i)));
        }
        out += "  " + DescribeRecords(grasps) + "\n";
      }
      return out;
    }
    const std::vector<assets::TriangleMesh> groups = assets::ReadMeshGroups(path);
    std::string out = fmt::format("{}: {}\n", path.string(), DescribeMeshGroups(groups));
    for (const assets::TriangleMesh& g : groups) {
      out +=
          fmt::format("  {}: {} vertices, {} triangles\n", g.name, g.num_vertices(), g.num_faces());
    }
    return out;
  }
  throw InputError(fmt::format("{}: no such file or folder", path.string()));
}

std::string InspectHand(const std::string& name_or_path, const assets::HandLoadOptions& options) {
  const assets::HandModel hand = assets::LoadHand(name_or_path, options);
  std::string out =
      fmt::format("hand '{}' from {}\n  root body: {}\n  mass: {:.3f} kg\n  joints ({}):\n",
                  hand.name, hand.source, hand.root_body, hand.TotalMass(), hand.joints.size());
  for (const assets::HandJoint& j : hand.joints) {
    const char* unit = j.is_slide ? "m" : "rad";
    out += j.limited ? fmt::format("    {:<16} {} [{:+.4f}, {:+.4f}] {}\n", j.name,
                                   j.is_slide ? "slide" : "hinge", j.lower, j.upper, unit)
                     : fmt::format("    {:<16} {} unlimited ({})\n", j.name,
                                   j.is_slide ? "slide" : "hinge", unit);
  }
  out += fmt::format("  fingertips ({}):\n", hand.fingertips.size());
  for (const assets::Fingertip& t : hand.fingertips) {
    out += fmt::format("    {:<8} body {} at [{:+.4f} {:+.4f} {:+.4f}]\n", t.finger, t.body,
                       t.p_BT.x(), t.p_BT.y(), t.p_BT.z());
  }
  const Eigen::Vector3d o = hand.X_RG.translation(), x = hand.X_RG.linear().col(0),
                        z = hand.X_RG.linear().col(2);
  out += fmt::format(
      "  grasp frame in root: origin [{:+.4f} {:+.4f} {:+.4f}], fingers +x [{:+.3f} {:+.3f} "
      "{:+.3f}], "
      "approach +z [{:+.3f} {:+.3f} {:+.3f}]\n",
      o.x(), o.y(), o.z(), x.x(), x.y(), x.z(), z.x(), z.y(), z.z());
  out += fmt::format("  contact candidates: {}\n", hand.contact_candidates.size());
  for (const auto& [dataset, aliases] : hand.joint_aliases) {
    out += fmt::format("  joint aliases for {}: {}\n", dataset, aliases.size());
  }
  for (const std::string& note : hand.notes) out += "  note: " + note + "\n";
  return out;
}

}  // namespace gd::harness

#include "assets/object_set.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <map>
#include <numeric>
#include <set>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/mujoco_util.h"
#include "assets/part_labels.h"
#include "assets/part_regions.h"
#include "assets/scene.h"
#include "assets/yaml_input.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsMeshFile(const fs::path& path) {
  const std::string ext = Lower(path.extension().string());
  return ext == ".obj" || ext == ".stl" || ext == ".ply";
}

std::vector<fs::path> SortedEntries(const fs::path& folder) {
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  return entries;
}

// What a folder holds, in the order of precedence of docs/objects.md.
struct ObjectSource {
  std::string form;  // "" when the folder is no object
  std::vector<fs::path> files;
};

ObjectSource DetectSource(const fs::path& folder) {
  std::error_code ec;
  if (fs::is_regular_file(folder / "coacd" / "decomposed.obj", ec))
    return {"dexgraspnet", {folder / "coacd" / "decomposed.obj"}};
  std::vector<fs::path> models, meshes, named_mesh;
  for (const fs::path& p : SortedEntries(folder)) {
    if (!fs::is_regular_file(p, ec)) continue;
    const std::string ext = Lower(p.extension().string());
    if (ext == ".xml" || ext == ".urdf") models.push_back(p);
    if (IsMeshFile(p)) {
      meshes.push_back(p);
      if (Lower(p.stem().string()) == "mesh") named_mesh.push_back(p);
    }
  }
  if (models.size() > 1) {
    throw InputError(fmt::format("{}: {} model files ({}, {}, ...): expected one MJCF or URDF",
                                 folder.string(), models.size(), models[0].filename().string(),
                                 models[1].filename().string()));
  }
  if (models.size() == 1) {
    return {Lower(models[0].extension().string()) == ".urdf" ? "urdf" : "mjcf", models};
  }
  if (named_mesh.size() > 1) {
    throw InputError(
        fmt::format("{}: {} files named mesh.*: expected one", folder.string(), named_mesh.size()));
  }
  if (!named_mesh.empty()) return {"mesh", named_mesh};
  if (meshes.size() == 1) return {"mesh", meshes};
  if (meshes.size() > 1) return {"pieces", meshes};
  return {};
}

void CollectObjects(const fs::path& root, const fs::path& folder, int depth,
                    std::vector<std::string>& codes) {
  if (depth > 0) {
    if (HoldsObject(folder)) {
      codes.push_back(fs::relative(folder, root).generic_string());
      return;
    }
  }
  if (depth >= 6) return;
  std::error_code ec;
  for (const fs::path& p : SortedEntries(folder))
    if (fs::is_directory(p, ec)) CollectObjects(root, p, depth + 1, codes);
}

Eigen::Vector3d Vector3At(const YAML::Node& node, const std::string& source,
                          const std::string& key) {
  if (!node.IsDefined()) FailAtKey(source, node, key, "missing: expected [x, y, z]");
  if (!node.IsSequence() || node.size() != 3)
    FailAtKey(source, node, key, fmt::format("expected [x, y, z], found '{}'", YamlText(node)));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    v[i] = YamlNumberIn<double>(node[i], source, fmt::format("{}[{}]", key, i), -1e3, 1e3);
  }
  return v;
}

}  // namespace

MassProperties ReadInertiaYaml(const fs::path& path) {
  const std::string source = path.string();
  const YAML::Node doc = LoadYaml(ReadFileBytes(path), source);
  if (!doc.IsMap()) FailAtKey(source, doc, "", "expected a mapping with the key OBJECT");
  const YAML::Node object = doc["OBJECT"];
  if (!object.IsDefined() || !object.IsMap())
    FailAtKey(source, doc, "OBJECT", "expected a mapping with MASS, COM_WRT_MESH, INERTIA_WRT_COM");
  MassProperties mass;
  mass.mass_kg = YamlNumberIn<double>(object["MASS"], source, "OBJECT.MASS", 1e-6, 1e4, "kg");
  mass.p_OC = Vector3At(object["COM_WRT_MESH"], source, "OBJECT.COM_WRT_MESH");
  const YAML::Node inertia = object["INERTIA_WRT_COM"];
  const std::string key = "OBJECT.INERTIA_WRT_COM";
  if (!inertia.IsDefined()) FailAtKey(source, inertia, key, "missing: expected a 3x3 matrix");
  if (!inertia.IsSequence() || inertia.size() != 3)
    FailAtKey(source, inertia, key,
              fmt::format("expected a 3x3 matrix, found '{}'", YamlText(inertia)));
  for (int r = 0; r < 3; ++r)
    mass.I_C.row(r) = Vector3At(inertia[r], source, fmt::format("{}[{}]", key, r));
  if (!mass.I_C.isApprox(mass.I_C.transpose(), 1e-6))
    FailAtKey(source, inertia, key, "expected a symmetric matrix");
  const Eigen::Vector3d principal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(mass.I_C).eigenvalues();
  const double tolerance = 1e-9 * principal.cwiseAbs().maxCoeff();
  if (!(principal.minCoeff() > 0) || principal[0] + principal[1] < principal[2] - tolerance) {
    FailAtKey(source, inertia, key,
              fmt::format("expected a physical inertia (positive principal moments, each at most "
                          "the sum of the others), found principal moments [{:.3g} {:.3g} {:.3g}]",
                          principal[0], principal[1], principal[2]));
  }
  return mass;
}

namespace {

// The mesh with vertices at the same position merged: readers that keep
// texture seams (OBJ) split a surface where its UVs do.
TriangleMesh WeldCoincidentVertices(const TriangleMesh& mesh) {
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const std::array<double, 3> key = {mesh.vertices(0, v), mesh.vertices(1, v),
                                       mesh.vertices(2, v)};
    remap[v] = index_of.emplace(key, static_cast<int>(index_of.size())).first->second;
  }
  TriangleMesh welded;
  welded.name = mesh.name;
  welded.vertices.resize(3, index_of.size());
  for (const auto& [key, index] : index_of) welded.vertices.col(index) << key[0], key[1], key[2];
  welded.faces = mesh.faces.unaryExpr([&](int v) { return remap[v]; });
  return welded;
}

void FlipIfInward(TriangleMesh& mesh) {
  if (MeshVolume(mesh) < 0) mesh.faces.row(1).swap(mesh.faces.row(2));
}

// A latitude-longitude sphere of radii `r` (an ellipsoid), outward wound.
TriangleMesh EllipsoidMesh(const Eigen::Vector3d& r, int segments = 16) {
  const int rings = segments / 2;
  TriangleMesh mesh;
  mesh.vertices.resize(3, 2 + (rings - 1) * segments);
  mesh.vertices.col(0) = Eigen::Vector3d(0, 0, r.z());
  mesh.vertices.col(1) = Eigen::Vector3d(0, 0, -r.z());
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      mesh.vertices.col(2 + (i - 1) * segments + j) =
          Eigen::Vector3d(r.x() * std::sin(theta) * std::cos(phi),
                          r.y() * std::sin(theta) * std::sin(phi), r.z() * std::cos(theta));
    }
  }
  std::vector<Eigen::Vector3i> faces;
  auto v = [&](int ring, int j) { return 2 + (ring - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    faces.emplace_back(0, v(1, j), v(1, j + 1));
    faces.emplace_back(1, v(rings - 1, j + 1), v(rings - 1, j));
    for (int i = 1; i + 1 < rings; ++i) {
      faces.emplace_back(v(i, j), v(i + 1, j), v(i + 1, j + 1));
      faces.emplace_back(v(i, j), v(i + 1, j + 1), v(i, j + 1));
    }
  }
  mesh.faces.resize(3, faces.size());
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(f) = faces[f];
  FlipIfInward(mesh);
  return mesh;
}

// A prism over a regular `segments`-gon of `radius` (a cylinder's hull from
// inside), half-length `h` along z; with segments 4 and radius √2·a it is a box.
TriangleMesh PrismMesh(double radius, double h, int segments, double phase = 0) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, 2 * segments);
  for (int j = 0; j < segments; ++j) {
    const double phi = phase + 2 * M_PI * j / segments;
    mesh.vertices.col(j) = Eigen::Vector3d(radius * std::cos(phi), radius * std::sin(phi), -h);
    mesh.vertices.col(segments + j) =
        Eigen::Vector3d(radius * std::cos(phi), radius * std::sin(phi), h);
  }
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j < segments; ++j) {
    const int k = (j + 1) % segments;
    faces.emplace_back(j, k, segments + k);
    faces.emplace_back(j, segments + k, segments + j);
    if (j > 0 && k > 0) {
      faces.emplace_back(0, k, j);
      faces.emplace_back(segments, segments + j, segments + k);
    }
  }
  mesh.faces.resize(3, faces.size());
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(f) = faces[f];
  FlipIfInward(mesh);
  return mesh;
}

// A compiled model's geom as a triangle mesh in its own geom frame;
// nullopt for geoms with no volume (planes, height fields).
std::optional<TriangleMesh> GeomMesh(const mjModel* m, int g) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_BOX: {
      TriangleMesh box = PrismMesh(std::sqrt(2.0), 1, 4, M_PI / 4);
      box.vertices.row(0) *= s[0];
      box.vertices.row(1) *= s[1];
      box.vertices.row(2) *= s[2];
      return box;
    }
    case mjGEOM_CYLINDER:
      return PrismMesh(s[0], s[1], 32);
    case mjGEOM_SPHERE:
      return EllipsoidMesh(Eigen::Vector3d::Constant(s[0]));
    case mjGEOM_ELLIPSOID:
      return EllipsoidMesh(Eigen::Vector3d(s[0], s[1], s[2]));
    case mjGEOM_CAPSULE:
      return CapsuleMesh(Eigen::Vector3d(0, 0, -s[1]), Eigen::Vector3d(0, 0, s[1]), s[0]);
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      TriangleMesh mesh;
      mesh.vertices.resize(3, m->mesh_vertnum[id]);
      for (int v = 0; v < m->mesh_vertnum[id]; ++v)
        for (int k = 0; k < 3; ++k)
          mesh.vertices(k, v) = m->mesh_vert[3 * (m->mesh_vertadr[id] + v) + k];
      mesh.faces.resize(3, m->mesh_facenum[id]);
      for (int f = 0; f < m->mesh_facenum[id]; ++f)
        for (int k = 0; k < 3; ++k)
          mesh.faces(k, f) = m->mesh_face[3 * (m->mesh_faceadr[id] + f) + k];
      return mesh;
    }
    default:
      return std::nullopt;
  }
}

Eigen::Isometry3d GeomPose(const mjData* d, int g) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    X.translation()[r] = d->geom_xpos[3 * g + r];
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = d->geom_xmat[9 * g + 3 * r + c];
  }
  return X;
}

// The colliding geoms of the model's first body that has any (its subtree),
// in that body's frame at qpos0, each labelled by the name of its body.
void ReadModelObject(const fs::path& path, RealObject& object) {
  InstallMujocoHandlers();
  char error[1000] = "";
  ModelPtr model;
  try {
    model.reset(mj_loadXML(path.string().c_str(), nullptr, error, sizeof(error)));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: {}", path.string(), e.what()));
  }
  if (!model) throw InputError(fmt::format("{}: {}", path.string(), error));
  const mjModel* m = model.get();
  DataPtr data(mj_makeData(m));
  mj_kinematics(m, data.get());
  auto in_subtree = [&](int body, int root) {
    for (; body > 0; body = m->body_parentid[body])
      if (body == root) return true;
    return false;
  };
  auto colliding = [&](int g) { return m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0; };
  int root = -1;
  for (int b = 1; b < m->nbody && root < 0; ++b) {
    if (m->body_parentid[b] != 0) continue;
    for (int g = 0; g < m->ngeom; ++g)
      if (colliding(g) && in_subtree(m->geom_bodyid[g], b)) root = b;
  }
  if (root < 0) {
    throw InputError(fmt::format(
        "{}: no body with colliding geoms (contype or conaffinity non-zero): nothing to grasp",
        path.string()));
  }
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Map<const Eigen::Vector3d>(data->xpos + 3 * root);
  X_WO.linear() =
      Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(data->xmat + 9 * root);
  for (int g = 0; g < m->ngeom; ++g) {
    if (!colliding(g) || !in_subtree(m->geom_bodyid[g], root)) continue;
    std::optional<TriangleMesh> mesh = GeomMesh(m, g);
    const int body = m->geom_bodyid[g];
    const char* body_name = mj_id2name(m, mjOBJ_BODY, body);
    const std::string label = body_name && *body_name ? body_name : fmt::format("body_{}", body);
    if (!mesh) {
      object.warnings.push_back(
          fmt::format("{}: geom {} of body '{}' has no volume (type {}); skipped",
                      path.filename().string(), g, label, m->geom_type[g]));
      continue;
    }
    const Eigen::Isometry3d X_OG = X_WO.inverse() * GeomPose(data.get(), g);
    mesh->vertices = X_OG * mesh->vertices;
    const char* geom_name = mj_id2name(m, mjOBJ_GEOM, g);
    mesh->name = geom_name && *geom_name ? geom_name : fmt::format("{}#{}", label, g);
    object.pieces.push_back(std::move(*mesh));
    object.piece_labels.push_back(label);
  }
  for (const std::string& label : object.piece_labels)
    if (std::find(object.part_names.begin(), object.part_names.end(), label) ==
        object.part_names.end())
      object.part_names.push_back(label);
  object.pieces_source =
      fmt::format("{} colliding geoms of {}", object.pieces.size(), path.filename().string());
  object.labels_source = "body names of " + path.filename().string();
}

// The object's unit: object.yaml's length_unit, else the PLY headers', else
// metres, said to be assumed. Disagreeing sources are an error.
void ResolveUnit(const std::optional<fs::path>& metadata, RealObject& object) {
  std::optional<double> declared;
  std::string declared_source;
  if (metadata) {
    const std::string source = metadata->string();
    const YAML::Node doc = LoadYaml(ReadFileBytes(*metadata), source);
    if (!doc.IsMap()) FailAtKey(source, doc, "", "expected a mapping with length_unit");
    CheckYamlKeys(doc, {"schema", "length_unit"}, source, "");
    if (doc["length_unit"]) {
      const std::string name = YamlAs<std::string>(doc["length_unit"], source, "length_unit",
                                                   "a unit name (m, cm, mm, inch)");
      declared = MetersPerUnit(name);
      if (!declared) {
        FailAtKey(source, doc["length_unit"], "length_unit",
                  fmt::format("expected m, cm, mm or inch, found '{}'", name));
      }
      declared_source = fmt::format("{} (length_unit: {})", source, name);
    }
  }
  std::optional<double> stated;
  std::string stated_source;
  if (object.form == "mesh" || object.form == "pieces") {
    for (const fs::path& file : object.files) {
      if (Lower(file.extension().string()) != ".ply") continue;
      std::string words;
      const std::optional<double> unit = PlyHeaderLengthUnit(file, &words);
      if (!unit) continue;
      if (stated && *stated != *unit) {
        throw InputError(fmt::format("{}: its header states length unit '{}', unlike {}",
                                     file.string(), words, stated_source));
      }
      stated = unit;
      stated_source =
          fmt::format("PLY header of {} ('length unit = {}')", file.filename().string(), words);
    }
  } else if (object.form == "mjcf" || object.form == "urdf") {
    stated = 1;
    stated_source = fmt::format("{} (MuJoCo reads metres)", object.files[0].filename().string());
  }
  if (declared && stated && std::abs(*declared - *stated) > 1e-12) {
    throw InputError(fmt::format("{}: {}, but the {} says {} m per unit", declared_source,
                                 fmt::format("{} m per unit", *declared), stated_source, *stated));
  }
  if (declared) {
    object.meters_per_unit = *declared;
    object.unit_source = declared_source;
  } else if (stated) {
    object.meters_per_unit = *stated;
    object.unit_source = stated_source;
  } else {
    object.meters_per_unit = 1;
    object.unit_source = "metres, assumed: neither object.yaml nor the files state a unit";
  }
}

}  // namespace

std::optional<double> MetersPerUnit(const std::string& name) {
  static const std::map<std::string, double> kUnits = {{"m", 1},
                                                       {"meter", 1},
                                                       {"meters", 1},
                                                       {"metre", 1},
                                                       {"metres", 1},
                                                       {"cm", 0.01},
                                                       {"centimeter", 0.01},
                                                       {"centimeters", 0.01},
                                                       {"centimetre", 0.01},
                                                       {"centimetres", 0.01},
                                                       {"mm", 0.001},
                                                       {"millimeter", 0.001},
                                                       {"millimeters", 0.001},
                                                       {"millimetre", 0.001},
                                                       {"millimetres", 0.001},
                                                       {"in", 0.0254},
                                                       {"inch", 0.0254},
                                                       {"inches", 0.0254}};
  const auto it = kUnits.find(Lower(name));
  if (it == kUnits.end()) return std::nullopt;
  return it->second;
}

std::optional<double> PlyHeaderLengthUnit(const fs::path& path, std::string* stated) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot be opened", path.string()));
  std::string line;
  if (!std::getline(in, line) || Lower(line).rfind("ply", 0) != 0) return std::nullopt;
  for (int number = 2; number <= 10000 && std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") return std::nullopt;
    if (line.rfind("comment", 0) != 0) continue;
    const std::string lower = Lower(line);
    const size_t at = lower.find("length unit");
    if (at == std::string::npos) continue;
    const size_t equals = lower.find('=', at);
    size_t begin =
        equals == std::string::npos ? std::string::npos : lower.find_first_not_of(' ', equals + 1);
    size_t end = begin;
    while (end < lower.size() && std::isalpha(static_cast<unsigned char>(lower[end]))) ++end;
    const std::string name = begin == std::string::npos ? "" : line.substr(begin, end - begin);
    const std::optional<double> unit = MetersPerUnit(name);
    if (!unit) {
      throw InputError(
          fmt::format("{}: line {}: the header's comment '{}' states a length unit "
                      "this reader does not know: expected mm, cm, m or inch",
                      path.string(), number, line));
    }
    if (stated) *stated = name;
    return unit;
  }
  throw InputError(
      fmt::format("{}: the PLY header has no end_header within 10000 lines", path.string()));
}

std::vector<TriangleMesh> SplitConnectedBodies(const TriangleMesh& mesh,
                                               std::vector<int>* source_faces) {
  std::vector<int> parent(mesh.num_vertices());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  // The smaller index becomes the root, so a body's root is its lowest vertex.
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 1; k < 3; ++k) {
      const int a = find(mesh.faces(0, f)), b = find(mesh.faces(k, f));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::map<int, int> body_of_root;  // lowest vertex -> body index, in vertex order
  for (int f = 0; f < mesh.num_faces(); ++f) body_of_root.emplace(find(mesh.faces(0, f)), 0);
  int next = 0;
  for (auto& [root, body] : body_of_root) body = next++;
  std::vector<int> face_body(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) face_body[f] = body_of_root.at(find(mesh.faces(0, f)));
  std::vector<TriangleMesh> bodies(body_of_root.size());
  std::vector<std::vector<int>> faces_of(bodies.size());
  for (int f = 0; f < mesh.num_faces(); ++f) faces_of[face_body[f]].push_back(f);
  if (source_faces) {
    source_faces->clear();
    for (const std::vector<int>& faces : faces_of)
      source_faces->insert(source_faces->end(), faces.begin(), faces.end());
  }
  for (size_t b = 0; b < bodies.size(); ++b) {
    std::map<int, int> local;
    for (int f : faces_of[b])
      for (int k = 0; k < 3; ++k) local.emplace(mesh.faces(k, f), static_cast<int>(local.size()));
    TriangleMesh& body = bodies[b];
    body.name = fmt::format("{}#{}", mesh.name, b);
    body.vertices.resize(3, local.size());
    for (const auto& [global, index] : local) body.vertices.col(index) = mesh.vertices.col(global);
    body.faces.resize(3, faces_of[b].size());
    for (size_t i = 0; i < faces_of[b].size(); ++i)
      for (int k = 0; k < 3; ++k) body.faces(k, i) = local.at(mesh.faces(k, faces_of[b][i]));
  }
  return bodies;
}

std::vector<PieceHull> MeasureHulls(const std::vector<TriangleMesh>& pieces) {
  std::vector<PieceHull> hulls(pieces.size());
  if (pieces.empty()) return hulls;
  std::string assets, geoms;
  std::map<std::string, std::string> files;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const std::string name = fmt::format("piece{}", i);
    files[name + ".msh"] = EncodeMsh(pieces[i]);
    assets += fmt::format(R"(<mesh name="{0}" file="{0}.msh"/>)", name);
    geoms += fmt::format(R"(<geom type="mesh" mesh="{}"/>)", name);
  }
  const std::string xml = fmt::format(
      R"(<mujoco><asset>{}</asset><worldbody><body><freejoint/>{}</body></worldbody></mujoco>)",
      assets, geoms);
  const ModelPtr model = CompileMjcf(xml, files, "convex hulls");
  const mjModel* m = model.get();
  for (size_t i = 0; i < pieces.size(); ++i) {
    hulls[i].mesh_volume_m3 = std::abs(MeshVolume(pieces[i]));
    const int mesh = m->geom_dataid[i];
    const float* vertices = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
    auto vertex = [&](int v) {
      return Eigen::Vector3d(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]);
    };
    if (m->mesh_graphadr[mesh] < 0) {  // no hull was built: MuJoCo collides the mesh as it is
      hulls[i].hull_volume_m3 = hulls[i].mesh_volume_m3;
      continue;
    }
    const int* graph = m->mesh_graph + m->mesh_graphadr[mesh];
    const int num_vertices = graph[0], num_faces = graph[1];
    const int* faces = graph + 2 + 3 * num_vertices + 3 * num_faces;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3 * num_faces; ++k) centroid += vertex(faces[k]);
    centroid /= 3.0 * num_faces;
    double volume = 0;
    for (int f = 0; f < num_faces; ++f) {
      const Eigen::Vector3d a = vertex(faces[3 * f]) - centroid,
                            b = vertex(faces[3 * f + 1]) - centroid,
                            c = vertex(faces[3 * f + 2]) - centroid;
      volume += std::abs(a.dot(b.cross(c))) / 6.0;
    }
    hulls[i].hull_volume_m3 = volume;
  }
  return hulls;
}

ObjectSet::ObjectSet(fs::path root, fs::path annotations)
    : root_(std::move(root)), annotations_(std::move(annotations)) {
  std::error_code ec;
  if (!fs::is_directory(root_, ec))
    throw InputError(fmt::format("{}: not a folder (an object set's root)", root_.string()));
}

bool HoldsObject(const fs::path& folder) {
  try {
    return !DetectSource(folder).form.empty();
  } catch (const InputError&) {
    return true;  // an ambiguous folder is an object whose loading says why
  }
}

std::vector<std::string> ObjectSet::ObjectCodes() const {
  std::vector<std::string> codes;
  CollectObjects(root_, root_, 0, codes);
  return codes;
}

RealObject ObjectSet::LoadObject(const std::string& code) const {
  const fs::path folder = root_ / code;
  std::error_code ec;
  if (code.empty() || !fs::is_directory(folder, ec))
    throw InputError(fmt::format("{}: no object folder '{}'", root_.string(), code));
  const ObjectSource source = DetectSource(folder);
  if (source.form.empty()) {
    throw InputError(fmt::format(
        "{}: holds no object (expected coacd/decomposed.obj, an MJCF or URDF, or OBJ/STL/PLY "
        "meshes)",
        folder.string()));
  }
  RealObject object;
  object.code = code;
  object.form = source.form;
  object.files = source.files;
  // Each annotation found joins the files read: a changed label is a changed input.
  auto annotation = [&](const char* name) -> std::optional<fs::path> {
    fs::path found;
    if (!annotations_.empty() && fs::is_regular_file(annotations_ / code / name, ec))
      found = annotations_ / code / name;
    else if (fs::is_regular_file(folder / name, ec))
      found = folder / name;
    else
      return std::nullopt;
    object.files.push_back(found);
    return found;
  };
  auto where = [&](const fs::path& p) {
    return p.parent_path() == folder ? p.filename().string() + " (beside the object)"
                                     : p.filename().string() + " (annotations)";
  };
  ResolveUnit(annotation("object.yaml"), object);

  std::vector<int> split_source_faces;  // a split mesh's faces, body by body, in the file
  if (object.form == "mjcf" || object.form == "urdf") {
    ReadModelObject(source.files[0], object);
  } else if (object.form == "pieces") {
    for (const fs::path& file : source.files) {
      std::vector<TriangleMesh> groups = ReadMeshGroups(file);
      for (TriangleMesh& g : groups) {
        g.name = groups.size() == 1 ? file.stem().string() : file.stem().string() + "/" + g.name;
        object.pieces.push_back(std::move(g));
      }
    }
    object.pieces_source =
        fmt::format("{} pieces from {} files", object.pieces.size(), source.files.size());
  } else {
    // PLY keeps the file's vertex list, so bodies that touch stay apart.
    MeshReadOptions read;
    read.join_identical_vertices = Lower(source.files[0].extension().string()) != ".ply";
    const std::vector<TriangleMesh> groups = ReadMeshGroups(source.files[0], read);
    const std::string file = source.files[0].filename().string();
    if (groups.size() > 1 || object.form == "dexgraspnet") {
      object.pieces = groups;
      object.pieces_source = fmt::format("{} groups of {}", groups.size(), file);
    } else {
      const bool ply = !read.join_identical_vertices;
      TriangleMesh whole = ply ? groups[0] : WeldCoincidentVertices(groups[0]);
      whole.name = source.files[0].stem().string();
      object.pieces = SplitConnectedBodies(whole, &split_source_faces);
      object.pieces_source = fmt::format("{} connected bodies of {}", object.pieces.size(), file);
    }
  }
  for (TriangleMesh& piece : object.pieces) piece.vertices *= object.meters_per_unit;

  if (const std::optional<fs::path> parts = annotation("parts.json")) {
    PartLabels labels = ReadMeshPartLabels(*parts, object.pieces);
    if (labels.per == "face") {
      // A piece is simulated whole: it takes the label most of its faces
      // have. A split mesh's labels follow the file's faces.
      std::vector<std::string> per_piece;
      size_t face = 0;
      for (const TriangleMesh& piece : object.pieces) {
        std::map<std::string, int> counts;
        for (int f = 0; f < piece.num_faces(); ++f, ++face)
          counts[labels.labels[split_source_faces.empty() ? face : split_source_faces[face]]]++;
        per_piece.push_back(
            std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) {
              return a.second < b.second;
            })->first);
      }
      labels.labels = std::move(per_piece);
    }
    object.piece_labels = std::move(labels.labels);
    object.part_names = std::move(labels.parts);
    object.labels_source = where(*parts);
  } else if (const std::optional<fs::path> regions = annotation("regions.yaml")) {
    const PartRegions rules = ReadPartRegions(*regions);
    object.piece_labels = LabelMeshPieces(rules, object.pieces);
    object.part_names = rules.PartNames();
    object.labels_source = where(*regions);
  }
  if (const std::optional<fs::path> tasks = annotation("tasks.json")) {
    object.tasks = ReadObjectTasks(*tasks, object.part_names);
    if (object.form == "dexgraspnet") {  // normalised pieces: the tasks' scale makes them metric
      for (TriangleMesh& piece : object.pieces) piece.vertices *= object.tasks->scale;
      object.unit_source = where(*tasks) + " scale";
    }
  }
  if (const std::optional<fs::path> inertia = annotation("Inertia.yaml")) {
    object.mass = ReadInertiaYaml(*inertia);
    object.mass_source = where(*inertia);
  }

  object.hulls = MeasureHulls(object.pieces);
  for (size_t i = 0; i < object.pieces.size(); ++i) {
    const PieceHull& h = object.hulls[i];
    if (h.Excess() <= kHullExcessWarning) continue;
    object.warnings.push_back(fmt::format(
        "piece {} ('{}'{}): its convex hull, which MuJoCo collides, is {:.0f}% larger than the "
        "piece ({:.1f} vs {:.1f} cm³): give convex pieces (a decomposition) to simulate its "
        "concavities",
        i, object.pieces[i].name,
        object.piece_labels.empty() ? "" : ", part " + object.piece_labels[i], 100 * h.Excess(),
        1e6 * h.hull_volume_m3, 1e6 * h.mesh_volume_m3));
  }
  if (object.unit_source.rfind("metres, assumed", 0) == 0) {
    Eigen::AlignedBox3d box;
    for (const TriangleMesh& piece : object.pieces) box.extend(piece.Bounds());
    if (box.sizes().maxCoeff() > 2.0) {
      object.warnings.push_back(fmt::format(
          "it is {:.1f} m across in metres, the assumed unit: if the files are in millimetres, "
          "write length_unit: mm in its object.yaml",
          box.sizes().maxCoeff()));
    }
  }
  return object;
}

}  // namespace gd::assets

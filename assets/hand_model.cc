#include "assets/hand_model.h"

#include <fmt/format.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "assets/builtin_hands.h"
#include "assets/error.h"
#include "assets/io.h"
#include "assets/mesh.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Vec(const Eigen::Vector3d& v) {
  return fmt::format("{:.10g} {:.10g} {:.10g}", v.x(), v.y(), v.z());
}
std::string Quat(const Eigen::Quaterniond& q) {
  return fmt::format("{:.10g} {:.10g} {:.10g} {:.10g}", q.w(), q.x(), q.y(), q.z());
}

std::string PrintXml(const XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

// For each line of `printed` (doc, printed), the line of the parsed text its
// element came from; 0 where none did. The printed text is parsed again and
// both trees walked together: the printer moves elements to new lines.
std::vector<int> SourceLines(const XMLDocument& doc, const std::string& printed) {
  XMLDocument reparsed;
  reparsed.Parse(printed.c_str(), printed.size());
  std::vector<int> lines(std::count(printed.begin(), printed.end(), '\n') + 1, 0);
  const std::function<void(const XMLElement*, const XMLElement*)> walk = [&](const XMLElement* from,
                                                                             const XMLElement* to) {
    for (; from && to; from = from->NextSiblingElement(), to = to->NextSiblingElement()) {
      const int line = to->GetLineNum();
      if (line >= 1 && line <= static_cast<int>(lines.size())) lines[line - 1] = from->GetLineNum();
      walk(from->FirstChildElement(), to->FirstChildElement());
    }
  };
  walk(doc.RootElement(), reparsed.RootElement());
  return lines;
}

void ParseXml(XMLDocument& doc, const std::string& text, const std::string& source) {
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(
        fmt::format("{}: line {}: malformed XML: {}", source, doc.ErrorLineNum(), doc.ErrorStr()));
  }
}

// Every loaded mesh or texture gets a VFS name unique in lower case (MuJoCo
// 2.2.2 strips paths and lower-cases VFS names).
class FileTable {
 public:
  explicit FileTable(std::map<std::string, std::string>& files) : files_(files) {}
  std::string Add(const std::string& stem, const std::string& extension, std::string bytes) {
    std::string name = fmt::format("gd{}_{}{}", files_.size(), Lower(stem), Lower(extension));
    std::replace_if(
        name.begin(), name.end(),
        [](char c) { return !std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_'; },
        '_');
    files_[name] = std::move(bytes);
    return name;
  }
  // Reads any mesh format assimp knows and stores it as MuJoCo's .msh.
  std::string AddMesh(const fs::path& path) {
    const std::string key = path.lexically_normal().string();
    if (auto it = mesh_names_.find(key); it != mesh_names_.end()) return it->second;
    return mesh_names_[key] = Add(path.stem().string(), ".msh", EncodeMsh(ReadMesh(path)));
  }

 private:
  std::map<std::string, std::string>& files_;
  std::map<std::string, std::string> mesh_names_;
};

// ---------------------------------------------------------------------------
// URDF -> MJCF

struct UrdfContext {
  fs::path urdf_path;
  std::vector<fs::path> search_paths;
  FileTable* files;
  XMLDocument* doc;
  XMLElement* asset;
  XMLElement* equality;
  std::vector<std::string>* notes;
  std::map<std::string, int> joint_order;  // position in the file: urdfdom sorts joints by name
};

fs::path ResolveUri(const std::string& uri, const UrdfContext& ctx) {
  std::vector<fs::path> candidates;
  std::string rest = uri;
  std::string package;
  if (uri.rfind("package://", 0) == 0) {
    rest = uri.substr(10);
    const size_t slash = rest.find('/');
    package = rest.substr(0, slash);
    rest = slash == std::string::npos ? "" : rest.substr(slash + 1);
  } else if (uri.rfind("file://", 0) == 0) {
    rest = uri.substr(7);
  }
  if (fs::path(rest).is_absolute()) {
    candidates.push_back(rest);
  } else {
    std::vector<fs::path> roots = ctx.search_paths;
    roots.push_back(ctx.urdf_path.parent_path());
    roots.push_back(ctx.urdf_path.parent_path().parent_path());
    for (const fs::path& root : roots) {
      if (!package.empty()) candidates.push_back(root / package / rest);
      candidates.push_back(root / rest);
    }
  }
  std::error_code ec;
  for (const fs::path& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c;
  }
  std::string tried;
  for (const fs::path& c : candidates) tried += "\n  " + c.string();
  throw InputError(
      fmt::format("{}: mesh '{}' not found; looked in:{}", ctx.urdf_path.string(), uri, tried));
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

void SetPose(XMLElement* e, const Eigen::Isometry3d& X) {
  if (!X.translation().isZero(0)) e->SetAttribute("pos", Vec(X.translation()).c_str());
  const Eigen::Quaterniond q(X.linear());
  if (!X.linear().isIdentity(1e-12)) e->SetAttribute("quat", Quat(q).c_str());
}

XMLElement* AddGeom(XMLElement* body, const urdf::Geometry& geometry, const urdf::Pose& origin,
                    bool visual, const UrdfContext& ctx, const std::string& link) {
  XMLElement* g = ctx.doc->NewElement("geom");
  SetPose(g, ToIsometry(origin));
  switch (geometry.type) {
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(geometry);
      g->SetAttribute("type", "sphere");
      g->SetAttribute("size", fmt::format("{:.10g}", s.radius).c_str());
      break;
    }
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(geometry);
      g->SetAttribute("type", "box");
      g->SetAttribute("size", Vec(Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z) / 2).c_str());
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      g->SetAttribute("type", "cylinder");
      g->SetAttribute("size", fmt::format("{:.10g} {:.10g}", c.radius, c.length / 2).c_str());
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      const std::string file = ctx.files->AddMesh(ResolveUri(m.filename, ctx));
      int count = 0;
      for (XMLElement* e = body->FirstChildElement("geom"); e; e = e->NextSiblingElement("geom"))
        ++count;
      const std::string mesh_name =
          fmt::format("{}_{}{}", link, visual ? "visual" : "collision", count);
      XMLElement* mesh = ctx.doc->NewElement("mesh");
      mesh->SetAttribute("name", mesh_name.c_str());
      mesh->SetAttribute("file", file.c_str());
      mesh->SetAttribute("scale", Vec({m.scale.x, m.scale.y, m.scale.z}).c_str());
      ctx.asset->InsertEndChild(mesh);
      g->SetAttribute("type", "mesh");
      g->SetAttribute("mesh", mesh_name.c_str());
      break;
    }
  }
  if (visual) {
    // Visual geometry is for rendering only: no contacts, no mass.
    g->SetAttribute("contype", 0);
    g->SetAttribute("conaffinity", 0);
    g->SetAttribute("group", 1);
    g->SetAttribute("density", 0);
  } else {
    g->SetAttribute("group", 3);
  }
  body->InsertEndChild(g);
  return g;
}

void AddLink(const urdf::Link& link, XMLElement* parent, const Eigen::Isometry3d& X_PB,
             const urdf::Joint* joint, const UrdfContext& ctx) {
  XMLElement* body = ctx.doc->NewElement("body");
  body->SetAttribute("name", link.name.c_str());
  SetPose(body, X_PB);
  parent->InsertEndChild(body);

  bool has_mass = false;
  if (link.inertial && link.inertial->mass > 0) {
    const urdf::Inertial& in = *link.inertial;
    const Eigen::Isometry3d X_BI = ToIsometry(in.origin);
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Matrix3d I_B = X_BI.linear() * I * X_BI.linear().transpose();
    XMLElement* inertial = ctx.doc->NewElement("inertial");
    inertial->SetAttribute("pos", Vec(X_BI.translation()).c_str());
    inertial->SetAttribute("mass", fmt::format("{:.10g}", in.mass).c_str());
    inertial->SetAttribute("fullinertia",
                           fmt::format("{:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g}", I_B(0, 0),
                                       I_B(1, 1), I_B(2, 2), I_B(0, 1), I_B(0, 2), I_B(1, 2))
                               .c_str());
    body->InsertEndChild(inertial);
    has_mass = true;
  }

  if (joint != nullptr && joint->type != urdf::Joint::FIXED) {
    XMLElement* j = ctx.doc->NewElement("joint");
    j->SetAttribute("name", joint->name.c_str());
    const bool slide = joint->type == urdf::Joint::PRISMATIC;
    if (!slide && joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
      throw InputError(
          fmt::format("{}: joint '{}': only revolute, continuous, prismatic and fixed "
                      "joints are supported",
                      ctx.urdf_path.string(), joint->name));
    }
    j->SetAttribute("type", slide ? "slide" : "hinge");
    j->SetAttribute("axis", Vec({joint->axis.x, joint->axis.y, joint->axis.z}).c_str());
    if (joint->type != urdf::Joint::CONTINUOUS && joint->limits) {
      j->SetAttribute(
          "range",
          fmt::format("{:.10g} {:.10g}", joint->limits->lower, joint->limits->upper).c_str());
    }
    body->InsertEndChild(j);
    if (joint->mimic) {
      // MuJoCo's own URDF import drops mimic joints; an equality keeps the coupling.
      XMLElement* eq = ctx.doc->NewElement("joint");
      eq->SetAttribute("joint1", joint->name.c_str());
      eq->SetAttribute("joint2", joint->mimic->joint_name.c_str());
      eq->SetAttribute("polycoef", fmt::format("{:.10g} {:.10g} 0 0 0", joint->mimic->offset,
                                               joint->mimic->multiplier)
                                       .c_str());
      ctx.equality->InsertEndChild(eq);
    }
  }

  int collision_geoms = 0;
  for (const auto& c : link.collision_array) {
    if (c && c->geometry) {
      AddGeom(body, *c->geometry, c->origin, false, ctx, link.name);
      ++collision_geoms;
    }
  }
  for (const auto& v : link.visual_array) {
    if (v && v->geometry) AddGeom(body, *v->geometry, v->origin, true, ctx, link.name);
  }
  if (!has_mass && collision_geoms == 0 && joint != nullptr && joint->type != urdf::Joint::FIXED) {
    // A moving body needs mass in MuJoCo; URDFs often leave it out for small links.
    XMLElement* inertial = ctx.doc->NewElement("inertial");
    inertial->SetAttribute("pos", "0 0 0");
    inertial->SetAttribute("mass", "0.001");
    inertial->SetAttribute("diaginertia", "1e-7 1e-7 1e-7");
    body->InsertFirstChild(inertial);
    ctx.notes->push_back(
        fmt::format("link '{}' has neither mass nor collision geometry: gave it 1 g", link.name));
  }

  std::vector<urdf::JointSharedPtr> child_joints = link.child_joints;
  std::stable_sort(child_joints.begin(), child_joints.end(), [&](const auto& a, const auto& b) {
    return ctx.joint_order.at(a->name) < ctx.joint_order.at(b->name);
  });
  for (const auto& child_joint : child_joints) {
    const urdf::LinkConstSharedPtr child = [&] {
      for (const auto& c : link.child_links)
        if (c->name == child_joint->child_link_name) return urdf::LinkConstSharedPtr(c);
      return urdf::LinkConstSharedPtr();
    }();
    if (!child) continue;
    AddLink(*child, body, ToIsometry(child_joint->parent_to_joint_origin_transform),
            child_joint.get(), ctx);
  }
}

std::string UrdfToMjcf(const fs::path& path, const HandLoadOptions& options, FileTable& files,
                       std::vector<std::string>& notes) {
  const std::string text = ReadFileBytes(path);
  {
    // urdfdom says nothing of where an XML error is: tinyxml2 does.
    XMLDocument check;
    if (check.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
      throw InputError(fmt::format("{}: line {}: malformed XML: {}", path.string(),
                                   check.ErrorLineNum(), check.ErrorStr()));
    }
  }
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model)
    throw InputError(
        fmt::format("{}: not a valid URDF (urdfdom could not parse it)", path.string()));
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw InputError(fmt::format("{}: URDF has no root link", path.string()));
  for (const auto& [name, joint] : model->joints_) {
    if (joint->parent_link_name == joint->child_link_name)
      throw InputError(fmt::format("{}: joint '{}': its parent and child are both link '{}'",
                                   path.string(), name, joint->child_link_name));
  }
  {
    // Every link hangs from the root; urdfdom drops one that does not.
    std::set<std::string> reached;
    std::vector<urdf::LinkConstSharedPtr> stack = {root};
    while (!stack.empty()) {
      const urdf::LinkConstSharedPtr link = stack.back();
      stack.pop_back();
      if (!reached.insert(link->name).second) continue;
      for (const auto& child : link->child_links) stack.push_back(child);
    }
    for (const auto& [name, link] : model->links_) {
      if (!reached.count(name))
        throw InputError(fmt::format("{}: link '{}' is not connected to the root link '{}'",
                                     path.string(), name, root->name));
    }
  }

  XMLDocument doc;
  XMLElement* mujoco = doc.NewElement("mujoco");
  mujoco->SetAttribute("model", model->getName().c_str());
  doc.InsertEndChild(mujoco);
  XMLElement* compiler = doc.NewElement("compiler");
  compiler->SetAttribute("angle", "radian");
  compiler->SetAttribute("autolimits", "true");
  mujoco->InsertEndChild(compiler);
  XMLElement* asset = doc.NewElement("asset");
  mujoco->InsertEndChild(asset);
  XMLElement* worldbody = doc.NewElement("worldbody");
  mujoco->InsertEndChild(worldbody);
  XMLElement* equality = doc.NewElement("equality");
  mujoco->InsertEndChild(equality);

  UrdfContext ctx{path, options.search_paths, &files, &doc, asset, equality, &notes, {}};
  XMLDocument source;
  ParseXml(source, text, path.string());
  for (XMLElement* j = source.RootElement()->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    if (const char* name = j->Attribute("name"))
      ctx.joint_order.emplace(name, static_cast<int>(ctx.joint_order.size()));
  }
  AddLink(*root, worldbody, Eigen::Isometry3d::Identity(), nullptr, ctx);
  return PrintXml(doc);
}

// ---------------------------------------------------------------------------
// MJCF normalisation

void ForEachElement(XMLElement* e, const std::function<void(XMLElement*)>& f) {
  for (XMLElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) {
    f(c);
    ForEachElement(c, f);
  }
}

fs::path ResolveAsset(const std::string& file, const fs::path& dir, const fs::path& source) {
  fs::path p = fs::path(file).is_absolute() ? fs::path(file) : dir / file;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw InputError(
        fmt::format("{}: asset file '{}' not found at {} (set the hand's asset root to "
                    "re-root relative asset paths)",
                    source.string(), file, p.string()));
  }
  return p;
}

// Drops actuators, sensors, equalities, contact pairs and tendon entries that
// refer to something the model does not define (DexGraspNet's Shadow file has
// actuators for wrist joints it lacks). Repeats until nothing changes, since
// a dropped actuator can orphan a sensor.
void PruneDanglingReferences(XMLElement* mujoco, std::vector<std::string>& notes) {
  static const char* kRefs[] = {"joint",      "jointinparent", "site",   "body",   "body1",
                                "body2",      "geom1",         "geom2",  "tendon", "tendon1",
                                "tendon2",    "actuator",      "joint1", "joint2", "cranksite",
                                "slidersite", "refsite"};
  for (bool changed = true; changed;) {
    changed = false;
    std::set<std::string> defined;
    ForEachElement(mujoco, [&](XMLElement* e) {
      if (const char* name = e->Attribute("name")) defined.insert(name);
    });
    for (const char* section : {"actuator", "sensor", "equality", "contact", "tendon"}) {
      for (XMLElement* s = mujoco->FirstChildElement(section); s != nullptr;
           s = s->NextSiblingElement(section)) {
        std::vector<XMLElement*> doomed;
        ForEachElement(s, [&](XMLElement* e) {
          for (const char* attr : kRefs) {
            const char* value = e->Attribute(attr);
            // A tendon's or a sensor's own `joint` children name joints; so do actuators.
            if (value != nullptr && !defined.count(value)) {
              doomed.push_back(e->Parent() == s ? e : e->Parent()->ToElement());
              notes.push_back(fmt::format(
                  "dropped <{}{}> in <{}>: it refers to {} '{}', which the model "
                  "does not define",
                  e->Name(),
                  e->Attribute("name") ? fmt::format(" name=\"{}\"", e->Attribute("name")) : "",
                  section, attr, value));
              return;
            }
          }
        });
        std::sort(doomed.begin(), doomed.end());
        doomed.erase(std::unique(doomed.begin(), doomed.end()), doomed.end());
        for (XMLElement* e : doomed) e->Parent()->DeleteChild(e);
        changed |= !doomed.empty();
      }
    }
  }
}

// The hand's MJCF as the scene takes it, with the source line of each of its
// lines (HandModel::mjcf_source_lines).
struct NormalisedMjcf {
  std::string text;
  std::vector<int> source_lines;
};

NormalisedMjcf NormaliseMjcf(const std::string& text, const fs::path& path,
                             const HandLoadOptions& options, FileTable& files,
                             std::vector<std::string>& notes) {
  XMLDocument doc;
  ParseXml(doc, text, path.string());
  XMLElement* mujoco = doc.RootElement();
  if (mujoco == nullptr || std::string(mujoco->Name()) != "mujoco") {
    throw InputError(
        fmt::format("{}: expected an MJCF file with a <mujoco> root element, found <{}>",
                    path.string(), mujoco ? mujoco->Name() : "nothing"));
  }
  if (XMLElement* inc = mujoco->FirstChildElement("include")) {
    throw InputError(
        fmt::format("{}: line {}: <include> is not supported in hand files; point at the "
                    "included hand file itself",
                    path.string(), inc->GetLineNum()));
  }

  XMLElement* compiler = mujoco->FirstChildElement("compiler");
  if (compiler == nullptr) {
    compiler = doc.NewElement("compiler");
    mujoco->InsertFirstChild(compiler);
  }
  const fs::path dir = path.parent_path();
  auto asset_dir = [&](const char* attr) {
    if (!options.asset_root.empty()) return options.asset_root;
    const char* sub = compiler->Attribute(attr);
    return sub ? dir / sub : dir;
  };
  const fs::path mesh_dir = asset_dir("meshdir"), texture_dir = asset_dir("texturedir");
  compiler->DeleteAttribute("meshdir");
  compiler->DeleteAttribute("texturedir");
  compiler->DeleteAttribute("assetdir");
  // 2.2.2 rejects `range` without `limited` unless autolimits is on; later
  // MuJoCo and most files assume it is.
  compiler->SetAttribute("autolimits", "true");

  for (XMLElement* asset = mujoco->FirstChildElement("asset"); asset;
       asset = asset->NextSiblingElement("asset")) {
    for (XMLElement* e = asset->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string kind = e->Name();
      if (kind == "mesh" && e->Attribute("file")) {
        const fs::path file = e->Attribute("file");
        // MuJoCo names an unnamed mesh after its file; keep that name.
        if (!e->Attribute("name")) e->SetAttribute("name", file.stem().string().c_str());
        e->SetAttribute("file", files.AddMesh(ResolveAsset(file.string(), mesh_dir, path)).c_str());
      } else if (kind == "texture" || kind == "hfield" || kind == "skin") {
        for (const char* attr :
             {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"}) {
          if (const char* f = e->Attribute(attr)) {
            const fs::path file = ResolveAsset(f, kind == "texture" ? texture_dir : mesh_dir, path);
            if (!e->Attribute("name") && std::string(attr) == "file")
              e->SetAttribute("name", file.stem().string().c_str());
            e->SetAttribute(
                attr,
                files.Add(file.stem().string(), file.extension().string(), ReadFileBytes(file))
                    .c_str());
          }
        }
      }
    }
  }

  // The scene sets its own options, sizes and state.
  for (const char* drop : {"keyframe", "statistic"}) {
    while (XMLElement* e = mujoco->FirstChildElement(drop)) mujoco->DeleteChild(e);
  }

  XMLElement* worldbody = mujoco->FirstChildElement("worldbody");
  if (worldbody == nullptr) throw InputError(fmt::format("{}: no <worldbody>", path.string()));
  std::vector<XMLElement*> bodies, strays;
  for (XMLElement* e = worldbody->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Name();
    if (kind == "body")
      bodies.push_back(e);
    else if (kind == "geom" || kind == "site" || kind == "camera" || kind == "frame")
      strays.push_back(e);
  }
  if (bodies.size() != 1) {
    throw InputError(
        fmt::format("{}: expected exactly one top-level <body> (the hand's root) in "
                    "<worldbody>, found {}",
                    path.string(), bodies.size()));
  }
  for (XMLElement* e : strays) {
    notes.push_back(
        fmt::format("dropped top-level <{}> at line {}: only the hand's body tree is kept",
                    e->Name(), e->GetLineNum()));
    worldbody->DeleteChild(e);
  }
  XMLElement* root = bodies.front();
  for (XMLElement* e = root->FirstChildElement(); e;) {
    XMLElement* next = e->NextSiblingElement();
    const std::string kind = e->Name();
    const char* type = e->Attribute("type");
    if (kind == "freejoint" || (kind == "joint" && type && std::string(type) == "free")) {
      notes.push_back("dropped the root's free joint: the scene mounts the hand itself");
      root->DeleteChild(e);
    }
    e = next;
  }
  PruneDanglingReferences(mujoco, notes);
  std::string printed = PrintXml(doc);
  std::vector<int> source_lines = SourceLines(doc, printed);
  return {std::move(printed), std::move(source_lines)};
}

// ---------------------------------------------------------------------------
// Metadata

std::string FingerFromName(const std::string& body) {
  const std::string n = Lower(body);
  static const std::pair<const char*, const char*> kKeys[] = {
      {"thumb", "thumb"},   {"index", "index"},  {"middle", "middle"}, {"ring", "ring"},
      {"little", "little"}, {"pinky", "little"}, {"th", "thumb"},      {"ff", "index"},
      {"mf", "middle"},     {"rf", "ring"},      {"lf", "little"},     {"left", "left"},
      {"right", "right"}};
  for (const auto& [key, finger] : kKeys) {
    // Match the key at the start of the name or after a separator (":th", "rh_ff").
    for (size_t pos = n.find(key); pos != std::string::npos; pos = n.find(key, pos + 1)) {
      if (pos == 0 || !std::isalpha(static_cast<unsigned char>(n[pos - 1]))) return finger;
    }
  }
  return "";
}

int FingerRank(const std::string& finger) {
  static const char* kOrder[] = {"thumb", "index", "middle", "ring", "little", "left", "right"};
  for (int i = 0; i < 7; ++i)
    if (finger == kOrder[i]) return i;
  return 7;
}

// Far points of a body's collision geoms in the body frame.
std::vector<Eigen::Vector3d> GeomExtremes(const mjModel* m, int body) {
  std::vector<Eigen::Vector3d> points;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0))
      continue;
    const Eigen::Vector3d c(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
    const Eigen::Quaterniond q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1],
                               m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
    const double* s = m->geom_size + 3 * g;
    if (m->geom_type[g] == mjGEOM_SPHERE) {
      for (int axis = 0; axis < 3; ++axis)
        for (int sign = -1; sign <= 1; sign += 2)
          points.push_back(c + sign * s[0] * Eigen::Vector3d::Unit(axis));
      continue;
    }
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        for (int sz = -1; sz <= 1; sz += 2) {
          Eigen::Vector3d local;
          switch (m->geom_type[g]) {
            case mjGEOM_SPHERE:
              local = Eigen::Vector3d(sx, sy, sz).normalized() * s[0];
              break;
            case mjGEOM_CAPSULE:
              local = Eigen::Vector3d(0, 0, sz * (s[1] + s[0]));
              break;
            case mjGEOM_CYLINDER:
              local = Eigen::Vector3d(sx * s[0], 0, sz * s[1]);
              break;
            default:
              local = Eigen::Vector3d(sx * s[0], sy * s[1], sz * s[2]);
          }
          points.push_back(c + q * local);
        }
  }
  return points;
}

void InferFingertips(const mjModel* m, const mjData* d, HandModel& hand) {
  const int root = BodyId(m, hand.root_body);
  std::vector<int> children(m->nbody, 0);
  for (int b = 1; b < m->nbody; ++b) children[m->body_parentid[b]]++;
  auto joints_above = [&](int b) {
    int n = 0;
    for (; b > 0; b = m->body_parentid[b]) n += m->body_jntnum[b];
    return n;
  };
  const Eigen::Vector3d p_root(d->xpos[3 * root], d->xpos[3 * root + 1], d->xpos[3 * root + 2]);
  for (int b = 1; b < m->nbody; ++b) {
    if (children[b] != 0 || joints_above(b) < 1) continue;
    // The leaf may be a massless tip frame: walk up to the first body with geometry.
    int body = b;
    while (body != root && GeomExtremes(m, body).empty()) body = m->body_parentid[body];
    if (body == root) continue;
    const Eigen::Vector3d p_body(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
    const Eigen::Matrix3d R_body =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * body);
    Fingertip tip;
    tip.body = mj_id2name(m, mjOBJ_BODY, body);
    double best = -1;
    for (const Eigen::Vector3d& p : GeomExtremes(m, body)) {
      const double dist = (p_body + R_body * p - p_root).norm();
      if (dist > best) best = dist, tip.p_BT = p;
    }
    tip.finger = FingerFromName(mj_id2name(m, mjOBJ_BODY, b));
    hand.fingertips.push_back(tip);
  }
  const bool unnamed = std::all_of(hand.fingertips.begin(), hand.fingertips.end(),
                                   [](const Fingertip& t) { return t.finger.empty(); });
  if (unnamed && hand.fingertips.size() >= 3) {
    // No names to go by: the fingers run side by side and the thumb does not,
    // so the thumb's chain (base to tip) points farthest from the others'.
    std::vector<Eigen::Vector3d> directions;
    for (const Fingertip& t : hand.fingertips) {
      const int tip = BodyId(m, t.body);
      int base = tip;
      while (m->body_parentid[base] != root) base = m->body_parentid[base];
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * tip);
      const Eigen::Vector3d p_tip =
          Eigen::Vector3d(d->xpos[3 * tip], d->xpos[3 * tip + 1], d->xpos[3 * tip + 2]) +
          R * t.p_BT;
      directions.push_back(
          (p_tip - Eigen::Vector3d(d->xpos[3 * base], d->xpos[3 * base + 1], d->xpos[3 * base + 2]))
              .normalized());
    }
    size_t thumb = 0;
    double lowest = 2;
    for (size_t i = 0; i < directions.size(); ++i) {
      Eigen::Vector3d others = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < directions.size(); ++k)
        if (k != i) others += directions[k];
      const double alignment = directions[i].dot(others.normalized());
      if (alignment < lowest) lowest = alignment, thumb = i;
    }
    hand.fingertips[thumb].finger = "thumb";
  }
  for (size_t i = 0; i < hand.fingertips.size(); ++i) {
    if (hand.fingertips[i].finger.empty()) hand.fingertips[i].finger = fmt::format("finger_{}", i);
  }
  std::stable_sort(hand.fingertips.begin(), hand.fingertips.end(),
                   [](const Fingertip& a, const Fingertip& b) {
                     return FingerRank(a.finger) < FingerRank(b.finger);
                   });
  hand.notes.push_back(fmt::format("fingertips inferred from the kinematic tree: {} leaf chains",
                                   hand.fingertips.size()));
}

Eigen::Vector3d ReadVec3(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence() || node.size() != 3)
    throw InputError(fmt::format("{}: expected [x, y, z]", where));
  return {node[0].as<double>(), node[1].as<double>(), node[2].as<double>()};
}

// What a sidecar says that needs the compiled model to resolve.
struct SidecarSpec {
  struct Tip {
    std::string finger, body, site;
    std::optional<Eigen::Vector3d> point;
  };
  std::vector<Tip> fingertips;
  std::string grasp_frame_site;
};

SidecarSpec ApplySidecar(const std::string& text, const std::string& source, HandModel& hand) {
  SidecarSpec spec;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: line {}: {}", source, e.mark.line + 1, e.msg));
  }
  try {
    if (root["schema"] && root["schema"].as<int>() != 1) {
      throw InputError(fmt::format("{}: key 'schema': expected 1, found {}", source,
                                   root["schema"].as<std::string>()));
    }
    if (root["name"]) hand.name = root["name"].as<std::string>();
    if (root["root_body"]) hand.root_body = root["root_body"].as<std::string>();
    for (const YAML::Node& f : root["fingertips"]) {
      SidecarSpec::Tip tip;
      tip.finger = f["finger"].as<std::string>();
      if (f["body"]) tip.body = f["body"].as<std::string>();
      if (f["site"]) tip.site = f["site"].as<std::string>();
      if (f["point"])
        tip.point = ReadVec3(f["point"], source + ": fingertips." + tip.finger + ".point");
      if (tip.site.empty() && (tip.body.empty() || !tip.point)) {
        throw InputError(fmt::format("{}: fingertips.{}: expected a site, or a body and a point",
                                     source, tip.finger));
      }
      spec.fingertips.push_back(tip);
    }
    if (root["grasp_frame_site"])
      spec.grasp_frame_site = root["grasp_frame_site"].as<std::string>();
    if (root["joint_aliases"]) {
      for (const auto& dataset : root["joint_aliases"]) {
        auto& map = hand.joint_aliases[dataset.first.as<std::string>()];
        for (const auto& pair : dataset.second)
          map[pair.first.as<std::string>()] = pair.second.as<std::string>();
      }
    }
    if (const YAML::Node c = root["control"]) {
      if (c["kp"]) hand.control.kp = c["kp"].as<double>();
      if (c["kv"]) hand.control.kv = c["kv"].as<double>();
      if (c["force_limit"]) hand.control.force_limit = c["force_limit"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: line {}: {}", source, e.mark.line + 1, e.msg));
  }
  return spec;
}

void ReadContactPoints(const fs::path& path, const mjModel* m, HandModel& hand) {
  const nlohmann::json j = ReadJsonFile(path);
  for (const auto& [key, value] : j.items()) {
    // DexGraspNet keys links as "<link>_child" (pytorch_kinematics' naming).
    std::string body = key;
    if (BodyId(m, body) < 0 && body.size() > 6 && body.ends_with("_child"))
      body.resize(body.size() - 6);
    if (BodyId(m, body) < 0) {
      throw InputError(fmt::format("{}: key '{}': no such body in the hand", path.string(), key));
    }
    // A single point is written as [x, y, z] rather than [[x, y, z]].
    const bool single = value.is_array() && value.size() == 3 && value[0].is_number();
    for (const auto& p : single ? nlohmann::json::array({value}) : value) {
      if (!p.is_array() || p.size() != 3) {
        throw InputError(
            fmt::format("{}: key '{}': expected a list of [x, y, z]", path.string(), key));
      }
      hand.contact_candidates.push_back(
          {body, {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()}});
    }
  }
}

// Compiles the hand and fills what the model itself says: joints, root,
// fingertip sites, grasp frame.
void CompleteFromModel(HandModel& hand, const SidecarSpec& spec, const fs::path& contact_points) {
  ModelPtr model = CompileHandAlone(hand);
  const mjModel* m = model.get();
  DataPtr data(mj_makeData(m));
  mj_kinematics(m, data.get());

  const int root = m->nbody > 1 ? 1 : -1;
  if (root < 0) throw InputError(fmt::format("{}: the hand has no bodies", hand.source));
  if (hand.root_body.empty()) hand.root_body = mj_id2name(m, mjOBJ_BODY, root);
  if (BodyId(m, hand.root_body) < 0) {
    throw InputError(
        fmt::format("{}: root_body '{}' is not a body of the hand", hand.source, hand.root_body));
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
      throw InputError(
          fmt::format("{}: joint '{}': only hinge and slide joints are supported inside a hand",
                      hand.source, mj_id2name(m, mjOBJ_JOINT, j)));
    }
    hand.joints.push_back({mj_id2name(m, mjOBJ_JOINT, j), m->jnt_type[j] == mjJNT_SLIDE,
                           m->jnt_range[2 * j], m->jnt_range[2 * j + 1], m->jnt_limited[j] != 0});
  }

  auto site_in_body = [&](const std::string& site_name, int& body, Eigen::Isometry3d& X_BS) {
    const int s = SiteId(m, site_name);
    if (s < 0) throw InputError(fmt::format("{}: no site named '{}'", hand.source, site_name));
    body = m->site_bodyid[s];
    X_BS.setIdentity();
    X_BS.translation() << m->site_pos[3 * s], m->site_pos[3 * s + 1], m->site_pos[3 * s + 2];
    X_BS.linear() = Eigen::Quaterniond(m->site_quat[4 * s], m->site_quat[4 * s + 1],
                                       m->site_quat[4 * s + 2], m->site_quat[4 * s + 3])
                        .toRotationMatrix();
  };
  for (const SidecarSpec::Tip& spec_tip : spec.fingertips) {
    Fingertip tip{spec_tip.finger, spec_tip.body, spec_tip.point.value_or(Eigen::Vector3d::Zero())};
    if (!spec_tip.site.empty()) {
      int body;
      Eigen::Isometry3d X_BS;
      site_in_body(spec_tip.site, body, X_BS);
      tip.body = mj_id2name(m, mjOBJ_BODY, body);
      tip.p_BT = X_BS.translation();
    } else if (BodyId(m, tip.body) < 0) {
      throw InputError(
          fmt::format("{}: fingertip '{}': no body named '{}'", hand.source, tip.finger, tip.body));
    }
    hand.fingertips.push_back(tip);
  }
  if (hand.fingertips.empty()) InferFingertips(m, data.get(), hand);

  // The grasp frame, relative to the root at the reference configuration.
  auto pose = [&](int body) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() << data->xpos[3 * body], data->xpos[3 * body + 1], data->xpos[3 * body + 2];
    X.linear() =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data->xmat + 9 * body);
    return X;
  };
  const Eigen::Isometry3d X_WR = pose(BodyId(m, hand.root_body));
  if (!spec.grasp_frame_site.empty()) {
    int body;
    Eigen::Isometry3d X_BS;
    site_in_body(spec.grasp_frame_site, body, X_BS);
    hand.X_RG = X_WR.inverse() * pose(body) * X_BS;
  } else if (!hand.fingertips.empty()) {
    // No declared grasp frame: +x toward the mean fingertip, +z the way the
    // fingers move when every joint closes toward its upper limit.
    // The fingers, not the thumb, say where +x points.
    std::vector<Fingertip> fingers;
    for (const Fingertip& t : hand.fingertips)
      if (t.finger != "thumb") fingers.push_back(t);
    if (fingers.empty()) fingers = hand.fingertips;
    auto tips_mean = [&] {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Fingertip& t : fingers) sum += pose(BodyId(m, t.body)) * t.p_BT;
      return Eigen::Vector3d(X_WR.inverse() * (sum / fingers.size()));
    };
    const Eigen::Vector3d open_mean = tips_mean();
    for (int j = 0; j < m->njnt; ++j) {
      const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
      data->qpos[m->jnt_qposadr[j]] = m->jnt_limited[j] ? lo + 0.6 * (hi - lo) : 0.5;
    }
    mj_kinematics(m, data.get());
    const Eigen::Vector3d closed_mean = tips_mean();
    const Eigen::Vector3d x = open_mean.normalized();
    Eigen::Vector3d z = closed_mean - open_mean;
    z = (z - z.dot(x) * x).normalized();
    hand.X_RG.setIdentity();
    hand.X_RG.linear() << x, z.cross(x), z;
    // The palm centre: about a third of the way from the root to the tips.
    hand.X_RG.translation() = 0.35 * open_mean.dot(x) * x;
    hand.notes.push_back("grasp frame inferred from the fingertips (no grasp_frame_site)");
  }

  if (!contact_points.empty()) ReadContactPoints(contact_points, m, hand);
}

fs::path SidecarPath(const fs::path& path) {
  return path.parent_path() / (path.stem().string() + ".gdhand.yaml");
}

}  // namespace

std::vector<double> HandModel::OpenJoints() const {
  std::vector<double> q;
  for (const HandJoint& joint : joints)
    q.push_back(joint.limited ? std::clamp(0.0, joint.lower, joint.upper) : 0.0);
  return q;
}

int HandModel::JointIndex(const std::string& joint) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint) return static_cast<int>(i);
  return -1;
}

double HandModel::TotalMass() const {
  ModelPtr m = CompileHandAlone(*this);
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  return mass;
}

std::vector<double> HandModel::JointsFromNamed(
    const std::vector<std::pair<std::string, double>>& named, const std::string& dataset) const {
  std::vector<double> q = OpenJoints();
  const auto aliases = joint_aliases.find(dataset);
  for (const auto& [key, value] : named) {
    int index = JointIndex(key);
    if (index < 0 && aliases != joint_aliases.end()) {
      if (auto it = aliases->second.find(key); it != aliases->second.end())
        index = JointIndex(it->second);
    }
    if (index < 0) {
      throw InputError(fmt::format("joint '{}' of the {} record maps to no joint of hand '{}'", key,
                                   dataset, name));
    }
    q[index] = value;
  }
  return q;
}

std::vector<std::string> BuiltinHandNames() {
  std::vector<std::string> names;
  for (int i = 0; i < internal::kNumEmbeddedHands; ++i)
    names.push_back(internal::kEmbeddedHands[i].name);
  return names;
}

HandModel LoadHand(const std::string& name_or_path, const HandLoadOptions& options) {
  HandModel hand;
  FileTable files(hand.files);
  fs::path contact_points;
  for (int i = 0; i < internal::kNumEmbeddedHands; ++i) {
    const internal::EmbeddedHand& builtin = internal::kEmbeddedHands[i];
    if (name_or_path != builtin.name) continue;
    hand.name = builtin.name;
    hand.source = std::string("builtin:") + builtin.name;
    NormalisedMjcf mjcf = NormaliseMjcf(builtin.mjcf, hand.source, options, files, hand.notes);
    hand.mjcf = std::move(mjcf.text);
    hand.mjcf_source_lines = std::move(mjcf.source_lines);
    const SidecarSpec spec = ApplySidecar(builtin.sidecar_yaml, hand.source + ".gdhand.yaml", hand);
    CompleteFromModel(hand, spec, {});
    return hand;
  }

  const fs::path path(name_or_path);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    std::string names;
    for (const std::string& n : BuiltinHandNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("hand '{}': neither a built-in hand ({}) nor a readable file",
                                 name_or_path, names));
  }
  hand.name = path.stem().string();
  hand.source = path.string();
  const std::string text = ReadFileBytes(path);
  const bool is_urdf =
      Lower(path.extension().string()) == ".urdf" || text.find("<robot") != std::string::npos;
  if (is_urdf) {
    hand.mjcf = UrdfToMjcf(path, options, files, hand.notes);
  } else {
    NormalisedMjcf mjcf = NormaliseMjcf(text, path, options, files, hand.notes);
    hand.mjcf = std::move(mjcf.text);
    hand.mjcf_source_lines = std::move(mjcf.source_lines);
  }
  SidecarSpec spec;
  if (fs::is_regular_file(SidecarPath(path), ec)) {
    spec = ApplySidecar(ReadFileBytes(SidecarPath(path)), SidecarPath(path).string(), hand);
  }
  if (fs::is_regular_file(path.parent_path() / "contact_points.json", ec)) {
    contact_points = path.parent_path() / "contact_points.json";
  }
  CompleteFromModel(hand, spec, contact_points);
  return hand;
}

ModelPtr CompileHandAlone(const HandModel& hand) {
  return CompileMjcf(hand.mjcf, hand.files, hand.source, hand.mjcf_source_lines);
}

Eigen::Isometry3d RootPoseInFile(const HandModel& hand) {
  XMLDocument doc;
  if (doc.Parse(hand.mjcf.c_str()) != tinyxml2::XML_SUCCESS)
    throw InputError(fmt::format("{}: its MJCF does not parse", hand.source));
  const XMLElement* mujoco = doc.FirstChildElement("mujoco");
  const XMLElement* world = mujoco ? mujoco->FirstChildElement("worldbody") : nullptr;
  const XMLElement* root = world ? world->FirstChildElement("body") : nullptr;
  while (root && hand.root_body != (root->Attribute("name") ? root->Attribute("name") : ""))
    root = root->NextSiblingElement("body");
  if (root == nullptr)
    throw InputError(fmt::format("{}: no top-level body '{}'", hand.source, hand.root_body));
  for (const char* attribute : {"euler", "axisangle", "xyaxes", "zaxis"}) {
    if (root->Attribute(attribute)) {
      throw InputError(fmt::format("{}: root body '{}' is oriented by '{}': expected quat",
                                   hand.source, hand.root_body, attribute));
    }
  }
  auto numbers = [&](const char* attribute, std::vector<double> values) {
    if (const char* text = root->Attribute(attribute)) {
      std::istringstream in(text);
      for (double& v : values) {
        if (!(in >> v)) {
          throw InputError(fmt::format("{}: root body '{}': {}=\"{}\": expected {} numbers",
                                       hand.source, hand.root_body, attribute, text,
                                       values.size()));
        }
      }
    }
    return values;
  };
  const std::vector<double> pos = numbers("pos", {0, 0, 0}), quat = numbers("quat", {1, 0, 0, 0});
  Eigen::Isometry3d X_FR = Eigen::Isometry3d::Identity();
  X_FR.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  X_FR.linear() =
      Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
  return X_FR;
}

}  // namespace gd::assets

#include "assets/scene.h"

#include <fmt/format.h>
#include <tinyxml2.h>

#include <cmath>
#include <set>

#include "assets/error.h"

namespace gd::assets {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

XMLElement* Child(XMLDocument& doc, XMLElement* parent, const char* name, bool first = false) {
  XMLElement* e = doc.NewElement(name);
  first ? parent->InsertFirstChild(e) : parent->InsertEndChild(e);
  return e;
}

XMLElement* FindOrAdd(XMLDocument& doc, XMLElement* parent, const char* name) {
  XMLElement* e = parent->FirstChildElement(name);
  return e ? e : Child(doc, parent, name);
}

XMLElement* FindBody(XMLElement* e, const std::string& name) {
  for (XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (std::string(c->Name()) == "body") {
      if (const char* n = c->Attribute("name"); n && name == n) return c;
      if (XMLElement* found = FindBody(c, name)) return found;
    }
  }
  return nullptr;
}

std::string F(double v) { return fmt::format("{:.10g}", v); }

// Every geom under `body` gets the set contact parameters; explicit
// attributes win over the file's default classes.
void ApplyHandContact(XMLElement* body, const HandContact& contact) {
  for (XMLElement* e = body->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "body") ApplyHandContact(e, contact);
    if (tag != "geom") continue;
    if (contact.friction > 0) {
      const double torsional = contact.torsional_friction > 0 ? contact.torsional_friction : 0.005;
      e->SetAttribute("friction",
                      fmt::format("{} {} 0.0001", F(contact.friction), F(torsional)).c_str());
    }
    if (contact.solref_timeconst > 0)
      e->SetAttribute("solref", fmt::format("{} 1", F(contact.solref_timeconst)).c_str());
    if (contact.solimp_dmin > 0 && contact.solimp_dmax > 0 && contact.solimp_width > 0) {
      e->SetAttribute("solimp", fmt::format("{} {} {}", F(contact.solimp_dmin),
                                            F(contact.solimp_dmax), F(contact.solimp_width))
                                    .c_str());
    }
  }
}

}  // namespace

MassProperties MassProperties::Scaled(double scale) const {
  MassProperties out;
  const double s3 = scale * scale * scale;
  out.mass_kg = mass_kg * s3;
  out.p_OC = p_OC * scale;
  out.I_C = I_C * s3 * scale * scale;
  return out;
}

double MeshVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)),
                          b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

std::string ComposeSceneMjcf(const HandModel& hand, const SceneObject& object,
                             const SceneOptions& options,
                             std::map<std::string, std::string>& files) {
  XMLDocument doc;
  if (doc.Parse(hand.mjcf.c_str()) != tinyxml2::XML_SUCCESS) {
    throw InputError(
        fmt::format("{}: the hand's MJCF does not parse: {}", hand.source, doc.ErrorStr()));
  }
  files = hand.files;
  XMLElement* mujoco = doc.RootElement();

  while (XMLElement* e = mujoco->FirstChildElement("option")) mujoco->DeleteChild(e);
  XMLElement* option = Child(doc, mujoco, "option", true);
  option->SetAttribute("timestep", F(options.timestep).c_str());
  option->SetAttribute("gravity", fmt::format("{} {} {}", F(options.gravity.x()),
                                              F(options.gravity.y()), F(options.gravity.z()))
                                      .c_str());
  option->SetAttribute("integrator", options.integrator.c_str());
  option->SetAttribute("cone", options.cone.c_str());
  option->SetAttribute("impratio", F(options.impratio).c_str());
  option->SetAttribute("noslip_iterations", options.noslip_iterations);
  option->SetAttribute("iterations", options.solver_iterations);
  // The defaults (njmax 500, nconmax 100) are too small for a hand in contact.
  XMLElement* size = FindOrAdd(doc, mujoco, "size");
  size->SetAttribute("njmax", options.njmax);
  size->SetAttribute("nconmax", options.nconmax);
  size->SetAttribute("nstack", options.nstack);

  XMLElement* worldbody = mujoco->FirstChildElement("worldbody");
  XMLElement* root = FindBody(worldbody, hand.root_body);
  if (root == nullptr)
    throw InputError(
        fmt::format("{}: root body '{}' not in the MJCF", hand.source, hand.root_body));
  if (root->Parent() != worldbody) {
    throw InputError(
        fmt::format("{}: root body '{}' must be the top-level body", hand.source, hand.root_body));
  }
  ApplyHandContact(root, options.hand_contact);
  XMLElement* free = doc.NewElement("freejoint");
  free->SetAttribute("name", "gd_hand_root");
  root->InsertFirstChild(free);
  if (options.mount == HandMount::kMocap) {
    XMLElement* mocap = Child(doc, worldbody, "body");
    mocap->SetAttribute("name", "gd_hand_mocap");
    mocap->SetAttribute("mocap", "true");
    XMLElement* weld = Child(doc, FindOrAdd(doc, mujoco, "equality"), "weld");
    weld->SetAttribute("name", "gd_hand_mount");
    weld->SetAttribute("body1", "gd_hand_mocap");
    weld->SetAttribute("body2", hand.root_body.c_str());
    weld->SetAttribute("relpose", "0 0 0 1 0 0 0");
    weld->SetAttribute("solref", fmt::format("{} 1", F(options.mount_solref_timeconst)).c_str());
    if (options.mount_solimp_dmin > 0 && options.mount_solimp_dmax > 0 &&
        options.mount_solimp_width > 0) {
      weld->SetAttribute("solimp",
                         fmt::format("{} {} {}", F(options.mount_solimp_dmin),
                                     F(options.mount_solimp_dmax), F(options.mount_solimp_width))
                             .c_str());
    }
  }

  if (options.position_actuators) {
    // Joints another joint follows (mimic equalities) are driven through it.
    std::set<std::string> followers;
    if (XMLElement* equality = mujoco->FirstChildElement("equality")) {
      for (XMLElement* e = equality->FirstChildElement("joint"); e;
           e = e->NextSiblingElement("joint")) {
        if (const char* j = e->Attribute("joint1"); j && e->Attribute("joint2"))
          followers.insert(j);
      }
    }
    while (XMLElement* e = mujoco->FirstChildElement("actuator")) mujoco->DeleteChild(e);
    XMLElement* actuator = Child(doc, mujoco, "actuator");
    for (const HandJoint& joint : hand.joints) {
      if (followers.count(joint.name)) continue;
      XMLElement* a = Child(doc, actuator, "general");
      a->SetAttribute("name", ("gd_act_" + joint.name).c_str());
      a->SetAttribute("joint", joint.name.c_str());
      a->SetAttribute("gainprm", F(options.control.kp).c_str());
      a->SetAttribute("biastype", "affine");
      a->SetAttribute(
          "biasprm",
          fmt::format("0 {} {}", F(-options.control.kp), F(-options.control.kv)).c_str());
      if (joint.limited) {
        a->SetAttribute("ctrllimited", "true");
        a->SetAttribute("ctrlrange", fmt::format("{} {}", F(joint.lower), F(joint.upper)).c_str());
      }
      a->SetAttribute("forcelimited", "true");
      a->SetAttribute("forcerange", fmt::format("{} {}", F(-options.control.force_limit),
                                                F(options.control.force_limit))
                                        .c_str());
    }
  }

  // The object: every attribute explicit, so the hand file's defaults cannot leak in.
  double volume = 0;
  for (const TriangleMesh& piece : object.pieces) volume += std::abs(MeshVolume(piece));
  if (object.pieces.empty() || !(volume > 1e-12)) {
    throw InputError(fmt::format("object '{}': no pieces with volume", object.name));
  }
  const double density = (object.inertia ? object.inertia->mass_kg : object.mass_kg) / volume;
  XMLElement* asset = FindOrAdd(doc, mujoco, "asset");
  XMLElement* body = Child(doc, worldbody, "body");
  body->SetAttribute("name", "gd_object");
  if (options.object_slide) {
    const SceneOptions::ObjectSlide& slide = *options.object_slide;
    XMLElement* joint = Child(doc, body, "joint");
    joint->SetAttribute("name", "gd_object_root");
    joint->SetAttribute("type", "slide");
    joint->SetAttribute("axis", fmt::format("{} {} {}", F(slide.axis_W.x()), F(slide.axis_W.y()),
                                            F(slide.axis_W.z()))
                                    .c_str());
    joint->SetAttribute("limited", "true");
    joint->SetAttribute("range", fmt::format("0 {}", F(slide.range)).c_str());
    joint->SetAttribute("frictionloss", F(slide.frictionloss).c_str());
    // Dry friction as a stiff constraint: MuJoCo's default (0.02 s) lets a
    // pull below the friction creep the object along by centimetres a second.
    joint->SetAttribute("solreffriction", "0.004 1");
    joint->SetAttribute("solimpfriction", "0.99 0.999 0.001");
    joint->SetAttribute("damping", 0);
    joint->SetAttribute("armature", 0);
  } else if (options.object_free) {
    Child(doc, body, "freejoint")->SetAttribute("name", "gd_object_root");
  }
  if (object.inertia) {
    const MassProperties& mp = *object.inertia;
    XMLElement* inertial = Child(doc, body, "inertial");
    inertial->SetAttribute(
        "pos", fmt::format("{} {} {}", F(mp.p_OC.x()), F(mp.p_OC.y()), F(mp.p_OC.z())).c_str());
    inertial->SetAttribute("mass", F(mp.mass_kg).c_str());
    inertial->SetAttribute(
        "fullinertia",
        fmt::format("{} {} {} {} {} {}", F(mp.I_C(0, 0)), F(mp.I_C(1, 1)), F(mp.I_C(2, 2)),
                    F(mp.I_C(0, 1)), F(mp.I_C(0, 2)), F(mp.I_C(1, 2)))
            .c_str());
  }
  // A convex piece as a mesh geom of `parent`, with the object's contact parameters.
  auto add_piece = [&](XMLElement* parent, const std::string& name, const TriangleMesh& piece,
                       const char* rgba) {
    files[name + ".msh"] = EncodeMsh(piece);
    XMLElement* mesh = Child(doc, asset, "mesh");
    mesh->SetAttribute("name", name.c_str());
    mesh->SetAttribute("file", (name + ".msh").c_str());
    XMLElement* geom = Child(doc, parent, "geom");
    geom->SetAttribute("name", name.c_str());
    geom->SetAttribute("type", "mesh");
    geom->SetAttribute("mesh", name.c_str());
    geom->SetAttribute("contype", 1);
    geom->SetAttribute("conaffinity", 1);
    geom->SetAttribute("condim", 4);
    geom->SetAttribute(
        "friction",
        fmt::format("{} {} 0.0001", F(object.friction), F(object.torsional_friction)).c_str());
    geom->SetAttribute("solref", fmt::format("{} 1", F(object.solref_timeconst)).c_str());
    geom->SetAttribute("solimp", fmt::format("{} {} 0.001", F(object.solimp_dmin),
                                             F(std::max(object.solimp_dmin, 0.95)))
                                     .c_str());
    geom->SetAttribute("margin", 0);
    geom->SetAttribute("gap", 0);
    geom->SetAttribute("group", 0);
    geom->SetAttribute("rgba", rgba);
    return geom;
  };
  for (size_t i = 0; i < object.pieces.size(); ++i) {
    add_piece(body, fmt::format("gd_object_piece_{}", i), object.pieces[i], "0.8 0.6 0.4 1")
        ->SetAttribute("density", F(density).c_str());
  }
  for (size_t i = 0; i < options.fixtures.size(); ++i)
    add_piece(worldbody, fmt::format("gd_fixture_{}", i), options.fixtures[i], "0.45 0.55 0.7 1");

  if (options.support_z) {
    XMLElement* plane = Child(doc, worldbody, "geom");
    plane->SetAttribute("name", "gd_support");
    plane->SetAttribute("type", "plane");
    plane->SetAttribute("size", "0 0 1");  // infinite
    plane->SetAttribute("pos", fmt::format("0 0 {}", F(*options.support_z)).c_str());
    plane->SetAttribute("contype", 1);
    plane->SetAttribute("conaffinity", 1);
    plane->SetAttribute("condim", 4);
    plane->SetAttribute(
        "friction",
        fmt::format("{} {} 0.0001", F(object.friction), F(object.torsional_friction)).c_str());
    plane->SetAttribute("solref", fmt::format("{} 1", F(object.solref_timeconst)).c_str());
    plane->SetAttribute("group", 0);
    plane->SetAttribute("rgba", "0.9 0.9 0.88 1");
  }

  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::shared_ptr<const CompiledScene> CompileScene(const HandModel& hand, const SceneObject& object,
                                                  const SceneOptions& options) {
  auto scene = std::make_shared<CompiledScene>();
  std::map<std::string, std::string> files;
  scene->mjcf = ComposeSceneMjcf(hand, object, options, files);
  scene->model =
      CompileMjcf(scene->mjcf, files,
                  fmt::format("scene of hand '{}' and object '{}'", hand.name, object.name));
  const mjModel* m = scene->model.get();
  SceneLayout& L = scene->layout;

  L.hand_root_body = BodyId(m, hand.root_body);
  const int root_joint = JointId(m, "gd_hand_root");
  L.hand_root_qpos = m->jnt_qposadr[root_joint];
  L.hand_root_dof = m->jnt_dofadr[root_joint];
  if (options.mount == HandMount::kMocap)
    L.hand_mocap = m->body_mocapid[BodyId(m, "gd_hand_mocap")];
  for (const HandJoint& joint : hand.joints) {
    const int j = JointId(m, joint.name);
    L.hand_joint_qpos.push_back(m->jnt_qposadr[j]);
    L.hand_joint_dof.push_back(m->jnt_dofadr[j]);
    int actuator = -1;
    for (int a = 0; a < m->nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == j) actuator = a;
    L.hand_actuator.push_back(actuator);
  }
  L.object_body = BodyId(m, "gd_object");
  if (object.inertia && std::abs(m->body_mass[L.object_body] - object.inertia->mass_kg) >
                            1e-6 * object.inertia->mass_kg) {
    throw InputError(fmt::format(
        "scene of hand '{}' and object '{}': the object's own inertia was not applied (the hand "
        "file's <compiler inertiafromgeom> overrides it?)",
        hand.name, object.name));
  }
  if (options.object_free || options.object_slide) {
    const int j = JointId(m, "gd_object_root");
    L.object_qpos = m->jnt_qposadr[j];
    L.object_dof = m->jnt_dofadr[j];
    L.object_slides = options.object_slide.has_value();
  }
  for (size_t i = 0; i < options.fixtures.size(); ++i)
    L.fixture_geoms.push_back(mj_name2id(m, mjOBJ_GEOM, fmt::format("gd_fixture_{}", i).c_str()));
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    if (b == L.object_body) {
      L.object_geoms.push_back(g);
      continue;
    }
    while (b > 0 && b != L.hand_root_body) b = m->body_parentid[b];
    if (b == L.hand_root_body && (m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0))
      L.hand_geoms.push_back(g);
  }
  for (const Fingertip& tip : hand.fingertips) L.fingertip_body.push_back(BodyId(m, tip.body));
  if (options.support_z) L.support_geom = mj_name2id(m, mjOBJ_GEOM, "gd_support");
  return scene;
}

void SetHandState(const CompiledScene& scene, const HandState& state, mjData* d) {
  const mjModel* m = scene.model.get();
  const SceneLayout& L = scene.layout;
  if (state.q.size() != L.hand_joint_qpos.size()) {
    throw InputError(fmt::format("hand state has {} joint values, the hand has {} joints",
                                 state.q.size(), L.hand_joint_qpos.size()));
  }
  const Eigen::Vector3d p = state.X_WR.translation();
  const Eigen::Quaterniond quat(state.X_WR.linear());
  const double pose[7] = {p.x(), p.y(), p.z(), quat.w(), quat.x(), quat.y(), quat.z()};
  std::copy(pose, pose + 7, d->qpos + L.hand_root_qpos);
  if (L.hand_mocap >= 0) {
    std::copy(pose, pose + 3, d->mocap_pos + 3 * L.hand_mocap);
    std::copy(pose + 3, pose + 7, d->mocap_quat + 4 * L.hand_mocap);
  }
  for (size_t i = 0; i < state.q.size(); ++i) {
    d->qpos[L.hand_joint_qpos[i]] = state.q[i];
    if (L.hand_actuator[i] >= 0) d->ctrl[L.hand_actuator[i]] = state.q[i];
  }
  if (L.object_slides) {
    d->qpos[L.object_qpos] = 0;
  } else if (L.object_qpos >= 0) {
    const double identity[7] = {0, 0, 0, 1, 0, 0, 0};
    std::copy(identity, identity + 7, d->qpos + L.object_qpos);
  }
  std::fill(d->qvel, d->qvel + m->nv, 0.0);
  mj_kinematics(m, d);
}

std::shared_ptr<const CompiledScene> CompileHandOnlyScene(const HandModel& hand) {
  SceneObject stand_in;
  stand_in.name = "unreachable_stand_in";
  TriangleMesh cube;
  cube.vertices.resize(3, 8);
  for (int v = 0; v < 8; ++v) {
    cube.vertices.col(v) = Eigen::Vector3d((v & 1) ? 0.005 : -0.005, (v & 2) ? 0.005 : -0.005,
                                           ((v & 4) ? 0.005 : -0.005) - 10);
  }
  cube.faces.resize(3, 12);
  cube.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 3, 7, 4, 6, 5, 7,            //
      3, 1, 7, 6, 5, 4, 7, 6, 6, 2, 7, 3;
  stand_in.pieces = {cube};
  stand_in.mass_kg = 1;
  SceneOptions options;
  options.mount = HandMount::kFree;
  options.object_free = false;
  return CompileScene(hand, stand_in, options);
}

}  // namespace gd::assets

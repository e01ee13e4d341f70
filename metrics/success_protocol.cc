#include "metrics/success_protocol.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "assets/error.h"
#include "metrics/hand_object_distance.h"

namespace gd::metrics {
namespace {

using Clock = std::chrono::steady_clock;

// ±x, ±y, ±z of the object frame: DexGraspNet's six gravity directions.
const Eigen::Vector3d kDirections[6] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0},
                                        {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};

// "pull +x" for a pull along an axis of the object frame.
std::string PullName(const Eigen::Vector3d& direction) {
  int axis = 0;
  direction.cwiseAbs().maxCoeff(&axis);
  return fmt::format("pull {}{}", direction[axis] < 0 ? '-' : '+', "xyz"[axis]);
}

bool IsHandGeom(const assets::SceneLayout& L, int g) {
  return std::find(L.hand_geoms.begin(), L.hand_geoms.end(), g) != L.hand_geoms.end();
}
bool IsObjectGeom(const assets::SceneLayout& L, int g) {
  return std::find(L.object_geoms.begin(), L.object_geoms.end(), g) != L.object_geoms.end();
}

int HandObjectContacts(const mjModel* m, const mjData* d, const assets::SceneLayout& L,
                       std::map<std::string, int>* per_link = nullptr) {
  int n = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool hand1 = IsHandGeom(L, c.geom1), hand2 = IsHandGeom(L, c.geom2);
    if ((hand1 && IsObjectGeom(L, c.geom2)) || (hand2 && IsObjectGeom(L, c.geom1))) {
      ++n;
      if (per_link)
        (*per_link)[mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[hand1 ? c.geom1 : c.geom2])]++;
    }
  }
  return n;
}

// How many fingers touch the object: a finger is the subtree of its
// fingertip's body, so a jaw's pad and a distal phalanx's geoms all count.
int FingersInContact(const mjModel* m, const mjData* d, const assets::SceneLayout& L) {
  std::vector<bool> touching(L.fingertip_body.size(), false);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    int hand_geom = -1;
    if (IsHandGeom(L, c.geom1) && IsObjectGeom(L, c.geom2)) hand_geom = c.geom1;
    if (IsHandGeom(L, c.geom2) && IsObjectGeom(L, c.geom1)) hand_geom = c.geom2;
    if (hand_geom < 0) continue;
    for (int b = m->geom_bodyid[hand_geom]; b > 0; b = m->body_parentid[b]) {
      for (size_t k = 0; k < L.fingertip_body.size(); ++k)
        if (L.fingertip_body[k] == b) touching[k] = true;
    }
  }
  return static_cast<int>(std::count(touching.begin(), touching.end(), true));
}

bool SelfCollision(const mjModel* m, const mjData* d, const assets::SceneLayout& L) {
  for (size_t i = 0; i < L.hand_geoms.size(); ++i) {
    for (size_t k = i + 1; k < L.hand_geoms.size(); ++k) {
      const int a = L.hand_geoms[i], b = L.hand_geoms[k];
      const int ba = m->geom_bodyid[a], bb = m->geom_bodyid[b];
      // Neighbouring links overlap at their joints by design.
      if (ba == bb || m->body_parentid[ba] == bb || m->body_parentid[bb] == ba) continue;
      if (GeomPairDistance(m, d, a, b) < -1e-3) return true;
    }
  }
  return false;
}

// One squeeze constraint: a hand point near the object, the object's outward
// normal there (W), the gap (m, < 0 inside) and the row n·J over the hand's joints.
struct SqueezeRow {
  int geom = -1;
  double gap = 0;
  Eigen::VectorXd row;  // m per rad (or m per m) of each hand joint
};

// One row per near geom: penetrating geoms from MuJoCo's contacts (point and
// normal), geoms within squeeze_contact_distance from FCL's nearest points.
std::vector<SqueezeRow> SqueezeRows(const SuccessProtocol& protocol,
                                    const assets::CompiledScene& scene,
                                    const ObjectDistance& object, mjData* d) {
  const mjModel* m = scene.model.get();
  const assets::SceneLayout& L = scene.layout;
  const int n_joints = static_cast<int>(L.hand_joint_dof.size());
  std::vector<SqueezeRow> rows;
  std::vector<mjtNum> jacp(3 * m->nv);
  auto add_row = [&](int geom, const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W, double gap) {
    mj_jac(m, d, jacp.data(), nullptr, p_W.data(), m->geom_bodyid[geom]);
    SqueezeRow r{geom, gap, Eigen::VectorXd(n_joints)};
    for (int j = 0; j < n_joints; ++j) {
      const int dof = L.hand_joint_dof[j];
      r.row[j] =
          n_W.x() * jacp[dof] + n_W.y() * jacp[m->nv + dof] + n_W.z() * jacp[2 * m->nv + dof];
    }
    if (r.row.norm() < 1e-9) return;  // the root's own geoms: no finger moves them
    rows.push_back(std::move(r));
  };
  std::vector<bool> done(m->ngeom, false);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool hand_first = IsHandGeom(L, c.geom1);
    const int hand_geom = hand_first ? c.geom1 : c.geom2;
    if (!IsHandGeom(L, hand_geom) || !IsObjectGeom(L, hand_first ? c.geom2 : c.geom1) ||
        done[hand_geom])
      continue;
    done[hand_geom] = true;
    // The contact normal points from geom1 to geom2; we want object -> hand.
    // Up to dexgraspnet version 3 the sign was the other way round, which
    // pulled touching links out of the object (TwoFingerSqueeze test):
    // "least-norm" keeps that, so that the presets that use it do not move.
    Eigen::Vector3d n(c.frame[0], c.frame[1], c.frame[2]);
    if (hand_first != (protocol.squeeze == "least-norm")) n = -n;
    add_row(hand_geom, Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]), n, c.dist);
  }
  const Eigen::Isometry3d X_WO = ObjectPose(scene, d), X_OW = X_WO.inverse();
  for (int g : L.hand_geoms) {
    if (done[g]) continue;
    const ObjectDistance::Gap gap =
        object.GeomGap(m, d, g, X_OW, protocol.squeeze_contact_distance);
    if (!(gap.distance > 0 && gap.distance < protocol.squeeze_contact_distance)) continue;
    const Eigen::Vector3d n = X_WO.linear() * (gap.p_geom - gap.p_object).normalized();
    add_row(g, X_WO * gap.p_geom, n, gap.distance);
  }
  return rows;
}

// The squeeze's change of each hand joint's target (SuccessProtocol::squeeze).
std::vector<double> SqueezeDelta(const SuccessProtocol& protocol,
                                 const assets::CompiledScene& scene, const ObjectDistance& object,
                                 mjData* d) {
  const mjModel* m = scene.model.get();
  const assets::SceneLayout& L = scene.layout;
  const int n_joints = static_cast<int>(L.hand_joint_dof.size());
  std::vector<SqueezeRow> rows = SqueezeRows(protocol, scene, object, d);
  const double cap = protocol.squeeze_max_joint_delta;
  const double depth = protocol.squeeze_depth;
  if (protocol.squeeze != "least-norm") {
    // One row per link: its geom nearest the object (a link's several geoms
    // would ask the same motion twice).
    std::map<int, SqueezeRow> nearest;
    for (SqueezeRow& r : rows) {
      const int body = m->geom_bodyid[r.geom];
      auto it = nearest.find(body);
      if (it == nearest.end() || r.gap < it->second.gap) nearest[body] = std::move(r);
    }
    rows.clear();
    for (auto& [body, r] : nearest) {
      // A link that cannot reach its target within the cap cannot move toward the object.
      if (cap > 0 && (r.gap + depth) > cap * r.row.norm()) continue;
      rows.push_back(std::move(r));
    }
  }
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(n_joints);
  if (!rows.empty() && protocol.squeeze == "force") {
    for (const SqueezeRow& r : rows) {
      // Close the gap first (the row's own least-norm motion), then press.
      if (r.gap > 0) dq -= r.row * (r.gap / r.row.squaredNorm());
      for (int j = 0; j < n_joints; ++j) {
        const int a = L.hand_actuator[j];
        const double kp = a >= 0 ? m->actuator_gainprm[a * mjNGAIN] : 0;
        if (kp > 0) dq[j] -= r.row[j] * protocol.squeeze_force / kp;
      }
    }
  } else if (!rows.empty()) {
    Eigen::MatrixXd A(rows.size(), n_joints);
    Eigen::VectorXd b(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      A.row(r) = rows[r].row;
      b[r] = -(rows[r].gap + depth);
    }
    const Eigen::MatrixXd AAt = A * A.transpose();
    const double damping = protocol.squeeze == "least-norm"
                               ? 1e-6
                               : protocol.squeeze_damping * AAt.trace() / AAt.rows();
    dq = A.transpose() *
         (AAt + damping * Eigen::MatrixXd::Identity(A.rows(), A.rows())).ldlt().solve(b);
  }
  std::vector<double> delta(n_joints, 0.0);
  for (int j = 0; j < n_joints; ++j)
    delta[j] = protocol.squeeze == "least-norm" || cap <= 0 ? dq[j] : std::clamp(dq[j], -cap, cap);
  return delta;
}

double Clamp(const assets::HandJoint& joint, double q) {
  return joint.limited ? std::clamp(q, joint.lower, joint.upper) : q;
}

std::string Warnings(const mjData* d) {
  std::string out;
  const std::pair<int, const char*> kinds[] = {{mjWARN_BADQACC, "BADQACC"},
                                               {mjWARN_BADQVEL, "BADQVEL"},
                                               {mjWARN_BADQPOS, "BADQPOS"},
                                               {mjWARN_CNSTRFULL, "CNSTRFULL"},
                                               {mjWARN_CONTACTFULL, "CONTACTFULL"}};
  for (const auto& [kind, name] : kinds) {
    if (d->warning[kind].number > 0)
      out += fmt::format("{}{} x{}", out.empty() ? "" : ", ", name, d->warning[kind].number);
  }
  return out;
}

// The terms of a success rule ("contact+pose").
struct RuleTerms {
  bool contact = false, pose = false, fingers = false;
};

RuleTerms ParseRule(const SuccessProtocol& protocol, const assets::HandModel& hand,
                    const assets::SceneLayout& L) {
  RuleTerms rule;
  for (size_t begin = 0; begin <= protocol.success_rule.size();) {
    const size_t end =
        std::min(protocol.success_rule.find('+', begin), protocol.success_rule.size());
    const std::string term = protocol.success_rule.substr(begin, end - begin);
    bool& flag = term == "contact" ? rule.contact
                 : term == "pose"  ? rule.pose
                 : term == "fingers"
                     ? rule.fingers
                     : throw InputError(fmt::format(
                           "success_rule: expected terms contact, pose or fingers joined by '+', "
                           "found '{}' in '{}'",
                           term, protocol.success_rule));
    flag = true;
    begin = end + 1;
  }
  if (rule.fingers && static_cast<int>(L.fingertip_body.size()) < protocol.min_fingers) {
    throw InputError(fmt::format("success_rule 'fingers' needs {} fingers; hand '{}' has {}",
                                 protocol.min_fingers, hand.name, L.fingertip_body.size()));
  }
  return rule;
}

// MuJoCo's deepest hand–object or hand–hand contact (m, >= 0) after mj_forward.
double DeepestContact(const mjData* d, const assets::SceneLayout& L) {
  double deepest = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool hand1 = IsHandGeom(L, c.geom1), hand2 = IsHandGeom(L, c.geom2);
    const bool counts = (hand1 && hand2) || (hand1 && IsObjectGeom(L, c.geom2)) ||
                        (hand2 && IsObjectGeom(L, c.geom1));
    if (counts) deepest = std::max(deepest, -c.dist);
  }
  return deepest;
}

// MuJoCo's deepest contact (m, >= 0) of the hand with the support or a
// fixture (static geometry) after mj_forward.
double DeepestSupportContact(const mjData* d, const assets::SceneLayout& L) {
  auto is_static = [&L](int g) {
    return g == L.support_geom ||
           std::find(L.fixture_geoms.begin(), L.fixture_geoms.end(), g) != L.fixture_geoms.end();
  };
  double deepest = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if ((is_static(c.geom1) && IsHandGeom(L, c.geom2)) ||
        (is_static(c.geom2) && IsHandGeom(L, c.geom1)))
      deepest = std::max(deepest, -c.dist);
  }
  return deepest;
}

// The largest motion from the reference, and where it was reached.
struct Extremes {
  double translation = 0, rotation = 0;
  PoseVector farthest{}, most_turned{};
  void Add(const PoseVector& reference, const PoseVector& pose) {
    const auto [t, r] = MotionBetween(reference, pose);
    if (t >= translation) translation = t, farthest = pose;
    if (r >= rotation) rotation = r, most_turned = pose;
  }
};

// What mj_step reads of mjData besides the model: the state, the inputs and
// the solver's warm start. Restoring it gives bitwise the steps the saved
// data would take, without mj_makeData's allocation (megabytes, every page
// touched) or mj_copyData's full copy per test.
class SimulationState {
 public:
  explicit SimulationState(const mjModel* m)
      : qpos_(m->nq),
        qvel_(m->nv),
        qacc_warmstart_(m->nv),
        qfrc_applied_(m->nv),
        act_(m->na),
        ctrl_(m->nu),
        mocap_pos_(3 * m->nmocap),
        mocap_quat_(4 * m->nmocap),
        xfrc_applied_(6 * m->nbody) {}
  void Save(const mjData* d) {
    ForEachArray(d, [](std::vector<mjtNum>& kept, const mjtNum* live) {
      std::copy(live, live + kept.size(), kept.begin());
    });
    time_ = d->time;
  }
  void Restore(mjData* d) {
    ForEachArray(d, [](std::vector<mjtNum>& kept, mjtNum* live) {
      std::copy(kept.begin(), kept.end(), live);
    });
    d->time = time_;
  }

 private:
  template <typename Data, typename F>
  void ForEachArray(Data* d, F&& f) {
    f(qpos_, d->qpos), f(qvel_, d->qvel), f(qacc_warmstart_, d->qacc_warmstart);
    f(qfrc_applied_, d->qfrc_applied), f(act_, d->act), f(ctrl_, d->ctrl);
    f(mocap_pos_, d->mocap_pos), f(mocap_quat_, d->mocap_quat), f(xfrc_applied_, d->xfrc_applied);
  }
  std::vector<mjtNum> qpos_, qvel_, qacc_warmstart_, qfrc_applied_, act_, ctrl_, mocap_pos_,
      mocap_quat_, xfrc_applied_;
  mjtNum time_ = 0;
};

}  // namespace

double PartIdentification(const std::vector<int>& contacts_per_piece,
                          const std::vector<std::string>& piece_labels, const std::string& part) {
  if (contacts_per_piece.size() != piece_labels.size()) {
    throw InputError(fmt::format("part identification: {} contact counts for {} labelled pieces",
                                 contacts_per_piece.size(), piece_labels.size()));
  }
  int on = 0, total = 0;
  for (size_t i = 0; i < piece_labels.size(); ++i) {
    total += contacts_per_piece[i];
    if (piece_labels[i] == part) on += contacts_per_piece[i];
  }
  return total > 0 && 2 * on >= total ? 1.0 : 0.0;
}

std::vector<std::string> SuccessProtocolNames() {
  return {"dexgraspnet", "dexgraspnet-isaac", "dexgraspbench", "jaw-lift-shake", "postgrasp"};
}

SuccessProtocol SuccessProtocolPreset(const std::string& name) {
  SuccessProtocol p;
  if (name == "dexgraspnet") return p;
  if (name == "dexgraspnet-isaac") {
    p.name = name;
    p.version = 1;
    p.success_rule = "contact";
    p.squeeze = "least-norm";
    p.settled_time = 0.2;  // as when its figures were measured
    return p;
  }
  if (name == "dexgraspbench") {
    // DexGraspBench's fc_mocap evaluation (docs/protocols.md lists what
    // MuJoCo 2.2.2 makes us do differently).
    p.name = name;
    p.version = 3;
    p.squeeze = "least-norm";  // its grasps bring their own squeeze
    p.timestep = 0.004;
    p.object_mass_kg = 0.1;
    p.friction = 0.6;
    p.torsional_friction = 0.02;
    p.contact_solref_timeconst = 0.02;  // object geoms keep MuJoCo's defaults
    p.contact_solimp_dmin = 0.9;
    p.hand_friction = 0.6;
    p.hand_torsional_friction = 0.02;
    p.hand_solref_timeconst = 0.005;
    p.hand_solimp_dmin = 0.5;
    p.hand_solimp_dmax = 0.99;
    p.hand_solimp_width = 0.0001;
    p.pregrasp_open_fraction = 0.1;
    p.approach_time = 0.4;
    p.squeeze_time = 0.4;
    p.interpolation_targets = 10;
    p.settle_time = 0;
    p.pull_acceleration = 10;
    p.test_time = 2.0;
    p.success_rule = "pose";
    p.motion_frame = "world";
    p.pose_check_steps = 50;
    p.stop_when_decided = false;  // it runs every test to its end unless it fails
    p.max_start_penetration = 0.01;
    p.start_check = "pregrasp";
    return p;
  }
  if (name == "jaw-lift-shake") {
    p.name = name;
    p.version = 3;
    // The force squeeze's rows do not see a coupled linkage (the 2F-85's
    // followers move through equalities, not the driver's Jacobian), so
    // the jaw would not press: JawPhysicsTest's mug handle drops.
    p.squeeze = "least-norm";
    p.friction = 1.0;  // rubber pads on everyday objects
    p.test_motion = "lift-shake";
    p.success_rule = "fingers+pose";
    p.stop_when_decided = true;
    return p;
  }
  if (name == "postgrasp") {
    p.name = name;
    p.version = 1;
    // The force squeeze does not carry the manipulation tests' lifted bottle
    // (ManipulationBenchmark): a press scaled to the weight is still to be chosen.
    p.squeeze = "least-norm";
    p.friction = 1.0;  // everyday objects, as jaw-lift-shake
    p.test_motion = "postgrasp";
    return p;
  }
  std::string known;
  for (const std::string& n : SuccessProtocolNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(fmt::format("unknown success protocol '{}' (known: {})", name, known));
}

std::optional<std::pair<std::string, std::string>> ProtocolProblem(const SuccessProtocol& p) {
  auto one_of = [](const std::string& value, std::initializer_list<const char*> names) {
    for (const char* name : names)
      if (value == name) return true;
    return false;
  };
  auto expected = [](const std::string& field, const char* what, const std::string& found) {
    return std::make_pair(field, fmt::format("expected {}, found '{}'", what, found));
  };
  for (size_t begin = 0; begin <= p.success_rule.size();) {
    const size_t end = std::min(p.success_rule.find('+', begin), p.success_rule.size());
    if (!one_of(p.success_rule.substr(begin, end - begin), {"contact", "pose", "fingers"}))
      return expected("success_rule", "terms contact, pose or fingers joined by '+'",
                      p.success_rule);
    begin = end + 1;
  }
  if (!one_of(p.test_motion, {"pull", "lift-shake", "postgrasp"}))
    return expected("test_motion", "pull, lift-shake or postgrasp", p.test_motion);
  if (!one_of(p.motion_frame, {"hand", "world"}))
    return expected("motion_frame", "hand or world", p.motion_frame);
  if (!one_of(p.start_check, {"grasp", "pregrasp"}))
    return expected("start_check", "grasp or pregrasp", p.start_check);
  if (!one_of(p.squeeze, {"bounded", "force", "least-norm"}))
    return expected("squeeze", "bounded, force or least-norm", p.squeeze);
  if (!one_of(p.integrator, {"Euler", "RK4", "implicit"}))
    return expected("integrator", "Euler, RK4 or implicit", p.integrator);
  // Past these a trial cannot be simulated in a sane time, or at all: MuJoCo
  // needs steps well under the contacts' time constants.
  constexpr double kMaxTimestep = 0.05, kMaxPhase = 600, kMaxIterations = 1e5;
  if (!(p.timestep > 0 && p.timestep <= kMaxTimestep))
    return std::make_pair(
        "timestep", fmt::format("expected > 0 and <= {} s, found {}", kMaxTimestep, p.timestep));
  std::optional<std::pair<std::string, std::string>> problem;
  SuccessProtocol fields = p;  // ForEachField lends its fields mutably
  fields.ForEachField([&](const char* name, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      const std::string key = name;
      const bool is_time = key.size() > 5 && key.compare(key.size() - 5, 5, "_time") == 0;
      const bool is_count = std::is_same_v<T, int> && key != "version";
      if (problem) return;
      if (!(value >= 0) || !std::isfinite(static_cast<double>(value)))
        problem =
            std::make_pair(key, fmt::format("expected a finite number >= 0, found {}", value));
      else if (is_time && value > kMaxPhase)
        problem = std::make_pair(key, fmt::format("expected <= {} s, found {}", kMaxPhase, value));
      else if (is_count && value > kMaxIterations)
        problem =
            std::make_pair(key, fmt::format("expected <= {:g}, found {}", kMaxIterations, value));
    }
  });
  return problem;
}

assets::SceneOptions SceneOptionsFor(const SuccessProtocol& protocol,
                                     const assets::HandControl& control) {
  if (protocol.integrator != "Euler" && protocol.integrator != "RK4" &&
      protocol.integrator != "implicit") {
    throw InputError(fmt::format("integrator: expected Euler, RK4 or implicit, found '{}'",
                                 protocol.integrator));
  }
  assets::SceneOptions options;
  options.timestep = protocol.timestep;
  options.integrator = protocol.integrator;
  options.mount_solref_timeconst = protocol.mount_solref_timeconst;
  options.mount_solimp_dmin = protocol.mount_solimp_dmin;
  options.mount_solimp_dmax = protocol.mount_solimp_dmax;
  options.mount_solimp_width = protocol.mount_solimp_width;
  options.solver_iterations = protocol.solver_iterations;
  options.noslip_iterations = protocol.noslip_iterations;
  options.impratio = protocol.impratio;
  options.mount = assets::HandMount::kMocap;
  options.control = control;
  options.hand_contact = {protocol.hand_friction,         protocol.hand_torsional_friction,
                          protocol.hand_solref_timeconst, protocol.hand_solimp_dmin,
                          protocol.hand_solimp_dmax,      protocol.hand_solimp_width};
  return options;
}

void ApplyToObject(const SuccessProtocol& protocol, assets::SceneObject& object) {
  double volume = 0;
  for (const assets::TriangleMesh& piece : object.pieces)
    volume += std::abs(assets::MeshVolume(piece));
  object.mass_kg =
      protocol.object_mass_kg > 0 ? protocol.object_mass_kg : protocol.object_density * volume;
  object.friction = protocol.friction;
  object.solref_timeconst = protocol.contact_solref_timeconst;
  object.solimp_dmin = protocol.contact_solimp_dmin;
  object.torsional_friction = protocol.torsional_friction;
}

SuccessResult EvaluateSuccess(const SuccessProtocol& protocol, const assets::CompiledScene& scene,
                              const assets::HandModel& hand, const GraspToTest& grasp,
                              const ObjectDistance& object_distance, mjData* d) {
  const mjModel* m = scene.model.get();
  const assets::SceneLayout& L = scene.layout;
  if (L.object_qpos < 0 || L.hand_mocap < 0) {
    throw InputError("the success protocol needs a free object and a mocap-mounted hand");
  }
  const RuleTerms rule = ParseRule(protocol, hand, L);
  SuccessResult result;
  auto finite = [](const assets::HandState& state) {
    return state.X_WR.matrix().allFinite() &&
           std::all_of(state.q.begin(), state.q.end(), [](double q) { return std::isfinite(q); });
  };
  if (!finite(grasp.grasp) || (grasp.pregrasp && !finite(*grasp.pregrasp)) ||
      (grasp.squeeze && !finite(*grasp.squeeze))) {
    result.outcome = "invalid_input";
    result.reason = "the grasp has a non-finite pose or joint value";
    return result;
  }

  // Diagnostics at the grasp pose.
  mj_resetData(m, d);
  assets::SetHandState(scene, grasp.grasp, d);
  mj_forward(m, d);
  result.n_contacts = HandObjectContacts(m, d, L, &result.contacts_per_link);
  const Eigen::Isometry3d X_OW = ObjectPose(scene, d).inverse();
  for (int g : L.hand_geoms) {
    result.penetration_max =
        std::max(result.penetration_max, -object_distance.GeomSignedDistance(m, d, g, X_OW, 0));
  }
  result.self_collision = SelfCollision(m, d, L);
  if (L.support_geom >= 0 || !L.fixture_geoms.empty())
    result.support_penetration = DeepestSupportContact(d, L);
  if (grasp.contacts_per_piece) {
    // Which pieces the hand touches at the grasp: hand geoms within
    // part_contact_distance of each piece (FCL on MuJoCo's own geometry).
    result.contacts_per_piece.assign(L.object_geoms.size(), 0);
    for (size_t k = 0; k < L.object_geoms.size(); ++k) {
      for (int g : L.hand_geoms) {
        result.contacts_per_piece[k] +=
            GeomPairDistance(m, d, g, L.object_geoms[k]) <= protocol.part_contact_distance;
      }
    }
  }
  const bool world_frame = protocol.motion_frame == "world";
  // The object in the motion frame, from the free joints' qpos: after
  // mj_step the body poses (xpos) still describe the state before the step.
  // Both poses are of the same instant, so a lift does not read as motion in
  // the hand frame.
  // A slide's object is at its rest pose moved along the axis (in W, as it rests at the identity).
  const mjtNum* slide_axis =
      L.object_slides ? m->jnt_axis + 3 * m->dof_jntid[L.object_dof] : nullptr;
  auto object_pose = [&]() {
    const mjtNum* o = d->qpos + L.object_qpos;
    Eigen::Vector3d p;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (slide_axis != nullptr) {
      p = o[0] * Eigen::Vector3d(slide_axis[0], slide_axis[1], slide_axis[2]);
    } else {
      p = Eigen::Vector3d(o[0], o[1], o[2]);
      q = Eigen::Quaterniond(o[3], o[4], o[5], o[6]);
    }
    if (!world_frame) {
      const mjtNum* h = d->qpos + L.hand_root_qpos;
      const Eigen::Quaterniond q_WH = Eigen::Quaterniond(h[3], h[4], h[5], h[6]).normalized();
      p = q_WH.conjugate() * (p - Eigen::Vector3d(h[0], h[1], h[2]));
      q = q_WH.conjugate() * q;
    }
    q.normalize();
    return PoseVector{p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
  };
  result.reference = object_pose();

  // Targets: pre-grasp -> grasp -> squeeze.
  const size_t n_joints = hand.joints.size();
  std::vector<double> q_grasp = grasp.grasp.q, q_squeeze(n_joints), q_pre(n_joints);
  if (grasp.squeeze) {
    q_squeeze = grasp.squeeze->q;
    if (q_squeeze.size() == q_grasp.size()) {
      result.squeeze_delta.resize(n_joints);
      for (size_t j = 0; j < n_joints; ++j) result.squeeze_delta[j] = q_squeeze[j] - q_grasp[j];
    }
  } else {
    result.squeeze_delta = SqueezeDelta(protocol, scene, object_distance, d);
    for (size_t j = 0; j < n_joints; ++j)
      q_squeeze[j] = Clamp(hand.joints[j], q_grasp[j] + result.squeeze_delta[j]);
  }
  const Eigen::Isometry3d X_WR_grasp = grasp.grasp.X_WR;
  const Eigen::Isometry3d X_WR_squeeze = grasp.squeeze ? grasp.squeeze->X_WR : X_WR_grasp;
  for (size_t j = 0; j < n_joints; ++j) {
    const double open = Clamp(hand.joints[j], 0.0);
    q_pre[j] = q_grasp[j] + protocol.pregrasp_open_fraction * (open - q_grasp[j]);
  }
  assets::HandState start = grasp.pregrasp.value_or(assets::HandState{X_WR_grasp, q_pre});
  if (protocol.approach_time <= 0) start = grasp.grasp;

  // The start, judged where the protocol says.
  if (protocol.start_check == "pregrasp") {
    mj_resetData(m, d);
    assets::SetHandState(scene, start, d);
    mj_forward(m, d);
    result.start_penetration = DeepestContact(d, L);
  } else if (protocol.start_check == "grasp") {
    result.start_penetration = std::max(result.penetration_max, result.support_penetration);
  } else {
    throw InputError(
        fmt::format("start_check: expected grasp or pregrasp, found '{}'", protocol.start_check));
  }
  if (protocol.max_start_penetration > 0 &&
      result.start_penetration > protocol.max_start_penetration) {
    result.verdict = GraspVerdict::kFailed;
    result.outcome = "penetrating_start";
    result.failed_phase = "start";
    result.reason =
        fmt::format("the {} starts {:.1f} mm inside {} (limit {:.1f} mm)", protocol.start_check,
                    1e3 * result.start_penetration,
                    protocol.start_check == "grasp"
                        ? (result.support_penetration > result.penetration_max
                               ? (L.fixture_geoms.empty() ? "the table" : "the table or a fixture")
                               : "the object")
                        : "the object or itself",
                    1e3 * protocol.max_start_penetration);
    return result;
  }

  const double dt = m->opt.timestep;
  const int approach_steps = static_cast<int>(std::lround(protocol.approach_time / dt));
  const int squeeze_steps = static_cast<int>(std::lround(protocol.squeeze_time / dt));
  const int settle_steps = static_cast<int>(std::lround(protocol.settle_time / dt));
  const bool lift_shake = protocol.test_motion == "lift-shake";
  const bool postgrasp = protocol.test_motion == "postgrasp";
  if (!lift_shake && !postgrasp && protocol.test_motion != "pull") {
    throw InputError(fmt::format("test_motion: expected pull, lift-shake or postgrasp, found '{}'",
                                 protocol.test_motion));
  }
  if (L.object_slides && !postgrasp) {
    throw InputError("an object on a slide can only be tested with test_motion postgrasp");
  }
  if (!world_frame && protocol.motion_frame != "hand") {
    throw InputError(
        fmt::format("motion_frame: expected hand or world, found '{}'", protocol.motion_frame));
  }
  const bool supported = L.support_geom >= 0;
  // On a support, pulls start once the hand has lifted the object clear.
  const int lift_steps = supported && !lift_shake && !postgrasp
                             ? static_cast<int>(std::lround(protocol.lift_time / dt))
                             : 0;
  const double shake_period = protocol.shake_cycles / protocol.shake_frequency;  // s per axis
  const int test_steps = static_cast<int>(
      std::lround((lift_shake ? protocol.lift_time + 2 * shake_period : protocol.test_time) / dt));
  const int settled_steps = std::max(1, static_cast<int>(std::lround(protocol.settled_time / dt)));
  const double mass = m->body_subtreemass[L.object_body];
  const double max_rotation = protocol.max_rotation_deg * M_PI / 180;
  const int check_every = protocol.pose_check_steps;
  // Phase progress after step i of n: every step, or in interpolation_targets jumps.
  auto progress = [&](int i, int n) {
    const int targets = protocol.interpolation_targets;
    if (targets <= 0 || n < targets) return static_cast<double>(i) / n;
    const int inner = n / targets;
    return std::min(1.0, static_cast<double>((i + inner - 1) / inner) / targets);
  };
  // The hand's lift, a smoothstep to lift_height over lift_time, t s in.
  auto lift_offset = [&](double t) {
    const double s = std::clamp(t / protocol.lift_time, 0.0, 1.0);
    return Eigen::Vector3d(0, 0, protocol.lift_height * s * s * (3 - 2 * s));
  };
  // The hand's offset from the grasp pose during a lift-shake test: the
  // lift, then a sine along x and one along y.
  auto hand_offset = [&](double t) {
    Eigen::Vector3d offset = lift_offset(t);
    const double t_shake = t - protocol.lift_time;
    if (t_shake > 0 && t_shake < 2 * shake_period) {
      const int axis = t_shake < shake_period ? 0 : 1;
      offset[axis] = protocol.shake_amplitude * std::sin(2 * M_PI * protocol.shake_frequency *
                                                         (t_shake - axis * shake_period));
    }
    return offset;
  };
  auto set_targets = [&](const std::vector<double>& a, const std::vector<double>& b, double s) {
    for (size_t j = 0; j < n_joints; ++j)
      if (L.hand_actuator[j] >= 0) d->ctrl[L.hand_actuator[j]] = a[j] + s * (b[j] - a[j]);
  };
  auto set_mocap = [&](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
    const Eigen::Vector3d p = a.translation() + s * (b.translation() - a.translation());
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear()));
    double* mp = d->mocap_pos + 3 * L.hand_mocap;
    double* mq = d->mocap_quat + 4 * L.hand_mocap;
    mp[0] = p.x(), mp[1] = p.y(), mp[2] = p.z();
    mq[0] = q.w(), mq[1] = q.x(), mq[2] = q.y(), mq[3] = q.z();
  };

  const Clock::time_point wall_start = Clock::now();
  std::string diverged;
  auto step = [&]() -> bool {
    const Clock::time_point before = Clock::now();
    mj_step(m, d);
    result.step_seconds += std::chrono::duration<double>(Clock::now() - before).count();
    ++result.steps;
    if (grasp.on_step) grasp.on_step(*d);
    diverged = Warnings(d);
    if (diverged.empty() &&
        std::chrono::duration<double>(Clock::now() - wall_start).count() > protocol.timeout) {
      diverged = "TIMEOUT";
    }
    return diverged.empty();
  };
  std::string phase;  // what the hand is doing: SuccessResult::failed_phase's names
  auto fail_simulation = [&](const std::string& while_doing) {
    result.verdict = GraspVerdict::kError;
    result.failed_phase = phase;
    const bool full = diverged.find("FULL") != std::string::npos;
    if (diverged == "TIMEOUT") {
      result.outcome = "timeout";
      result.reason = fmt::format("the grasp took more than {:g} s of wall time (protocol.timeout)",
                                  protocol.timeout);
    } else {
      result.outcome = full ? "buffer_full" : "diverged";
      result.reason =
          fmt::format("MuJoCo warned {} at t = {:.3f} s while {}{}", diverged, d->time, while_doing,
                      full ? ": raise njmax/nconmax" : ": the simulation diverged");
    }
    result.sim_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  };

  // The approach, squeeze, hold (and lift), once: every test starts from a
  // copy of where they end. MuJoCo is deterministic, so this is the state
  // each test would reach by simulating them itself.
  mj_resetData(m, d);
  assets::SetHandState(scene, start, d);
  mj_forward(m, d);
  double* force = d->xfrc_applied + 6 * L.object_body;
  if (supported) force[2] = -mass * protocol.pull_acceleration;  // its weight, on the table
  Extremes squeeze;
  // With stop_when_decided, the closing ends once the pose rule has failed:
  // the extremes only grow, so no test can pass after it.
  bool moved_out = false;
  auto track_squeeze = [&] {
    if (check_every != 0) return;
    squeeze.Add(result.reference, object_pose());
    moved_out = protocol.stop_when_decided && rule.pose &&
                (squeeze.translation > protocol.max_translation || squeeze.rotation > max_rotation);
  };
  bool ok = true;
  phase = start.X_WR.isApprox(X_WR_grasp, 1e-12) ? "closing" : "approach";
  for (int i = 1; ok && !moved_out && i <= approach_steps; ++i) {
    const double s = progress(i, approach_steps);
    set_mocap(start.X_WR, X_WR_grasp, s);
    set_targets(start.q, q_grasp, s);
    ok = step();
    track_squeeze();
  }
  if (!moved_out) phase = "squeeze";
  for (int i = 1; ok && !moved_out && i <= squeeze_steps; ++i) {
    const double s = progress(i, squeeze_steps);
    if (grasp.squeeze) set_mocap(X_WR_grasp, X_WR_squeeze, s);
    set_targets(q_grasp, q_squeeze, s);
    ok = step();
    track_squeeze();
  }
  set_targets(q_squeeze, q_squeeze, 0);
  for (int i = 1; ok && !moved_out && i <= settle_steps; ++i) {
    ok = step();
    track_squeeze();
  }
  if (!moved_out && lift_steps > 0) phase = "lift";
  for (int i = 1; ok && !moved_out && i <= lift_steps; ++i) {
    Eigen::Isometry3d X_WR = X_WR_squeeze;
    X_WR.translation() += lift_offset(i * dt);
    set_mocap(X_WR, X_WR, 0);
    ok = step();
    track_squeeze();
  }
  if (!ok) {
    fail_simulation("closing the hand");
    return result;
  }
  const PoseVector pull_start = object_pose();
  std::tie(result.squeeze_translation, result.squeeze_rotation) =
      MotionBetween(result.reference, pull_start);
  result.squeeze_max_translation = squeeze.translation;
  result.squeeze_max_rotation = squeeze.rotation;
  Eigen::Isometry3d X_WR_test = X_WR_squeeze;
  X_WR_test.translation() += lift_offset(lift_steps * dt);
  if (moved_out) {
    result.verdict = GraspVerdict::kFailed;
    result.failed_phase = phase;
    const bool touching = HandObjectContacts(m, d, L) > 0;
    result.outcome = touching ? "moved" : "dropped";
    result.reason = fmt::format(
        "closing the hand: the object moved up to {:.1f} mm and turned up to {:.1f}° relative to "
        "the {} (bound {:g} mm, {:g}°){}",
        1e3 * squeeze.translation, squeeze.rotation * 180 / M_PI, world_frame ? "world" : "hand",
        1e3 * protocol.max_translation, protocol.max_rotation_deg,
        touching ? "" : " and lost contact");
    result.sim_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
    return result;
  }
  if (postgrasp) {
    // Each waypoint moves the wrist by its pose relative to the grasp and
    // the joints by its joints' change from the grasp's, from where the
    // squeeze left them.
    phase = "postgrasp";
    PostgraspOutcome out;
    out.waypoints = static_cast<int>(grasp.postgrasp.size());
    const int waypoint_steps =
        std::max(1, static_cast<int>(std::lround(protocol.waypoint_time / dt)));
    const Eigen::Isometry3d X_RW_grasp = X_WR_grasp.inverse();
    Eigen::Isometry3d X_WR_from = X_WR_squeeze;
    std::vector<double> q_from = q_squeeze;
    Extremes extremes = squeeze;
    bool checked = false;
    auto check = [&](double travel) {
      const bool in_bound =
          extremes.translation <= protocol.max_translation && extremes.rotation <= max_rotation;
      const bool touching = HandObjectContacts(m, d, L) > 0;
      out.grasp_held = touching && (!rule.pose || in_bound);
      out.check_travel = travel;
      out.grasp_reason = fmt::format(
          "after {:.0f} mm of the post-grasp motion the object {} and had moved up to {:.1f} mm "
          "and turned up to {:.1f}° relative to the {} (bound {:g} mm, {:g}°)",
          1e3 * travel, touching ? "touched the hand" : "no longer touched the hand",
          1e3 * extremes.translation, extremes.rotation * 180 / M_PI,
          world_frame ? "world" : "hand", 1e3 * protocol.max_translation,
          protocol.max_rotation_deg);
      checked = true;
    };
    const double t_start = d->time;
    for (const assets::HandState& waypoint : grasp.postgrasp) {
      const Eigen::Isometry3d X_WR_to = waypoint.X_WR * X_RW_grasp * X_WR_squeeze;
      std::vector<double> q_to = q_squeeze;
      if (waypoint.q.size() == n_joints)
        for (size_t j = 0; j < n_joints; ++j)
          q_to[j] = Clamp(hand.joints[j], q_squeeze[j] + waypoint.q[j] - q_grasp[j]);
      const double leg = (X_WR_to.translation() - X_WR_from.translation()).norm();
      for (int i = 1; ok && i <= waypoint_steps; ++i) {
        const double s = static_cast<double>(i) / waypoint_steps;
        set_mocap(X_WR_from, X_WR_to, s);
        set_targets(q_from, q_to, s);
        ok = step();
        if (!checked) extremes.Add(result.reference, object_pose());
        if (!checked && out.path_length + s * leg >= protocol.grasp_check_distance)
          check(out.path_length + s * leg);
      }
      if (!ok) break;
      out.path_length += leg;
      X_WR_from = X_WR_to;
      q_from = q_to;
    }
    if (ok && !checked) check(out.path_length);  // a path shorter than the check distance
    for (int i = 1; ok && i <= settle_steps; ++i) ok = step();
    if (!ok) {
      fail_simulation("following the post-grasp motion");
      return result;
    }
    const mjtNum* o = d->qpos + L.object_qpos;
    if (slide_axis != nullptr) {
      out.X_WO_end.translation() =
          o[0] * Eigen::Vector3d(slide_axis[0], slide_axis[1], slide_axis[2]);
    } else {
      out.X_WO_end.translation() = Eigen::Vector3d(o[0], o[1], o[2]);
      out.X_WO_end.linear() =
          Eigen::Quaterniond(o[3], o[4], o[5], o[6]).normalized().toRotationMatrix();
    }
    out.contact_at_end = HandObjectContacts(m, d, L) > 0;
    out.fingers_at_end = FingersInContact(m, d, L);
    out.duration = d->time - t_start;
    result.verdict = out.grasp_held ? GraspVerdict::kHeld : GraspVerdict::kFailed;
    if (!out.grasp_held) result.failed_phase = phase;
    result.outcome = out.grasp_held ? "held"
                                    : (extremes.translation > protocol.max_translation ||
                                               extremes.rotation > max_rotation
                                           ? "moved"
                                           : "dropped");
    result.reason = out.grasp_reason;
    result.postgrasp = std::move(out);
    result.sim_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
    return result;
  }
  SimulationState squeezed(m);
  squeezed.Save(d);

  result.verdict = GraspVerdict::kHeld;
  result.outcome = "held";
  const std::vector<Eigen::Vector3d> directions =
      lift_shake ? std::vector<Eigen::Vector3d>{{0, 0, -1}}
                 : std::vector<Eigen::Vector3d>(std::begin(kDirections), std::end(kDirections));
  for (const Eigen::Vector3d& direction : directions) {
    squeezed.Restore(d);
    phase = lift_shake ? "lift-shake" : PullName(direction);
    DirectionOutcome out;
    out.direction = direction;
    Extremes extremes = squeeze;
    for (int k = 0; k < 3; ++k) force[k] = mass * protocol.pull_acceleration * direction[k];
    int slow_steps = 0;
    for (int i = 1; ok && i <= test_steps; ++i) {
      if (lift_shake) {
        Eigen::Isometry3d X_WR = X_WR_test;
        X_WR.translation() += hand_offset(i * dt);
        set_mocap(X_WR, X_WR, 0);
      }
      ok = step();
      if (!ok) break;
      const PoseVector now = object_pose();
      if (check_every == 0 || i % check_every == 0 || i == test_steps)
        extremes.Add(result.reference, now);
      // Decided failed: past the bound the rule judges (the extremes only grow).
      if (rule.pose &&
          (extremes.translation > protocol.max_translation || extremes.rotation > max_rotation))
        break;
      if (!protocol.stop_when_decided) continue;
      const auto [translation, rotation] = MotionBetween(pull_start, now);
      // Pulled on with nothing to stop it, an object this far out is gone.
      if (translation > 2 * protocol.max_translation) break;
      const double* v = d->qvel + L.object_dof;
      const bool slow = Eigen::Vector3d(v[0], v[1], v[2]).norm() < protocol.settled_speed &&
                        Eigen::Vector3d(v[3], v[4], v[5]).norm() < protocol.settled_speed / 0.05;
      slow_steps = slow ? slow_steps + 1 : 0;
      // Decided held: at rest near where the pull began, touching. A moving
      // hand decides nothing before its motion ends.
      const bool out_of_tolerance =
          translation > protocol.max_translation || rotation > max_rotation;
      if (!lift_shake && slow_steps >= settled_steps && !out_of_tolerance &&
          HandObjectContacts(m, d, L) > 0)
        break;
    }
    out.duration = d->time;
    if (!ok) {
      fail_simulation(fmt::format("pulling along ({:g}, {:g}, {:g})", direction.x(), direction.y(),
                                  direction.z()));
      return result;
    }
    out.end = object_pose();
    if (check_every > 0) extremes.Add(result.reference, out.end);  // an early stop's last state
    std::tie(out.translation, out.rotation) = MotionBetween(result.reference, out.end);
    out.max_translation = extremes.translation;
    out.max_rotation = extremes.rotation;
    out.farthest = extremes.farthest;
    out.most_turned = extremes.most_turned;
    std::map<std::string, int> links;
    out.contact_at_end = HandObjectContacts(m, d, L, &links) > 0;
    for (const auto& [link, count] : links) out.links_at_end.push_back(link);
    out.fingers_at_end = FingersInContact(m, d, L);
    const bool in_bound =
        out.max_translation <= protocol.max_translation && out.max_rotation <= max_rotation;
    out.held = (!rule.contact || out.contact_at_end) && (!rule.pose || in_bound) &&
               (!rule.fingers || out.fingers_at_end >= protocol.min_fingers);
    result.directions.push_back(out);
    if (!out.held) {
      result.verdict = GraspVerdict::kFailed;
      result.failed_phase = phase;
      result.outcome = !out.contact_at_end      ? "dropped"
                       : rule.pose && !in_bound ? "moved"
                                                : "slipped";
      const std::string test = lift_shake
                                   ? std::string("lifted and shaken")
                                   : fmt::format("pulled along ({:g}, {:g}, {:g})", direction.x(),
                                                 direction.y(), direction.z());
      result.reason = fmt::format(
          "{}: the object moved up to {:.1f} mm and turned up to {:.1f}° relative to the {} "
          "(bound {:g} mm, {:g}°){}",
          test, 1e3 * out.max_translation, out.max_rotation * 180 / M_PI,
          world_frame ? "world" : "hand", 1e3 * protocol.max_translation, protocol.max_rotation_deg,
          !out.contact_at_end ? " and lost contact"
          : rule.fingers ? fmt::format(", {} of {} fingers touching at the end", out.fingers_at_end,
                                       protocol.min_fingers)
                         : "");
      break;
    }
  }
  result.sim_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (result.verdict == GraspVerdict::kHeld)
    result.reason =
        lift_shake ? "held through the lift and the shake" : "held in all six directions";
  return result;
}

std::pair<double, double> MotionBetween(const PoseVector& a, const PoseVector& b) {
  const Eigen::Quaterniond qa(a[3], a[4], a[5], a[6]), qb(b[3], b[4], b[5], b[6]);
  return {(Eigen::Vector3d(b[0], b[1], b[2]) - Eigen::Vector3d(a[0], a[1], a[2])).norm(),
          qa.angularDistance(qb)};
}

}  // namespace gd::metrics

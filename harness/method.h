#pragma once

// The method interface: what a grasping method sees of a trial and what it
// returns. Each method is one file under harness/methods/, registered by name
// (harness/registry.h); the runner knows none of them.
//
// Frames: W is the benchmark's world, in which the object rests at the
// identity, so W is also the object frame O of its meshes, clouds, grasp
// records and candidates; R is the hand's root body; T is TaskGrasp's gripper
// frame (+x approach, +y closing). Units: metres, radians.

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "assets/dexgraspnet.h"
#include "assets/hand_model.h"
#include "assets/mesh.h"
#include "assets/object_task.h"
#include "assets/observation.h"
#include "assets/scene.h"
#include "benchmarks/mini/mini_suite.h"
#include "harness/run_cache.h"

namespace YAML {
class Emitter;
}  // namespace YAML

namespace gd::harness {

// What a method's trials are.
enum class UnitKind {
  kTask,         // one trial per (object, task): the method plans for the task
  kStoredGrasp,  // one trial per grasp record the benchmark stores (a dataset's own grasps)
};

// What a method needs of a benchmark beyond its units, as bit flags; a
// benchmark kind declares which it can give (harness/registry.h), and the
// suite reader refuses a pairing that cannot run.
enum MethodInputFlag : unsigned {
  kCandidateGrasps = 1u << 0,  // annotated grasp candidates to choose from (TaskGrasp)
  kOracleObject = 1u << 1,     // ground truth: the object's mesh with a part label per piece
  kObservation = 1u << 2,      // an RGB-D view of the object before the trial (observation.h)
};

// "annotated grasp candidates, a part-labelled object mesh (oracle)".
std::string DescribeInputs(unsigned flags);

struct MethodNeeds {
  UnitKind units = UnitKind::kTask;
  unsigned inputs = 0;  // MethodInputFlag bits
};

// The object as the synthetic demonstrator builds its scenes: a model in the
// mini suite's form (pieces, part labels, tasks, category) in its own frame
// M, placed at p_WM. Ground truth: it stands in for the video model's view of
// the object, and only the synthetic generator reads it.
struct DemoModel {
  benchmarks::MiniObject object;
  Eigen::Vector3d p_WM = Eigen::Vector3d::Zero();
  // A manipulation task's motion of the object after the grasp
  // (ManipulationTask::motion_W); empty: the demonstrator's lift.
  std::vector<Eigen::Vector3d> motion_W;
  // What the demonstrated hand keeps out of: the scene's fixtures and a slab
  // under its table, in W.
  std::vector<assets::TriangleMesh> obstacles_W;
};

// A grasp the benchmark stores (a dataset's own, another method's output),
// in this trial's hand's terms: frame W, joints in HandModel::joints order.
struct StoredGrasp {
  std::optional<assets::HandState> pregrasp;
  assets::HandState grasp;
  std::optional<assets::HandState> squeeze;
  std::string invalid_reason;  // non-empty: the record cannot be used (a NaN, a missing key)
};

// What a method may see of one trial. Ground truth sits only in `oracle`.
struct MethodInput {
  const assets::HandModel* hand = nullptr;
  std::string hand_name;                   // the suite's name for it (tables, imported files)
  std::string object;                      // the benchmark's object id
  std::string object_category;             // what it is ("mug"), as a VLM would name it
  std::optional<assets::ObjectTask> task;  // task units: the task, its instruction and part
  // Stored-grasp units: the benchmark's record of this trial's grasp.
  const StoredGrasp* stored_grasp = nullptr;
  // The benchmark's annotated candidates by id (X_WT), when it has them; their
  // labels stay on the benchmark's side.
  const std::map<int, Eigen::Isometry3d>* candidates_X_WT = nullptr;
  // The table the object rests on, z = support_z in W (a robot sees it);
  // nullopt where there is none.
  std::optional<double> support_z;
  // What the robot's camera sees before it acts (frame C, X_WC), for methods
  // that declare kObservation; its mask is the perception it names.
  const assets::Observation* observation = nullptr;
  // The object's scale in this unit (DexGraspNet's records carry one; 1 for
  // objects in their own units): its size, which a robot sees.
  double object_scale = 1;
  int seed_index = 0;  // which of the suite's `seeds`
  uint64_t seed = 0;   // derived from the trial id: the trial's randomness

  // Ground truth, for methods that declare kOracleObject (their variant or
  // name says oracle) and for the synthetic demonstrator. Null when the
  // object has none (no mesh, no part labels).
  struct Oracle {
    const std::vector<assets::TriangleMesh>* pieces_W = nullptr;  // at the trial's scale
    const std::vector<std::string>* piece_labels = nullptr;       // one per piece
    const DemoModel* demo_model = nullptr;
  } oracle;
};

// What the runner lends a method for a run: a cache shared by every trial
// and thread (a demonstration reused across hands), and a folder where
// provider results are cached across runs.
struct MethodServices {
  RunCache* cache = nullptr;
  std::filesystem::path provider_cache;
};

// A grasp plan in the world frame W.
struct GraspPlan {
  // Where the approach starts; nullopt: the protocol's own (the grasp opened
  // by its pregrasp_open_fraction). Benchmarks whose candidates come without
  // an approach (TaskGrasp) close every plan at its grasp instead.
  std::optional<assets::HandState> pregrasp;
  // The root pose X_WR and joints in HandModel::joints order (coupled joints
  // included). Empty joints: the hand closes at the pose until it touches
  // the object (a parallel jaw's pose-only grasp).
  assets::HandState grasp;
  // The plan's own squeeze (DexGraspBench's squeeze_qpos); nullopt: the
  // protocol's, which pushes the near-contact links into the object.
  std::optional<assets::HandState> squeeze;
  // After the grasp, a manipulation's waypoints in W (root pose and joints;
  // empty joints: the grasp's), which the "postgrasp" protocol follows.
  std::vector<assets::HandState> postgrasp;
  // >= 0: the plan is this one of the benchmark's candidates (no matching needed).
  int candidate_id = -1;
};

// A plan, or why there is none (a typed failure: the trial records it as
// its outcome and reason, and the run goes on).
struct MethodResult {
  std::optional<GraspPlan> plan;
  std::string failure_outcome;  // "invalid_input", "provider_failed", "no_plan", ...
  std::string failure_reason;
  std::string demos;  // the `demos` column (the demonstrations' profile or generator), "" if none
  std::map<std::string, double> timings;                              // s, per stage
  nlohmann::ordered_json details = nlohmann::ordered_json::object();  // the method's diagnostics

  static MethodResult Failure(std::string outcome, std::string reason) {
    MethodResult result;
    result.failure_outcome = std::move(outcome);
    result.failure_reason = std::move(reason);
    return result;
  }
};

// A configured method (its suite keys already read). Plan is called from
// several threads at once: it must not change the object.
class Method {
 public:
  virtual ~Method() = default;
  virtual MethodNeeds Needs() const = 0;
  virtual MethodResult Plan(const MethodInput& input, MethodServices& services) const = 0;

  // The variant's name when the suite gives none.
  virtual std::string DefaultVariant() const { return "full"; }
  // Configuration that changes results without changing the variant's name,
  // appended to each trial's identity (so to its id).
  virtual std::string TrialIdentity() const { return ""; }
  // Its own keys, as config.resolved.yaml shows them (inside the method's mapping).
  virtual void EmitConfig(YAML::Emitter& out) const;
};

}  // namespace gd::harness

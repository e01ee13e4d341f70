// The `imported` method: another method's grasps, read from a file in our
// JSONL (assets/imported_grasps.h, docs/imported.md) and evaluated by the
// suite's protocol like any other row. It sees nothing of the trial but its
// (object, task, hand, seed): the file was made elsewhere.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "assets/error.h"
#include "assets/imported_grasps.h"
#include "assets/taskgrasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

class ImportedMethod : public Method {
 public:
  explicit ImportedMethod(std::filesystem::path file)
      : file_(std::move(file)),
        grasps_(assets::ReadImportedGrasps(file_)),
        hash_(FileHash(file_)) {}

  MethodNeeds Needs() const override { return {UnitKind::kTask, 0}; }

  MethodResult Plan(const MethodInput& input, MethodServices&) const override {
    const std::string task = input.task ? input.task->task : "";
    // A line names the hand as the suite does, or by its model's name.
    const assets::ImportedGrasp* grasp = assets::FindImportedGrasp(
        grasps_, input.object, task, input.hand_name, input.seed_index, input.object_scale);
    if (!grasp)
      grasp = assets::FindImportedGrasp(grasps_, input.object, task, input.hand->name,
                                        input.seed_index, input.object_scale);
    if (!grasp) {
      return MethodResult::Failure(
          "no_plan", fmt::format("{} has no grasp for object '{}', task '{}', hand '{}'",
                                 file_.string(), input.object, task, input.hand_name));
    }
    GraspPlan plan;
    if (grasp->grasp_id) {
      const auto* candidates = input.candidates_X_WT;
      if (!candidates || !candidates->count(*grasp->grasp_id))
        return MethodResult::Failure(
            "invalid_input",
            fmt::format("{}: line {}: object '{}' has no candidate grasp_id {}", file_.string(),
                        grasp->line, input.object, *grasp->grasp_id));
      // The candidate's gripper frame T as the hand's root R: X_WR = X_WT X_TG X_GR.
      plan.grasp.X_WR =
          candidates->at(*grasp->grasp_id) * assets::X_TG() * input.hand->X_RG.inverse();
      plan.candidate_id = *grasp->grasp_id;
    } else {
      plan.grasp.X_WR = grasp->X_OR;  // W is the object frame O (harness/method.h)
    }
    try {
      // No joints: a pose-only grasp, closed at the pose (GraspPlan).
      // Joints by the hand's names or DexGraspNet's (`robot0:FFJ3`), which
      // every Shadow format uses.
      if (!grasp->joints.empty())
        plan.grasp.q = input.hand->JointsFromNamed(grasp->joints, "dexgraspnet");
    } catch (const InputError& e) {
      return MethodResult::Failure(
          "invalid_input", fmt::format("{}: line {}: {}", file_.string(), grasp->line, e.what()));
    }
    MethodResult result;
    result.plan = plan;
    result.details["imported"] = {{"file", file_.filename().string()}, {"line", grasp->line}};
    return result;
  }

  // The file's name tells rows of several imports apart.
  std::string DefaultVariant() const override { return file_.stem().string(); }
  std::string TrialIdentity() const override { return "imported:" + hash_; }
  void EmitConfig(YAML::Emitter& out) const override {
    out << YAML::Key << "file" << YAML::Value << file_.string();
    out << YAML::Key << "file_hash" << YAML::Value << hash_;
  }

 private:
  std::filesystem::path file_;
  std::vector<assets::ImportedGrasp> grasps_;
  std::string hash_;
};

const bool kRegistered = RegisterMethodKind(
    {"imported",
     "another method's grasps from a JSONL file (`file`; docs/imported.md), evaluated as a row",
     {"file"},
     [](const SuiteNode& entry) {
       if (!entry.Has("file")) entry.Fail("file", "missing: expected the path of a JSONL file");
       return std::make_shared<const ImportedMethod>(entry.Path("file"));
     }});

}  // namespace
}  // namespace gd::harness

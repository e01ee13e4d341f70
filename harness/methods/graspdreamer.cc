#include "harness/methods/graspdreamer.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "assets/error.h"
#include "assets/io.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/demo_generation.h"
#include "harness/methods/graspdreamer_demo.h"
#include "harness/registry.h"
#include "retarget/affordance.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

DemoSource ParseDemoSource(const SuiteNode& entry) {
  const std::string text = entry.Get<std::string>("demos", "a demo source");
  DemoSource demos;
  const size_t colon = text.find(':');
  const std::string kind = colon == std::string::npos ? "folder" : text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? text : text.substr(colon + 1);
  if (kind == "synthetic") {
    const std::vector<std::string> profiles = benchmarks::synthetic::CorruptionProfileNames();
    if (std::find(profiles.begin(), profiles.end(), rest) == profiles.end()) {
      entry.Fail("demos", fmt::format("synthetic profile '{}': expected one of {}", rest,
                                      fmt::join(profiles, ", ")));
    }
    demos.profile = rest;
  } else if (kind == "folder" || kind == "providers") {
    if (rest.empty()) entry.Fail("demos", fmt::format("expected {}:<path>", kind));
    const fs::path path(rest);
    demos.path = path.is_absolute() ? path : (entry.base_dir() / path).lexically_normal();
    // Checked now: a missing folder or a broken providers file would fail every trial.
    std::error_code ec;
    if (kind == "folder" && !fs::is_directory(demos.path, ec))
      entry.Fail("demos", fmt::format("{}: no such folder", demos.path.string()));
    if (kind == "providers") {
      try {
        ReadDemoGenerationSpec(demos.path);
      } catch (const InputError& e) {
        entry.Fail("demos", e.what());
      }
    }
  } else {
    entry.Fail(
        "demos",
        fmt::format(
            "expected synthetic:<profile>, folder:<dir> or providers:<file.yaml>, found '{}'",
            text));
  }
  demos.kind = kind;
  return demos;
}

PipelineSwitches ParsePipeline(const SuiteNode& p) {
  assets::CheckYamlKeys(p.node(),
                        {"hand_opt", "taxonomy", "contact", "object_geometry", "part_source",
                         "part_segmenter", "taxonomy_rules", "grasp_type_provider", "registration"},
                        p.source(), p.where());
  PipelineSwitches switches;
  if (p.Has("hand_opt")) switches.hand_opt = p.Get<bool>("hand_opt", "true or false");
  if (p.Has("taxonomy")) switches.taxonomy = p.Get<bool>("taxonomy", "true or false");
  if (p.Has("contact")) switches.contact = p.Get<bool>("contact", "true or false");
  auto one_of = [&](const char* key, std::string& value, std::vector<std::string> names) {
    if (!p.Has(key)) return;
    value = p.Get<std::string>(key, "a name");
    if (std::find(names.begin(), names.end(), value) == names.end())
      p.Fail(key, fmt::format("expected one of {}, found '{}'", fmt::join(names, ", "), value));
  };
  one_of("object_geometry", switches.object_geometry, {"observation", "mesh"});
  one_of("part_source", switches.part_source, {"demo", "provider", "oracle"});
  one_of("registration", switches.registration, {"observation", "object_poses"});
  if (p.Has("part_segmenter")) {
    switches.part_segmenter =
        ParseProviderSpec(p.node()["part_segmenter"], p.source(), p.Key("part_segmenter"));
  }
  if ((switches.part_source == "provider") != switches.part_segmenter.has_value()) {
    p.Fail(switches.part_segmenter ? "part_segmenter" : "part_source",
           switches.part_segmenter ? "a part segmenter is given but part_source is not provider"
                                   : "part_source: provider needs part_segmenter: {command: ...}");
  }
  if (switches.part_source == "provider" && switches.object_geometry == "mesh")
    p.Fail("part_source", "provider labels the observed pieces: needs object_geometry observation");
  if (p.Has("taxonomy_rules")) {
    switches.taxonomy_rules = p.Path("taxonomy_rules");
    try {
      retarget::ParseTaxonomyTable(assets::ReadFileBytes(switches.taxonomy_rules),
                                   switches.taxonomy_rules.string());
    } catch (const InputError& e) {
      p.Fail("taxonomy_rules", e.what());
    }
  }
  if (p.Has("grasp_type_provider")) {
    switches.grasp_type_provider = ParseProviderSpec(p.node()["grasp_type_provider"], p.source(),
                                                     p.Key("grasp_type_provider"));
  }
  return switches;
}

std::shared_ptr<const Method> Make(const SuiteNode& entry) {
  DemoSource demos;
  PipelineSwitches pipeline;
  if (entry.Has("demos")) demos = ParseDemoSource(entry);
  if (entry.Has("demo_strength")) demos.strength = entry.GetNumberIn("demo_strength", 0.0, 10.0);
  if (entry.Has("pipeline")) pipeline = ParsePipeline(entry.Child("pipeline"));
  return std::make_shared<GraspDreamerMethod>(std::move(demos), std::move(pipeline));
}

const bool kRegistered =
    RegisterMethodKind({"graspdreamer",
                        "the seed paper's pipeline on a human demonstration per (object, task)",
                        {"demos", "demo_strength", "pipeline"},
                        Make});

}  // namespace

std::string DemoSource::Label() const {
  return kind == "synthetic" ? profile : path.filename().string();
}

std::string DemoSource::Text() const {
  return kind == "synthetic" ? "synthetic:" + profile : kind + ":" + path.string();
}

std::string PipelineSwitches::VariantName() const {
  std::vector<std::string> off;
  if (!hand_opt) off.push_back("hand_opt=off");
  if (!taxonomy) off.push_back("taxonomy=off");
  if (!contact) off.push_back("contact=off");
  if (object_geometry != "observation") off.push_back("object_geometry=" + object_geometry);
  if (part_source != "demo") off.push_back("part_source=" + part_source);
  if (registration != "observation")
    off.push_back("registration=" + registration + "+oracle_scene_pose");
  return off.empty() ? "full" : fmt::format("{}", fmt::join(off, ","));
}

// kOracleObject: the synthetic demonstrator renders the object's model, and
// the oracle variants read its mesh and parts; the pipeline itself sees the
// observation only.
MethodNeeds GraspDreamerMethod::Needs() const {
  return {UnitKind::kTask, kObservation | kOracleObject};
}

std::string GraspDreamerMethod::TrialIdentity() const {
  return fmt::format("|demos={}|strength={:.17g}", demos_.Text(), demos_.strength);
}

void GraspDreamerMethod::EmitConfig(YAML::Emitter& out) const {
  out << YAML::Key << "demos" << YAML::Value << demos_.Text() << YAML::Key << "demo_strength"
      << YAML::Value << demos_.strength << YAML::Key << "pipeline" << YAML::Value << YAML::BeginMap
      << YAML::Key << "hand_opt" << YAML::Value << pipeline_.hand_opt << YAML::Key << "taxonomy"
      << YAML::Value << pipeline_.taxonomy << YAML::Key << "contact" << YAML::Value
      << pipeline_.contact << YAML::Key << "object_geometry" << YAML::Value
      << pipeline_.object_geometry << YAML::Key << "part_source" << YAML::Value
      << pipeline_.part_source;
  if (pipeline_.registration != "observation")
    out << YAML::Key << "registration" << YAML::Value << pipeline_.registration;
  auto emit_provider = [&](const char* key, const ProviderSpec& provider) {
    out << YAML::Key << key << YAML::Value;
    EmitProviderSpec(out, provider);
  };
  if (pipeline_.part_segmenter) emit_provider("part_segmenter", *pipeline_.part_segmenter);
  if (!pipeline_.taxonomy_rules.empty())
    out << YAML::Key << "taxonomy_rules" << YAML::Value << pipeline_.taxonomy_rules.string();
  if (pipeline_.grasp_type_provider)
    emit_provider("grasp_type_provider", *pipeline_.grasp_type_provider);
  out << YAML::EndMap;
}

// The demonstration of the trial's (object, task), the human motion
// extracted from it and registered to the trial's observation (stages 1-2,
// shared by every hand and cached for the run), then stages 3-5 for this
// hand, planned in W through the camera's calibration X_WC.
MethodResult GraspDreamerMethod::Plan(const MethodInput& input, MethodServices& services) const {
  if (!input.task || input.oracle.piece_labels == nullptr || input.oracle.demo_model == nullptr ||
      input.observation == nullptr) {
    return MethodResult::Failure(
        "missing_input", fmt::format("object '{}': graspdreamer needs an observation, the task "
                                     "'{}' and a part-labelled model for its demonstrator",
                                     input.object, input.task ? input.task->task : ""));
  }
  const DemoModel& model = *input.oracle.demo_model;
  const assets::ObjectTask& task = *input.task;
  const fs::path provider_cache = services.provider_cache;
  // Keyed by the observation too: a synthetic video starts from its image.
  const std::string demo_key =
      fmt::format("{}|{:.17g}|{}|{}|{}|{}", demos_.Text(), demos_.strength, model.object.code,
                  task.task, input.seed_index, fmt::ptr(input.observation));
  const auto& demo = services.cache->Get<std::shared_ptr<const GraspDreamerDemo>>(demo_key, [&] {
    return LoadGraspDreamerDemo(demos_, model, task, input.seed_index, *input.observation,
                                provider_cache);
  });
  retarget::PipelineInput pipeline_input = demo->input;
  pipeline_input.observation = input.observation;
  pipeline_input.support_z = input.support_z;
  // The benchmark's object rests at W's identity: the oracle the variant names.
  if (pipeline_.registration == "object_poses") pipeline_input.X_WO = Eigen::Isometry3d::Identity();
  const retarget::HumanMotion& motion = services.cache->Get<retarget::HumanMotion>(
      fmt::format("{}|{}|{}", demo_key, pipeline_.hand_opt, pipeline_.registration),
      [&] { return retarget::ExtractHumanMotion(PipelineOptionsOf(pipeline_), pipeline_input); });

  MethodResult result;
  result.demos = demo->label;
  if (!pipeline_.taxonomy_rules.empty()) {
    pipeline_input.taxonomy =
        &services.cache->Get<retarget::TaxonomyTable>(pipeline_.taxonomy_rules.string(), [&] {
          return retarget::ParseTaxonomyTable(assets::ReadFileBytes(pipeline_.taxonomy_rules),
                                              pipeline_.taxonomy_rules.string());
        });
  }
  if (pipeline_.grasp_type_provider)
    pipeline_input.grasp_type =
        AskGraspTypeProvider(*pipeline_.grasp_type_provider, *demo, provider_cache);
  if (pipeline_.part_segmenter)
    pipeline_input.part_masks =
        AskPartSegmenter(*pipeline_.part_segmenter, *input.observation, *demo, provider_cache);
  // Ground truth reaches the pipeline only for the variants named after it.
  std::optional<retarget::PipelineOracle> oracle;
  if (pipeline_.object_geometry == "mesh" || pipeline_.part_source == "oracle") {
    if (input.oracle.pieces_W == nullptr)
      return MethodResult::Failure(
          "missing_input",
          fmt::format("object '{}' has no mesh for the oracle variant", input.object));
    oracle = retarget::PipelineOracle{*input.oracle.pieces_W, *input.oracle.piece_labels};
  }
  const retarget::PipelineResult plan =
      retarget::RetargetHumanMotion(PipelineOptionsOf(pipeline_), *input.hand, pipeline_input,
                                    motion, oracle ? &*oracle : nullptr);
  std::vector<retarget::StageReport> stages = motion.stages;
  stages.insert(stages.end(), plan.stages.begin(), plan.stages.end());
  for (const retarget::StageReport& stage : stages) result.timings[stage.name] = stage.seconds;
  result.details["demo"] = demo->source;
  result.details["grasp_type"] = retarget::Info(plan.grasp_type).name;
  result.details["grasp_type_source"] = plan.grasp_type_source;
  result.details["finger_mapping"] = plan.mapping.fingertip;
  result.details["stages"] = StagesJson(stages);
  GraspPlan grasp;
  grasp.grasp.X_WR = plan.grasp.X_WR;
  grasp.grasp.q = plan.grasp.q;  // empty for a jaw: it closes at the pose
  for (const retarget::PlanStep& step : plan.postgrasp)
    grasp.postgrasp.push_back({step.X_WR, step.q});
  result.plan = grasp;
  return result;
}

}  // namespace gd::harness

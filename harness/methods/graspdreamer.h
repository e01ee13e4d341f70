#pragma once

// The `graspdreamer` method: the seed paper's pipeline (retarget/pipeline.h)
// on a human demonstration per (object, task). Suite keys: `demos`,
// `demo_strength`, `pipeline` (docs/methods.md).

#include <filesystem>
#include <optional>
#include <string>

#include "harness/method.h"
#include "harness/provider.h"

namespace gd::harness {

// Where the demonstrations come from (`demos:`).
struct DemoSource {
  // "synthetic:<profile>": the synthetic generator (benchmarks/synthetic/)
  // with a corruption profile of strength `strength`; "folder:<dir>" (or a
  // bare path): bundles at <dir>/<object>/<task>/ (demo.json, one generator's
  // output); "providers:<file.yaml>": generated fresh by the providers of a
  // demo-generation file (harness/demo_generation.h), cached under
  // <out>/cache/providers.
  std::string kind = "synthetic";
  std::string profile = "clean";
  double strength = 1.0;
  std::filesystem::path path;

  // The `demos` column: the profile, or the folder's or file's name (a
  // folder's trials record their bundles' generator instead).
  std::string Label() const;
  std::string Text() const;  // as written in the suite
};

// The seed paper's ablation switches (retarget/pipeline.h).
struct PipelineSwitches {
  bool hand_opt = true, taxonomy = true, contact = true;
  // retarget::PipelineOptions' fields of the same names; "mesh" and "oracle"
  // are oracle variants, named so; part_source "provider" needs part_segmenter.
  std::string object_geometry = "observation", part_source = "demo";
  // retarget::PipelineOptions::registration_source. "object_poses" also takes
  // the scene's object pose from the benchmark (W = O), which a robot would
  // estimate: an oracle, so the variant says "registration=object_poses+oracle_scene_pose".
  std::string registration = "observation";
  std::optional<ProviderSpec> part_segmenter;  // AskPartSegmenter
  std::filesystem::path taxonomy_rules;        // empty: the built-in table
  // A VLM that decides the grasp type instead of the rules: its request is
  // {"task", "object", "part", "instruction", "types": [...]}, and it writes
  // {out}/grasp_type.json {"type": "<one of types>"}.
  std::optional<ProviderSpec> grasp_type_provider;
  // "full", or what differs from it: "hand_opt=off", "hand_opt=off,contact=off",
  // "object_geometry=mesh,part_source=oracle".
  std::string VariantName() const;
};

class GraspDreamerMethod : public Method {
 public:
  GraspDreamerMethod(DemoSource demos, PipelineSwitches pipeline)
      : demos_(std::move(demos)), pipeline_(std::move(pipeline)) {}

  const DemoSource& demos() const { return demos_; }
  const PipelineSwitches& pipeline() const { return pipeline_; }

  MethodNeeds Needs() const override;
  MethodResult Plan(const MethodInput& input, MethodServices& services) const override;
  std::string DefaultVariant() const override { return pipeline_.VariantName(); }
  std::string TrialIdentity() const override;
  void EmitConfig(YAML::Emitter& out) const override;

 private:
  DemoSource demos_;
  PipelineSwitches pipeline_;
};

}  // namespace gd::harness

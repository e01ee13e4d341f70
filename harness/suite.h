#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/hand_model.h"
#include "harness/provider.h"
#include "harness/trial_render.h"  // RenderSpec
#include "metrics/success_protocol.h"

namespace gd::harness {

// Where trials come from.
struct BenchmarkSpec {
  // "dexgraspnet": a DexGraspNet tree at `root`, one trial per grasp record;
  // "mini": the embedded mini suite (generated, no files needed), one trial
  // per (object, task);
  // "taskgrasp": a TaskGrasp tree at `root`, one trial per (object, task)
  // sample of the fold named by `split` ("t/0", "o/0", ...: GraspMolmo's eval
  // set, harness/taskgrasp_trials.h);
  // "mini-taskgrasp": the same on the mini suite's TaskGrasp-layout tree,
  // which the run writes under <out>/inputs/mini-taskgrasp.
  std::string name;
  std::filesystem::path
      root;           // dexgraspnet, taskgrasp; relative paths are relative to the suite file
  std::string split;  // a label for tables ("sample", "mini", ...); taskgrasp: the fold
  std::vector<std::string> objects;  // object codes to use; empty = all
  int grasps_per_object = 0;         // > 0: an evenly spaced subset of each object's records
  std::vector<std::string> hands;    // names of the suite's hands to run here; empty = all
  // The success protocol for this benchmark's trials; unset: the suite's.
  std::optional<metrics::SuccessProtocol> protocol;

  bool IsTaskGrasp() const { return name == "taskgrasp" || name == "mini-taskgrasp"; }
};

struct HandSpec {
  std::string name;    // as shown in tables; defaults to the source's name
  std::string source;  // a built-in name or a URDF/MJCF path
  assets::HandLoadOptions load;
  // Control gains override the hand's own (its sidecar or our defaults) when set (>= 0).
  double kp = -1, kv = -1, force_limit = -1;
};

// Where the graspdreamer method's human demonstrations come from (`demos:`).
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
  std::filesystem::path taxonomy_rules;  // empty: the built-in table
  // A VLM that decides the grasp type instead of the rules: its request is
  // {"task", "object", "part", "instruction", "types": [...]}, and it writes
  // {out}/grasp_type.json {"type": "<one of types>"}.
  std::optional<ProviderSpec> grasp_type_provider;
  // "full", or the switches that are off: "hand_opt=off", "hand_opt=off,contact=off".
  std::string VariantName() const;
};

struct MethodSpec {
  // "dataset": the benchmark's own grasps; "heuristic-palm-facing": see
  // harness/heuristic_grasp.h (objects with part-labelled meshes);
  // "random-candidate": one of a TaskGrasp object's annotated candidates,
  // uniformly at random from the trial's seed (the chance baseline);
  // "graspdreamer": the seed paper's pipeline (retarget/pipeline.h) on a
  // demonstration per (object, task) of the mini suite.
  std::string name;
  std::string variant = "full";  // graspdreamer: PipelineSwitches::VariantName() unless set
  double palm_backoff =
      0;             // m: move the grasp's root back along the hand's approach (a perturbation)
  DemoSource demos;  // graspdreamer
  PipelineSwitches pipeline;  // graspdreamer
};

inline constexpr char kGraspDreamerMethod[] = "graspdreamer";

// A suite: what to run, fully resolved. Built from YAML (see benchmarks/*.yaml)
// plus key=value overrides of any key by its dotted path (list items by index:
// `hands.0.kp=10`, `protocol.test_time=1`).
struct Suite {
  std::string name;
  std::filesystem::path source;  // the suite file, or "(command line)"
  std::vector<BenchmarkSpec> benchmarks;
  std::vector<HandSpec> hands;
  std::vector<MethodSpec> methods;
  int seeds = 1;
  metrics::SuccessProtocol protocol;
  RenderSpec render;  // `render:`, views of each trial (harness/trial_render.h)

  // The protocol that trials of benchmark `index` run under.
  const metrics::SuccessProtocol& ProtocolOf(int index) const {
    return benchmarks[index].protocol ? *benchmarks[index].protocol : protocol;
  }
};

// Reads a suite file and applies overrides ("key.path=value"). Throws
// gd::InputError naming the file and key for unknown keys, wrong types and
// malformed overrides.
Suite LoadSuite(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

// The same from YAML text; relative paths resolve against `base_dir`.
Suite ParseSuite(const std::string& yaml, const std::string& source_name,
                 const std::filesystem::path& base_dir,
                 const std::vector<std::string>& overrides = {});

// The suite with every default filled in, as YAML (config.resolved.yaml
// without the provenance block), and its hash: what must match to resume or
// merge runs.
std::string ResolvedYaml(const Suite& suite);
std::string ConfigHash(const Suite& suite);

// A 64-bit FNV-1a hash as 16 hex digits: stable across runs and platforms.
std::string StableHash(const std::string& text);

}  // namespace gd::harness

#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "assets/hand_model.h"
#include "harness/observation.h"
#include "harness/trial_render.h"  // RenderSpec
#include "metrics/success_protocol.h"

namespace gd::harness {

class Method;

// Where trials come from: a benchmark kind (harness/registry.h) and the keys
// every kind shares.
struct BenchmarkSpec {
  // A registered kind (BenchmarkKindNames(): dexgraspnet, mini, taskgrasp,
  // mini-taskgrasp, ...; see docs/benchmarks.md).
  std::string name;
  std::filesystem::path
      root;           // the kind's tree on disk; relative paths are relative to the suite file
  std::string split;  // a label for tables ("sample", "mini", ...); taskgrasp: the fold
  // Annotations kept apart from the tree (dexgraspnet: <dir>/<code>/parts.json
  // and tasks.json); relative to the suite file. Empty: none.
  std::filesystem::path annotations;
  std::vector<std::string> objects;  // object codes to use; empty = all
  int grasps_per_object = 0;         // > 0: an evenly spaced subset of each object's records
  std::vector<std::string> hands;    // names of the suite's hands to run here; empty = all
  // Names of the suite's methods to run here; empty = every method that can
  // run on this kind (the others are listed in Suite::notes).
  std::vector<std::string> methods;
  // The success protocol for this benchmark's trials; unset: the suite's.
  std::optional<metrics::SuccessProtocol> protocol;
};

struct HandSpec {
  std::string name;    // as shown in tables; defaults to the source's name
  std::string source;  // a built-in name or a URDF/MJCF path
  assets::HandLoadOptions load;
  // Control gains override the hand's own (its sidecar or our defaults) when set (>= 0).
  double kp = -1, kv = -1, force_limit = -1;
};

struct MethodSpec {
  std::string name;              // a registered method (MethodKindNames(); see docs/methods.md)
  std::string variant = "full";  // the method's DefaultVariant() unless set
  double palm_backoff =
      0;  // m: move the grasp's root back along the hand's approach (a perturbation)
  std::shared_ptr<const Method> method;  // configured from the method's own keys
};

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
  RenderSpec render;               // `render:`, views of each trial (harness/trial_render.h)
  ObservationOptions observation;  // `observation:`, what methods that need one see
  // `categories:`, for the dex table (results/paper_tables.h): group names in
  // order, each with the object-code patterns (fnmatch) of its objects.
  std::vector<std::pair<std::string, std::vector<std::string>>> categories;
  // Method × benchmark pairs left out because the method cannot run on the
  // benchmark's kind, one line each, for the run's report.
  std::vector<std::string> notes;

  // The protocol that trials of benchmark `index` run under.
  const metrics::SuccessProtocol& ProtocolOf(int index) const {
    return benchmarks[index].protocol ? *benchmarks[index].protocol : protocol;
  }
};

// One trial: a pure function of (suite, trial id, seed, inputs on disk).
struct TrialSpec {
  std::string id;                           // StableHash of the content fields below
  int benchmark = 0, hand = 0, method = 0;  // indices into the suite's lists
  std::string object;
  int grasp_index = -1;  // stored-grasp units: the record
  std::string task;      // task units: the task, whose part the method aims at
  double scale = 1;      // the object's scale (TrialUnit::scale)
  int seed_index = 0;
  uint64_t seed = 0;  // derived from the id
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

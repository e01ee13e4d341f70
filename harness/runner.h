#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/suite.h"
#include "results/trial_record.h"

namespace gd::harness {

// One trial: a pure function of (suite, trial id, seed, inputs on disk).
struct TrialSpec {
  std::string id;                           // StableHash of the content fields below
  int benchmark = 0, hand = 0, method = 0;  // indices into the suite's lists
  std::string object;
  int grasp_index = -1;  // dexgraspnet: the record
  std::string task;      // mini: the task, whose part the method aims at
  int seed_index = 0;
  uint64_t seed = 0;  // derived from the id
};

// Every trial of the suite, sorted by id. Reads the benchmarks' listings
// (object codes, record counts). Method × benchmark pairs that do not apply
// (the dataset's own grasps of a benchmark that has none; a task method on a
// benchmark without tasks) yield no trials.
std::vector<TrialSpec> ExpandTrials(const Suite& suite);

struct RunOptions {
  std::filesystem::path out;
  int threads = 1;
  int shard_index = 0,
      shard_count = 1;   // this run does trials i with i % count == index (in id order)
  bool progress = true;  // lines (or a bar on a terminal) on stderr
};

struct RunReport {
  int trials_in_suite = 0;
  int trials_in_shard = 0;
  int already_done = 0;  // found in the store and skipped (resume)
  int ran = 0;
  int errors = 0;  // of those run, trials that ended in an error status
  double seconds = 0;
  nlohmann::ordered_json summary;
  std::string ablation_table;  // results::WriteAblationTable's, "" when the run has no variants
};

// Runs a suite into `options.out` (design: "Output directory"): resumes what
// a previous run into the same folder left, writes results in transactions of
// a few trials, then summary.json, tables/ and config.resolved.yaml. Throws
// gd::InputError when the folder holds a run of another configuration.
RunReport RunSuite(const Suite& suite, const RunOptions& options);

// The suite with its generated inputs written under `inputs` and their
// roots set: the mini suite's TaskGrasp-layout tree (mini-taskgrasp
// benchmarks without a root). The trees are bit-identical on every run.
Suite WithMiniInputs(const Suite& suite, const std::filesystem::path& inputs);

// Runs one trial in isolation (for tests and tools); never throws for what a
// trial can do wrong: that is its status.
results::TrialRecord RunOneTrial(const Suite& suite, const TrialSpec& trial);

}  // namespace gd::harness

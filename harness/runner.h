#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness/benchmark.h"
#include "harness/suite.h"
#include "results/trial_record.h"

namespace gd::harness {

// Every trial of the suite, sorted by id: for each benchmark, each method
// that runs on it (the suite reader checked the pairs), each of its hands,
// each of the benchmark's units of the method's kind, each seed. Reads the
// benchmarks' listings (object codes, record counts).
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

// The run stopped on a stop request (harness/stop.h): what was committed is
// kept; `signal` is the request's (0: not a signal).
class RunInterrupted : public std::runtime_error {
 public:
  RunInterrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Runs a suite into `options.out` (design: "Output directory"): resumes what
// a previous run into the same folder left, writes results in transactions of
// a few trials, then summary.json, tables/ and config.resolved.yaml. Throws
// gd::InputError for a configuration that cannot run (a hand that does not
// load, an object that gives no trial, a folder that holds a run of another
// configuration or is locked by another run), RunInterrupted on a stop
// request, and std::runtime_error when the store cannot be written (what it
// holds is kept).
RunReport RunSuite(const Suite& suite, const RunOptions& options);

// The suite with generated inputs written under `inputs` and their roots
// set: every benchmark without a root whose kind writes its own tree
// (BenchmarkKind::generate, e.g. mini-taskgrasp). The trees are
// bit-identical on every run.
Suite WithGeneratedInputs(const Suite& suite, const std::filesystem::path& inputs);

// Runs one trial in isolation (for tests and tools), `observer` (may be
// null) watching its simulation; never throws for what a trial can do
// wrong: that is its status.
results::TrialRecord RunOneTrial(const Suite& suite, const TrialSpec& trial,
                                 const TrialObserver* observer = nullptr);

}  // namespace gd::harness

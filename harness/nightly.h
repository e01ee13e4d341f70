#pragma once

// `gdbench nightly`: run a suite, append the night's summary to a history
// (results/history.h) and compare it, trial by trial, with the last night of
// the same suite and configuration by the clustered paired test
// (results/paired.h): a group whose success dropped significantly is a
// regression.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "harness/runner.h"
#include "harness/suite.h"
#include "results/history.h"
#include "results/paired.h"

namespace gd::harness {

struct NightlyOptions {
  RunOptions run;  // run.out: this night's run folder
  std::filesystem::path history;
  double alpha = 0.05;      // the paired test's level for a regression
  std::string recorded_at;  // ISO 8601; empty: now, UTC
};

struct NightlyResult {
  RunReport report;
  results::Night night;                    // as appended (with its id)
  std::optional<results::Night> previous;  // the night compared with
  // Why there was no comparison ("" when there was one).
  std::string not_compared;
  std::vector<results::PairedComparison> comparisons;  // previous (A) against this night (B)
};

// Throws what RunSuite throws, and results::ResultsError when a night was
// already recorded from options.run.out. The night is appended only when its
// run finished: an interrupted night resumes when run again into its folder.
NightlyResult RunNightly(const Suite& suite, const NightlyOptions& options);

}  // namespace gd::harness

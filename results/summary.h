#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "results/trial_record.h"

namespace gd::results {

// The Wilson score interval for a binomial proportion at 95 % (z = 1.959964,
// the 0.975 normal quantile), as fractions clamped to [0, 1]. n = 0 gives
// {NaN, NaN}. Throws ResultsError unless 0 <= successes <= n.
std::pair<double, double> WilsonInterval95(int successes, int n);

// The run-level fields of summary.json; from the store's meta keys of the same names.
struct SummaryMeta {
  std::string suite;
  std::string git;
  std::string config_hash;
};

// benchmark, split, hand, method, variant, demos: the contract's grouping.
const std::vector<std::string>& DefaultGroupBy();

// summary.json (design: "Output directory"):
//   {"schema": 1, "suite", "git", "config_hash", "rows": [...]}
// One row per distinct value of the `group_by` keys (any of benchmark, split,
// hand, method, variant, demos, object, task), rows sorted by those values in
// that order. Fields of a row, in this order:
//   the group_by keys (strings);
//   n                   trials in the group;
//   n_failed            trials with status error (not grasps that failed the test);
//   success             mean of metrics["success"] over the non-error trials that
//                       have it (each 0 or 1, so a failed grasp counts 0), null if none;
//   success_ci95        [lo, hi], Wilson's 95 % interval over the same trials, null if none;
//   pia, intent         means over the trials that have them (pia a fraction,
//                       intent a 1-5 rating), null if none: never 0 for "not measured";
//   penetration_max_mm  mean over the trials that have it, null if none;
//   seconds_per_trial   mean of timings["total"] over the trials that have it, null if none;
//   outcomes            {outcome: count}, the status name standing in for an empty outcome.
// Every float is rounded to 6 significant digits and every mean is taken in
// trial_id order, so the text does not depend on the order of `records`
// (thread count, sharding) apart from seconds_per_trial.
// Throws ResultsError for an unknown or repeated group_by key or a success
// metric other than 0 or 1 (naming the trial).
nlohmann::ordered_json Summarize(const std::vector<TrialRecord>& records, const SummaryMeta& meta,
                                 const std::vector<std::string>& group_by = DefaultGroupBy());

// `summary` without seconds_per_trial, the one field that differs between
// otherwise equal runs; for comparing summaries.
nlohmann::ordered_json WithoutTimings(nlohmann::ordered_json summary);

}  // namespace gd::results

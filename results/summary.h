#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "results/rating.h"
#include "results/trial_record.h"

namespace gd::results {

// The Wilson score interval for a binomial proportion at 95 % (z = 1.959964,
// the 0.975 normal quantile), as fractions clamped to [0, 1]. n = 0 gives
// {NaN, NaN}. Throws ResultsError unless 0 <= successes <= n.
std::pair<double, double> WilsonInterval95(int successes, int n);

// Student's t interval for the mean of `values` at 95 %: mean ± t(0.975, n−1)
// · s / √n (s the sample standard deviation), the quantile from a table for
// n − 1 ≤ 30 and the Cornish–Fisher expansion beyond (error < 1e-6). Fewer
// than two values give {NaN, NaN}.
std::pair<double, double> MeanInterval95(const std::vector<double>& values);

// The run-level fields of summary.json; from the store's meta keys of the same names.
struct SummaryMeta {
  std::string suite;
  std::string git;
  std::string config_hash;
};

// benchmark, split, hand, method, variant, demos: the contract's grouping.
const std::vector<std::string>& DefaultGroupBy();

// summary.json (design: "Output directory"):
//   {"schema": 1, "suite", "git", "config_hash", "intent_alpha", "pia_human_alpha",
//    "rows": [...]}
// intent_alpha is Krippendorff's alpha (ordinal) of the `ratings`' intent over
// all items (units = items, one value per rater), pia_human_alpha the same
// (nominal) of part_correct; null when there are no ratings or alpha is
// undefined (see KrippendorffAlpha).
// One row per distinct value of the `group_by` keys (any of benchmark, split,
// hand, method, variant, demos, object, task), rows sorted by those values in
// that order. Fields of a row, in this order:
//   the group_by keys (strings);
//   n                   trials in the group;
//   n_failed            trials with status error: a fault of the harness (a full
//                       constraint buffer, a timeout, an unreadable object), not of
//                       the grasp; the row is then incomplete;
//   n_diverged          trials whose simulation diverged (failures of the trial:
//                       deeply penetrating plans cause most), counted apart;
//   n_clusters          independent units among the trials: (object, task) pairs
//                       (ClusterOf);
//   complete            n_failed == 0;
//   success             successes over all n trials: a failed grasp, a method that
//                       did not plan and a trial in error all count as failures;
//                       null when no trial has a success value and none is in error;
//   success_ci95        [lo, hi], the percentile cluster-bootstrap 95 % interval over
//                       the (object, task) clusters (results/clustered.h), seeded by
//                       the row's keys (64-bit FNV-1a of each key's value followed
//                       by '|'), so reproducible; null with success;
//   pia                 mean over the trials that have it (a fraction), null if none:
//                       never 0 for "not measured";
//   intent              mean over the group's trials that have an intent value, null
//                       if none. A trial's value is the mean of its human ratings
//                       (`ratings`, the survey) when it has any, else its metrics["intent"].
//                       So this is a mean of per-trial means: each trial weighs the
//                       same however many raters saw it;
//   intent_ci95         [lo, hi], MeanInterval95 over the same per-trial values clamped
//                       to [1, 5], null for fewer than two;
//   pia_human           the fraction of the group's part_correct answers that are yes,
//                       pooled over ratings (a proportion of binary judgements), null
//                       if none;
//   pia_human_ci95      [lo, hi], Wilson's 95 % interval over those answers, null if none;
//   penetration_max_mm  mean over the trials that have it, null if none;
//   seconds_per_trial   mean of timings["total"] over the trials that have it, null if none;
//   outcomes            {outcome: count}, the status name standing in for an empty outcome.
// Every float is rounded to 6 significant digits and every mean is taken in
// trial_id order, so the text does not depend on the order of `records`
// (thread count, sharding) apart from seconds_per_trial.
// Throws ResultsError for an unknown or repeated group_by key or a success
// metric other than 0 or 1 (naming the trial).
nlohmann::ordered_json Summarize(const std::vector<TrialRecord>& records, const SummaryMeta& meta,
                                 const std::vector<std::string>& group_by = DefaultGroupBy(),
                                 const std::vector<Rating>& ratings = {});

// Where each group's trials ended, for `gdbench report --outcomes`:
//   [{<group_by keys>, "n": N, "phases": {phase: count}}, ...]
// sorted as Summarize's rows. A trial counts under "held" when it succeeded,
// under "error" when in error, else under its details' failed_phase
// (metrics::SuccessResult::failed_phase: start, approach, closing, squeeze,
// lift, pull ±x/±y/±z, lift-shake, postgrasp); "not simulated" when the
// method gave no grasp or the benchmark scored it by labels (no squeeze in
// its details), "unknown" when a simulated trial's details predate the field.
nlohmann::ordered_json FailedPhases(const std::vector<TrialRecord>& records,
                                    const std::vector<std::string>& group_by = DefaultGroupBy());

// FailedPhases as a Markdown table: the group's keys, n, then one column per
// phase in the order of the protocol (columns no trial reached left out).
std::string FormatFailedPhases(const nlohmann::ordered_json& phases,
                               const std::vector<std::string>& group_by = DefaultGroupBy());

// A trial's independent unit: "<object>|<task>" (the object alone for a
// dataset's grasps, which have no task). Seeds, hands and variants of one
// (object, task) pair are not independent evidence.
std::string ClusterOf(const TrialRecord& record);

// `summary` without seconds_per_trial, the one field that differs between
// otherwise equal runs; for comparing summaries.
nlohmann::ordered_json WithoutTimings(nlohmann::ordered_json summary);

}  // namespace gd::results

#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace gd::results {

// kFailed: the grasp was evaluated and failed the test (it counts against
// Success); kError: the trial could not be evaluated (it counts in n_failed).
enum class TrialStatus { kSuccess, kFailed, kError };

// "success", "failed", "error".
std::string ToString(TrialStatus status);
// The inverse of ToString; throws ResultsError naming the text otherwise.
TrialStatus ParseTrialStatus(std::string_view text);

// The record of one trial, as stored and summarised.
struct TrialRecord {
  std::string trial_id;  // stable content hash (hex), the primary key
  std::string config_hash;
  // Grouping keys; "" when not applicable.
  std::string benchmark, split, hand, method, variant, demos, object, task;
  int grasp_index = -1;  // dataset record index, -1 when not applicable
  uint64_t seed = 0;
  TrialStatus status = TrialStatus::kError;
  // Finer cause: "held", "slipped", "dropped", "penetrating_start", "diverged",
  // "invalid_input", "timeout", "exception", ...
  std::string outcome;
  std::string reason;  // human-readable, may be long
  // Finite values only; a metric that was not measured is absent. Rates and
  // flags are fractions or 0/1 ("success", "pia"), "intent" is a 1-5 rating,
  // lengths carry their unit in the name ("penetration_max_mm").
  std::map<std::string, double> metrics;
  std::map<std::string, double> timings;  // seconds: "total", "sim", ...
  std::string details_json;               // free-form diagnostics, a JSON document, "" when none

  bool operator==(const TrialRecord&) const = default;
};

}  // namespace gd::results

#include "results/summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "results/agreement.h"
#include "results/clustered.h"
#include "results/error.h"
#include "results/tables.h"

namespace gd::results {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::pair<std::string_view, std::string TrialRecord::*> kGroupKeys[] = {
    {"benchmark", &TrialRecord::benchmark}, {"split", &TrialRecord::split},
    {"hand", &TrialRecord::hand},           {"method", &TrialRecord::method},
    {"variant", &TrialRecord::variant},     {"demos", &TrialRecord::demos},
    {"object", &TrialRecord::object},       {"task", &TrialRecord::task}};

std::vector<std::string TrialRecord::*> ResolveGroupBy(const std::vector<std::string>& group_by) {
  std::vector<std::string TrialRecord::*> members;
  std::set<std::string> seen;
  for (const std::string& key : group_by) {
    const auto* it = std::find_if(std::begin(kGroupKeys), std::end(kGroupKeys),
                                  [&](const auto& entry) { return entry.first == key; });
    if (it == std::end(kGroupKeys)) {
      throw ResultsError("group_by key '" + key +
                         "' is not one of benchmark, split, hand, method, variant, demos, "
                         "object, task");
    }
    if (!seen.insert(key).second) throw ResultsError("group_by key '" + key + "' is repeated");
    members.push_back(it->second);
  }
  return members;
}

// 6 significant digits: enough for any rate or mean we report, few enough that
// the last-bit noise of a different summation never shows.
double Round6(double x) {
  char buffer[32];
  const auto end =
      std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::general, 6).ptr;
  double rounded = 0;
  std::from_chars(buffer, end, rounded);
  return rounded;
}

class Mean {
 public:
  void Add(const std::map<std::string, double>& values, const std::string& name) {
    if (auto it = values.find(name); it != values.end()) {
      sum_ += it->second;
      ++count_;
    }
  }
  Json Value() const { return count_ ? Json(Round6(sum_ / count_)) : Json(nullptr); }

 private:
  double sum_ = 0;
  int count_ = 0;
};

// The human ratings of one trial.
struct TrialRatings {
  std::vector<double> intents;
  int part_yes = 0, part_answers = 0;
};

Json Interval(std::pair<double, double> bounds) {
  if (std::isnan(bounds.first)) return nullptr;
  return {Round6(bounds.first), Round6(bounds.second)};
}

// 64-bit FNV-1a: a bootstrap seed of a row's own, the same on every run.
uint64_t FnvHash(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

Json AlphaValue(const AlphaResult& result) {
  return std::isnan(result.alpha) ? Json(nullptr) : Json(Round6(result.alpha));
}

Json Row(const std::vector<std::string>& group_by, const std::vector<std::string>& key,
         const std::vector<const TrialRecord*>& trials,
         const std::map<std::string, TrialRatings>& ratings) {
  Json row = Json::object();
  std::string row_key;
  for (size_t i = 0; i < group_by.size(); ++i) {
    row[group_by[i]] = key[i];
    row_key += key[i] + "|";
  }
  int n_failed = 0, n_diverged = 0, successes = 0, judged = 0;
  std::map<std::string, ClusterCount> clusters;
  Mean pia, penetration, seconds, physics;
  std::vector<double> intents;  // one per trial that has an intent value
  int part_yes = 0, part_answers = 0;
  std::map<std::string, int> outcomes;
  for (const TrialRecord* t : trials) {
    // Every trial counts: one in error (a harness fault) or without a
    // success value (a method that did not plan) counts as a failure.
    bool success = false;
    if (auto it = t->metrics.find("success"); it != t->metrics.end()) {
      if (it->second != 0 && it->second != 1) {
        throw ResultsError(fmt::format("trial {}: metrics.success is {}, expected 0 or 1",
                                       t->trial_id, it->second));
      }
      // A trial in error was not judged, whatever it recorded.
      success = it->second == 1 && t->status != TrialStatus::kError;
      ++judged;
    }
    n_failed += t->status == TrialStatus::kError;
    n_diverged += t->outcome == "diverged";
    successes += success;
    ClusterCount& cluster = clusters[ClusterOf(*t)];
    cluster.cluster = ClusterOf(*t);
    ++cluster.trials;
    cluster.successes += success;
    pia.Add(t->metrics, "pia");
    if (auto it = ratings.find(t->trial_id); it != ratings.end() && !it->second.intents.empty()) {
      const std::vector<double>& v = it->second.intents;
      double sum = 0;
      for (double x : v) sum += x;
      intents.push_back(sum / static_cast<double>(v.size()));
    } else if (auto m = t->metrics.find("intent"); m != t->metrics.end()) {
      intents.push_back(m->second);
    }
    if (auto it = ratings.find(t->trial_id); it != ratings.end()) {
      part_yes += it->second.part_yes;
      part_answers += it->second.part_answers;
    }
    penetration.Add(t->metrics, "penetration_max_mm");
    physics.Add(t->metrics, "physics_success");
    seconds.Add(t->timings, "total");
    ++outcomes[t->outcome.empty() ? ToString(t->status) : t->outcome];
  }
  row["n"] = trials.size();
  row["n_failed"] = n_failed;
  row["n_diverged"] = n_diverged;
  row["n_clusters"] = clusters.size();
  row["complete"] = n_failed == 0;
  if (judged > 0 || n_failed > 0) {
    std::vector<ClusterCount> counts;
    for (const auto& [name, count] : clusters) counts.push_back(count);
    const auto [lo, hi] = ClusterBootstrapInterval95(counts, FnvHash(row_key));
    row["success"] = Round6(static_cast<double>(successes) / trials.size());
    row["success_ci95"] = {Round6(lo), Round6(hi)};
  } else {
    row["success"] = nullptr;
    row["success_ci95"] = nullptr;
  }
  row["pia"] = pia.Value();
  if (intents.empty()) {
    row["intent"] = nullptr;
  } else {
    double sum = 0;
    for (double x : intents) sum += x;
    row["intent"] = Round6(sum / static_cast<double>(intents.size()));
  }
  // Clamped to the 1-5 scale, as Wilson's bounds are to [0, 1]: few, spread
  // ratings give a t interval wider than the scale.
  const auto [lo, hi] = MeanInterval95(intents);
  row["intent_ci95"] =
      std::isnan(lo) ? Json(nullptr) : Interval({std::max(1.0, lo), std::min(5.0, hi)});
  if (part_answers > 0) {
    row["pia_human"] = Round6(static_cast<double>(part_yes) / part_answers);
    row["pia_human_ci95"] = Interval(WilsonInterval95(part_yes, part_answers));
  } else {
    row["pia_human"] = nullptr;
    row["pia_human_ci95"] = nullptr;
  }
  row["penetration_max_mm"] = penetration.Value();
  row["seconds_per_trial"] = seconds.Value();
  // Where success is by label (TaskGrasp), the share the simulation also held.
  row["physics_success"] = physics.Value();
  row["outcomes"] = outcomes;
  return row;
}

}  // namespace

const std::vector<std::string>& DefaultGroupBy() {
  static const std::vector<std::string> keys = {"benchmark", "split",   "hand",
                                                "method",    "variant", "demos"};
  return keys;
}

std::pair<double, double> WilsonInterval95(int successes, int n) {
  if (n < 0 || successes < 0 || successes > n) {
    throw ResultsError(fmt::format("Wilson interval of {} successes in {} trials", successes, n));
  }
  if (n == 0)
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  constexpr double kZ = 1.959963984540054;
  const double p = static_cast<double>(successes) / n;
  const double z2n = kZ * kZ / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = kZ * std::sqrt(p * (1 - p) / n + z2n / (4 * n)) / (1 + z2n);
  // The bounds touch 0 or 1 at p = 0 or 1, where rounding may step just outside.
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::pair<double, double> MeanInterval95(const std::vector<double>& values) {
  const size_t n = values.size();
  if (n < 2)
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  // t(0.975, df) for df = 1..30 (Fisher & Yates' table, to 9 digits).
  constexpr double kT975[] = {12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836,
                              2.446911851,  2.364624252, 2.306004135, 2.262157163, 2.228138852,
                              2.200985160,  2.178812830, 2.160368656, 2.144786688, 2.131449546,
                              2.119905299,  2.109815578, 2.100922040, 2.093024054, 2.085963447,
                              2.079613845,  2.073873068, 2.068657610, 2.063898562, 2.059538553,
                              2.055529439,  2.051830516, 2.048407142, 2.045229642, 2.042272456};
  const double df = static_cast<double>(n - 1);
  double t = 0;
  if (n - 1 <= std::size(kT975)) {
    t = kT975[n - 2];
  } else {
    constexpr double z = 1.959963984540054;
    const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
    t = z + (z3 + z) / (4 * df) + (5 * z5 + 16 * z3 + 3 * z) / (96 * df * df) +
        (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * df * df * df);
  }
  double sum = 0;
  for (double x : values) sum += x;
  const double mean = sum / static_cast<double>(n);
  double squares = 0;
  for (double x : values) squares += (x - mean) * (x - mean);
  const double half = t * std::sqrt(squares / df / static_cast<double>(n));
  return {mean - half, mean + half};
}

nlohmann::ordered_json Summarize(const std::vector<TrialRecord>& records, const SummaryMeta& meta,
                                 const std::vector<std::string>& group_by,
                                 const std::vector<Rating>& ratings) {
  const std::vector<std::string TrialRecord::*> members = ResolveGroupBy(group_by);
  std::vector<const TrialRecord*> sorted;
  for (const TrialRecord& r : records) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const TrialRecord* a, const TrialRecord* b) {
    return a->trial_id < b->trial_id;
  });
  std::map<std::vector<std::string>, std::vector<const TrialRecord*>> groups;
  for (const TrialRecord* r : sorted) {
    std::vector<std::string> key;
    for (auto member : members) key.push_back(r->*member);
    groups[key].push_back(r);
  }

  Json summary = Json::object();
  summary["schema"] = 1;
  summary["suite"] = meta.suite;
  summary["git"] = meta.git;
  summary["config_hash"] = meta.config_hash;
  summary["intent_alpha"] = AlphaValue(IntentAgreement(ratings));
  summary["pia_human_alpha"] = AlphaValue(PartAgreement(ratings));

  // Ratings in (trial, rater, item) order, so that sums do not depend on `ratings`' order.
  std::vector<const Rating*> sorted_ratings;
  for (const Rating& r : ratings) sorted_ratings.push_back(&r);
  std::stable_sort(
      sorted_ratings.begin(), sorted_ratings.end(), [](const Rating* a, const Rating* b) {
        return std::tie(a->trial_id, a->rater, a->item) < std::tie(b->trial_id, b->rater, b->item);
      });
  std::map<std::string, TrialRatings> by_trial;
  for (const Rating* r : sorted_ratings) {
    TrialRatings& t = by_trial[r->trial_id];
    if (r->intent) t.intents.push_back(*r->intent);
    if (r->part_correct) {
      ++t.part_answers;
      t.part_yes += *r->part_correct;
    }
  }
  summary["rows"] = Json::array();
  for (const auto& [key, trials] : groups) {
    summary["rows"].push_back(Row(group_by, key, trials, by_trial));
  }
  return summary;
}

nlohmann::ordered_json FailedPhases(const std::vector<TrialRecord>& records,
                                    const std::vector<std::string>& group_by) {
  const std::vector<std::string TrialRecord::*> members = ResolveGroupBy(group_by);
  std::map<std::vector<std::string>, std::map<std::string, int>> groups;
  std::map<std::vector<std::string>, int> sizes;
  for (const TrialRecord& r : records) {
    std::vector<std::string> key;
    for (auto member : members) key.push_back(r.*member);
    std::string phase;
    if (r.status == TrialStatus::kSuccess) {
      phase = "held";
    } else if (r.status == TrialStatus::kError) {
      phase = "error";
    } else {
      const Json details = r.details_json.empty()
                               ? Json::object()
                               : Json::parse(r.details_json, nullptr, /*allow_exceptions=*/false);
      const bool simulated = details.is_object() && details.contains("squeeze_delta");
      if (details.is_object() && details.contains("failed_phase") &&
          details["failed_phase"].is_string() &&
          !details["failed_phase"].get<std::string>().empty())
        phase = details["failed_phase"].get<std::string>();
      else
        phase = simulated ? "unknown" : "not simulated";
    }
    ++groups[key][phase];
    ++sizes[key];
  }
  Json out = Json::array();
  for (const auto& [key, phases] : groups) {
    Json row = Json::object();
    for (size_t i = 0; i < group_by.size(); ++i) row[group_by[i]] = key[i];
    row["n"] = sizes[key];
    row["phases"] = phases;
    out.push_back(row);
  }
  return out;
}

std::string FormatFailedPhases(const nlohmann::ordered_json& phases,
                               const std::vector<std::string>& group_by) {
  // The protocol's order; any other name after these, alphabetically.
  std::vector<std::string> order = {
      "held",    "not simulated", "start",     "approach", "closing", "squeeze",
      "lift",    "pull -z",       "pull +z",   "pull +x",  "pull -x", "pull +y",
      "pull -y", "lift-shake",    "postgrasp", "unknown",  "error"};
  std::set<std::string> seen;
  for (const Json& row : phases)
    for (const auto& [phase, count] : row["phases"].items()) seen.insert(phase);
  std::vector<std::string> columns;
  for (const std::string& phase : order)
    if (seen.erase(phase)) columns.push_back(phase);
  columns.insert(columns.end(), seen.begin(), seen.end());
  std::string header = "|", rule = "|";
  for (const std::string& key : group_by) header += " " + key + " |", rule += " :--- |";
  header += " n |", rule += " ---: |";
  for (const std::string& phase : columns) header += " " + phase + " |", rule += " ---: |";
  std::string out = header + "\n" + rule + "\n";
  for (const Json& row : phases) {
    out += "|";
    for (const std::string& key : group_by) {
      out += " " + EscapeMarkdown(row[key].get<std::string>()) + " |";
    }
    out += " " + std::to_string(row["n"].get<int>()) + " |";
    for (const std::string& phase : columns)
      out += " " + std::to_string(row["phases"].value(phase, 0)) + " |";
    out += "\n";
  }
  return out;
}

std::string ClusterOf(const TrialRecord& record) { return record.object + "|" + record.task; }

nlohmann::ordered_json WithoutTimings(nlohmann::ordered_json summary) {
  if (!summary.contains("rows") || !summary["rows"].is_array()) {
    throw ResultsError("summary has no \"rows\" array");
  }
  for (auto& row : summary["rows"]) row.erase("seconds_per_trial");
  return summary;
}

}  // namespace gd::results

#include "results/summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "results/error.h"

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

Json Row(const std::vector<std::string>& group_by, const std::vector<std::string>& key,
         const std::vector<const TrialRecord*>& trials) {
  Json row = Json::object();
  for (size_t i = 0; i < group_by.size(); ++i) row[group_by[i]] = key[i];
  int n_failed = 0, successes = 0, tested = 0;
  Mean pia, intent, penetration, seconds, physics;
  std::map<std::string, int> outcomes;
  for (const TrialRecord* t : trials) {
    if (t->status == TrialStatus::kError) {
      ++n_failed;
    } else if (auto it = t->metrics.find("success"); it != t->metrics.end()) {
      if (it->second != 0 && it->second != 1) {
        throw ResultsError(fmt::format("trial {}: metrics.success is {}, expected 0 or 1",
                                       t->trial_id, it->second));
      }
      successes += it->second == 1;
      ++tested;
    }
    pia.Add(t->metrics, "pia");
    intent.Add(t->metrics, "intent");
    penetration.Add(t->metrics, "penetration_max_mm");
    physics.Add(t->metrics, "physics_success");
    seconds.Add(t->timings, "total");
    ++outcomes[t->outcome.empty() ? ToString(t->status) : t->outcome];
  }
  row["n"] = trials.size();
  row["n_failed"] = n_failed;
  if (tested > 0) {
    const auto [lo, hi] = WilsonInterval95(successes, tested);
    row["success"] = Round6(static_cast<double>(successes) / tested);
    row["success_ci95"] = {Round6(lo), Round6(hi)};
  } else {
    row["success"] = nullptr;
    row["success_ci95"] = nullptr;
  }
  row["pia"] = pia.Value();
  row["intent"] = intent.Value();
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

nlohmann::ordered_json Summarize(const std::vector<TrialRecord>& records, const SummaryMeta& meta,
                                 const std::vector<std::string>& group_by) {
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
  summary["rows"] = Json::array();
  for (const auto& [key, trials] : groups) summary["rows"].push_back(Row(group_by, key, trials));
  return summary;
}

nlohmann::ordered_json WithoutTimings(nlohmann::ordered_json summary) {
  if (!summary.contains("rows") || !summary["rows"].is_array()) {
    throw ResultsError("summary has no \"rows\" array");
  }
  for (auto& row : summary["rows"]) row.erase("seconds_per_trial");
  return summary;
}

}  // namespace gd::results

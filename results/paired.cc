#include "results/paired.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "results/summary.h"

namespace gd::results {

double McNemarExactP(int b, int c) {
  const int n = b + c;
  if (n == 0) return 1;
  const int k = std::min(b, c);
  // Σ_{i≤k} C(n, i) / 2^n, in logs so large n does not overflow.
  double tail = 0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  return std::min(1.0, 2 * tail);
}

namespace {

int SeedIndex(const TrialRecord& r) {
  const nlohmann::json details =
      nlohmann::json::parse(r.details_json.empty() ? "{}" : r.details_json, nullptr, false);
  if (details.is_object() && details.contains("seed_index") &&
      details["seed_index"].is_number_integer())
    return details["seed_index"].get<int>();
  return 0;
}

std::string Percent(double fraction) { return fmt::format("{:.1f}", 100 * fraction); }

}  // namespace

std::vector<PairedComparison> ComparePairedVariants(const std::vector<TrialRecord>& records,
                                                    const std::string& base_variant) {
  using Group =
      std::tuple<std::string, std::string, std::string, std::string, std::string, std::string>;
  using Unit = std::tuple<std::string, std::string, int, int>;  // object, task, grasp, seed index
  // group (benchmark, split, method, demos, hand, variant) → unit → success
  std::map<Group, std::map<Unit, bool>> outcomes;
  for (const TrialRecord& r : records) {
    if (r.status == TrialStatus::kError) continue;
    const auto success = r.metrics.find("success");
    if (success == r.metrics.end()) continue;
    outcomes[{r.benchmark, r.split, r.method, r.demos, r.hand, r.variant}]
            [{r.object, r.task, r.grasp_index, SeedIndex(r)}] = success->second > 0.5;
  }
  std::vector<PairedComparison> out;
  for (const auto& [group, units] : outcomes) {
    const auto& [benchmark, split, method, demos, hand, variant] = group;
    if (variant == base_variant) continue;
    const auto base = outcomes.find({benchmark, split, method, demos, hand, base_variant});
    if (base == outcomes.end()) continue;
    PairedComparison c{benchmark, split, hand, method, demos, variant, base_variant};
    for (const auto& [unit, ok] : units) {
      const auto other = base->second.find(unit);
      if (other == base->second.end()) continue;
      ++c.pairs;
      c.successes += ok;
      c.base_successes += other->second;
      c.only_base += other->second && !ok;
      c.only_variant += ok && !other->second;
    }
    c.p_value = McNemarExactP(c.only_base, c.only_variant);
    if (c.pairs > 0) out.push_back(c);
  }
  return out;
}

namespace {

// One line per comparison: `label` names it, the remaining cells are shared.
std::string PairedRows(const std::vector<PairedComparison>& comparisons,
                       const std::function<std::string(const PairedComparison&)>& label,
                       const std::function<std::string(const PairedComparison&)>& last_cell) {
  std::string out;
  for (const PairedComparison& c : comparisons) {
    const auto [lo, hi] = WilsonInterval95(c.successes, c.pairs);
    const auto [base_lo, base_hi] = WilsonInterval95(c.base_successes, c.pairs);
    const double rate = static_cast<double>(c.successes) / c.pairs;
    const double base_rate = static_cast<double>(c.base_successes) / c.pairs;
    out += fmt::format(
        "| {} | {} | {} | {} | {} ({}–{}) | {} ({}–{}) | {:+.1f} | {} / {} | {:.3g}{} |\n",
        label(c), c.demos.empty() ? "–" : c.demos, c.hand, c.pairs, Percent(rate), Percent(lo),
        Percent(hi), Percent(base_rate), Percent(base_lo), Percent(base_hi),
        100 * (rate - base_rate), c.only_base, c.only_variant, c.p_value, last_cell(c));
  }
  return out;
}

}  // namespace

std::string FormatPairedTable(const std::vector<PairedComparison>& comparisons) {
  if (comparisons.empty()) return "";
  return "| Method | Variant | Demos | Hand | Pairs | Success | Success (base) | Δ | Only base / "
         "only variant | p (McNemar) |\n"
         "| :--- | :--- | :--- | :--- | ---: | ---: | ---: | ---: | ---: | ---: |\n" +
         PairedRows(
             comparisons,
             [](const PairedComparison& c) {
               return fmt::format("{} | {} vs {}", c.method, c.variant, c.base_variant);
             },
             [](const PairedComparison&) { return std::string(); });
}

std::vector<PairedComparison> ComparePairedRuns(const std::vector<TrialRecord>& run_a,
                                                const std::vector<TrialRecord>& run_b) {
  auto successes = [](const std::vector<TrialRecord>& run) {
    std::map<std::string, std::pair<const TrialRecord*, bool>> out;
    for (const TrialRecord& r : run) {
      const auto s = r.metrics.find("success");
      if (r.status != TrialStatus::kError && s != r.metrics.end())
        out[r.trial_id] = {&r, s->second > 0.5};
    }
    return out;
  };
  const auto a = successes(run_a), b = successes(run_b);
  using Group =
      std::tuple<std::string, std::string, std::string, std::string, std::string, std::string>;
  std::map<Group, PairedComparison> groups;
  for (const auto& [id, in_b] : b) {
    const auto in_a = a.find(id);
    if (in_a == a.end()) continue;
    const TrialRecord& r = *in_b.first;
    PairedComparison& c = groups[{r.benchmark, r.split, r.method, r.demos, r.hand, r.variant}];
    c.benchmark = r.benchmark;
    c.split = r.split;
    c.method = r.method;
    c.demos = r.demos;
    c.hand = r.hand;
    c.variant = c.base_variant = r.variant;
    ++c.pairs;
    c.successes += in_b.second;
    c.base_successes += in_a->second.second;
    c.only_base += in_a->second.second && !in_b.second;
    c.only_variant += in_b.second && !in_a->second.second;
  }
  std::vector<PairedComparison> out;
  for (auto& [group, c] : groups) {
    c.p_value = McNemarExactP(c.only_base, c.only_variant);
    out.push_back(c);
  }
  return out;
}

bool IsRegression(const PairedComparison& c, double alpha) {
  return c.successes < c.base_successes && c.p_value < alpha;
}

std::string FormatRunComparison(const std::vector<PairedComparison>& comparisons, double alpha) {
  return "| Method | Demos | Hand | Pairs | Success (B) | Success (A) | Δ | Only A / only B | p "
         "(McNemar) |\n"
         "| :--- | :--- | :--- | ---: | ---: | ---: | ---: | ---: | ---: |\n" +
         PairedRows(
             comparisons,
             [](const PairedComparison& c) {
               std::string label = c.method;
               if (!c.variant.empty() && c.variant != "full") label += ", " + c.variant;
               if (c.benchmark != "") label += fmt::format(" ({}/{})", c.benchmark, c.split);
               return label;
             },
             [alpha](const PairedComparison& c) {
               return IsRegression(c, alpha) ? std::string(" regression") : std::string();
             });
}

}  // namespace gd::results

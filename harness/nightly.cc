#include "harness/nightly.h"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "results/error.h"
#include "results/run_dir.h"

namespace gd::harness {

NightlyResult RunNightly(const Suite& suite, const NightlyOptions& options) {
  results::RunHistory history = results::RunHistory::Open(options.history);
  const std::filesystem::path run_dir = std::filesystem::absolute(options.run.out);
  if (const auto recorded = history.NightOf(run_dir))
    throw results::ResultsError(fmt::format(
        "{}: night {} ({}) was already run into {}: give each night its own --out",
        options.history.string(), recorded->id, recorded->recorded_at, run_dir.string()));
  NightlyResult result;
  result.report = RunSuite(suite, options.run);
  const nlohmann::ordered_json& summary = result.report.summary;
  results::Night& night = result.night;
  night.recorded_at =
      options.recorded_at.empty()
          ? fmt::format("{:%Y-%m-%dT%H:%M:%SZ}",
                        std::chrono::floor<std::chrono::seconds>(std::chrono::system_clock::now()))
          : options.recorded_at;
  night.run_dir = run_dir;
  night.suite = summary.value("suite", "");
  night.git = summary.value("git", "");
  night.config_hash = summary.value("config_hash", "");
  night.summary = summary;

  result.previous = history.LastComparable(night.suite, night.config_hash);
  if (!result.previous) {
    result.not_compared = fmt::format("no earlier night of suite '{}' with config {} in {}",
                                      night.suite, night.config_hash, options.history.string());
  } else if (!std::filesystem::is_directory(result.previous->run_dir)) {
    result.not_compared = fmt::format("night {}'s run folder {} is gone", result.previous->id,
                                      result.previous->run_dir.string());
    result.previous.reset();
  } else {
    result.comparisons =
        results::ComparePairedRuns(results::OpenRun(result.previous->run_dir).LoadAll(),
                                   results::OpenRun(night.run_dir).LoadAll());
    night.compared_with = result.previous->id;
    night.regressions = static_cast<int>(
        std::count_if(result.comparisons.begin(), result.comparisons.end(),
                      [&](const auto& c) { return results::IsRegression(c, options.alpha); }));
  }
  night.id = history.Append(night);
  return result;
}

}  // namespace gd::harness

#pragma once

// `gdbench dashboard DB --out DIR`: a static page over a nightly history
// (results/history.h), readable without a server: DIR/index.html with
//   - a trend plot per group (benchmark, split, hand, method, variant, demos):
//     success over the nights with its clustered 95 % interval, nights with a
//     significant drop of that group in red (DIR/trend_<k>.svg, cairo);
//   - the latest night's table: success [interval] (n) per group, the night
//     it was compared with, the difference and p;
//   - the latest night's regressions, each with its trials that held the
//     night before and fail now, linked to their renders where the run has
//     them (renders/<trial_id>/<camera>.png, relative links).

#include <filesystem>
#include <string>
#include <vector>

#include "results/history.h"

namespace gd::results {

struct DashboardOptions {
  double alpha = 0.05;           // the paired test's level for a drop
  std::string camera = "front";  // the render linked for a regressed trial
};

struct DashboardResult {
  std::vector<std::filesystem::path> files;  // index.html first
  int groups = 0;
  int latest_regressions = 0;
};

// Throws ResultsError for an empty history or an unwritable folder.
DashboardResult WriteDashboard(const RunHistory& history, const std::filesystem::path& out,
                               const DashboardOptions& options = {});

}  // namespace gd::results

// A method's executed grasps, exported with `gdbench export-plans` and read
// back by the `imported` method, are scored to the same results: the import
// path changes nothing. A file without a grasp for a trial fails that trial.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>

#include "assets/imported_grasps.h"
#include "harness/runner.h"
#include "harness/suite.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

std::map<std::string, double> SuccessByUnit(const fs::path& run, const std::string& method) {
  std::map<std::string, double> out;
  for (const auto& r : gd::results::RunStore::Open(run / "results.sqlite").LoadAll()) {
    if (r.method != method) continue;
    out[r.hand + "|" + r.object + "|" + r.task] = r.metrics.at("success");
  }
  return out;
}

TEST(ImportedMethod, ExportedPlansReimportedGiveTheSameResults) {
  gd::testing::ScratchDir dir("imported-method");
  const std::string base = R"(suite: imported-test
benchmarks:
  - {name: mini, split: mini, objects: [mini-mug, mini-hammer]}
hands: [allegro, robotiq-2f85]
protocol: {name: dexgraspnet, test_time: 0.3, settle_time: 0.1}
)";
  gd::harness::RunOptions options;
  options.progress = false;
  options.out = dir.path() / "heuristic";
  gd::harness::RunSuite(
      gd::harness::ParseSuite(base + "methods: [heuristic-palm-facing]\n", "a.yaml", dir.path()),
      options);
  const fs::path plans = dir.path() / "plans.jsonl";
  const std::string command = fmt::format("'{}' export-plans '{}' --out '{}' 2>/dev/null",
                                          GD_GDBENCH, options.out.string(), plans.string());
  ASSERT_EQ(std::system(command.c_str()), 0);
  // One line dropped: its trial has nothing to import and fails as no_plan.
  const std::string lines = gd::testing::ReadFile(plans);
  gd::testing::WriteFile(dir.path() / "dropped.jsonl", lines.substr(0, lines.find('\n') + 1));
  const gd::assets::ImportedGrasp dropped =
      gd::assets::ReadImportedGrasps(dir.path() / "dropped.jsonl").at(0);
  gd::testing::WriteFile(plans, lines.substr(lines.find('\n') + 1));

  options.out = dir.path() / "imported";
  const auto report = gd::harness::RunSuite(
      gd::harness::ParseSuite(base + "methods: [{name: imported, file: plans.jsonl}]\n", "b.yaml",
                              dir.path()),
      options);
  const auto original = SuccessByUnit(dir.path() / "heuristic", "heuristic-palm-facing");
  const auto imported = SuccessByUnit(dir.path() / "imported", "imported");
  ASSERT_EQ(original.size(), imported.size());
  EXPECT_GE(original.size(), 8u);
  const std::string dropped_unit = dropped.hand + "|" + dropped.object + "|" + dropped.task;
  int held = 0;
  for (const auto& [unit, success] : original) {
    held += success == 1;
    EXPECT_EQ(imported.at(unit), unit == dropped_unit ? 0 : success) << unit;
  }
  EXPECT_GT(held, 0);  // not a table of zeros, which any import would match
  for (const auto& r : gd::results::RunStore::Open(options.out / "results.sqlite").LoadAll())
    EXPECT_EQ(r.outcome == "no_plan", r.hand + "|" + r.object + "|" + r.task == dropped_unit);
  EXPECT_EQ(report.errors, 0);
}

}  // namespace

// A method's executed grasps, exported with `gdbench export-plans` and read
// back by the `imported` method, are scored to the same results: the import
// path changes nothing. A file without a grasp for a trial fails that trial.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "assets/imported_grasps.h"
#include "benchmarks/mini/mini_taskgrasp.h"
#include "harness/runner.h"
#include "harness/suite.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

using gd::testing::kPython;

void RunGdbench(const std::string& args) {
  const std::string command = fmt::format("'{}' {} 2>/dev/null", GD_GDBENCH, args);
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

// Runs `yaml` (paths relative to `dir`) into dir/name.
fs::path RunInto(const std::string& yaml, const fs::path& dir, const std::string& name,
                 gd::harness::RunReport* report = nullptr) {
  gd::harness::RunOptions options;
  options.progress = false;
  options.out = dir / name;
  const gd::harness::RunReport ran =
      gd::harness::RunSuite(gd::harness::ParseSuite(yaml, name + ".yaml", dir), options);
  if (report) *report = ran;
  return options.out;
}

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
  const fs::path heuristic =
      RunInto(base + "methods: [heuristic-palm-facing]\n", dir.path(), "heuristic");
  const fs::path plans = dir.path() / "plans.jsonl";
  const std::string command = fmt::format("'{}' export-plans '{}' --out '{}' 2>/dev/null",
                                          GD_GDBENCH, heuristic.string(), plans.string());
  ASSERT_EQ(std::system(command.c_str()), 0);
  // One line dropped: its trial has nothing to import and fails as no_plan.
  const std::string lines = gd::testing::ReadFile(plans);
  gd::testing::WriteFile(dir.path() / "dropped.jsonl", lines.substr(0, lines.find('\n') + 1));
  const gd::assets::ImportedGrasp dropped =
      gd::assets::ReadImportedGrasps(dir.path() / "dropped.jsonl").at(0);
  gd::testing::WriteFile(plans, lines.substr(lines.find('\n') + 1));

  gd::harness::RunReport report;
  const fs::path imported_run = RunInto(base + "methods: [{name: imported, file: plans.jsonl}]\n",
                                        dir.path(), "imported", &report);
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
  for (const auto& r : gd::results::RunStore::Open(imported_run / "results.sqlite").LoadAll())
    EXPECT_EQ(r.outcome == "no_plan", r.hand + "|" + r.object + "|" + r.task == dropped_unit);
  EXPECT_EQ(report.errors, 0);
}

// A method's grasps written as DexDiffuser's res_diffuser.pkl (a 6-D
// rotation, its Allegro joint order, pickled NumPy arrays) and converted by
// `gdbench import-grasps dexdiffuser` score as the method's own did.
TEST(ImportedMethod, GraspsThroughDexDiffusersFormatGiveTheSameResults) {
  GD_REQUIRE_NUMPY();
  gd::testing::ScratchDir dir("imported-dexdiffuser");
  // The suite's own name for the hand, which the converted lines use. The
  // least-norm squeeze: under version 4's none of the heuristic's mini
  // Allegro grasps holds, and a comparison of no successes proves little.
  const std::string base = R"(suite: dexdiffuser-test
benchmarks:
  - {name: mini, split: mini}
hands: [{name: dexdiffuser-allegro, source: allegro}]
protocol: {name: dexgraspnet, test_time: 0.3, settle_time: 0.1}
)";
  const fs::path heuristic =
      RunInto(base + "methods: [heuristic-palm-facing]\n", dir.path(), "heuristic");
  // One trial per object (a held one where there is), as DexDiffuser gives
  // one list of grasps per object.
  static const int kOrder[16] = {8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15};
  std::map<std::string, gd::results::TrialRecord> picked;
  for (auto& r : gd::results::RunStore::Open(heuristic / "results.sqlite").LoadAll()) {
    if (r.details_json.find("\"grasp_W\"") == std::string::npos) continue;
    auto it = picked.find(r.object);
    if (it == picked.end() ||
        (it->second.metrics.at("success") == 0 && r.metrics.at("success") == 1))
      picked[r.object] = r;
  }
  std::map<std::string, std::pair<std::string, double>> exported;  // object -> (task, success)
  std::string rows;
  for (const auto& [object, r] : picked) {
    const nlohmann::json grasp = nlohmann::json::parse(r.details_json).at("grasp_W");
    const auto& p = grasp["pose"];
    const Eigen::Matrix3d R = Eigen::Quaterniond(p[3].get<double>(), p[4].get<double>(),
                                                 p[5].get<double>(), p[6].get<double>())
                                  .normalized()
                                  .toRotationMatrix();
    std::vector<double> v = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
    for (int c = 0; c < 2; ++c)
      for (int i = 0; i < 3; ++i) v.push_back(R(i, c));
    for (int k = 0; k < 16; ++k)
      v.push_back(grasp["joints"].at(fmt::format("joint_{}.0", kOrder[k])).get<double>());
    rows += fmt::format("'{}': np.array([[{:.17g}]]),\n", object, fmt::join(v, ", "));
    exported[object] = {r.task, r.metrics.at("success")};
  }
  ASSERT_GE(exported.size(), 5u);
  gd::testing::WriteFile(
      dir.path() / "writer.py",
      "import pickle\nimport numpy as np\nres = {'method': 'DexDiffuser', 'desc': 'x', "
      "'sample_qpos': {\n" +
          rows + "}}\npickle.dump(res, open('res_diffuser.pkl', 'wb'))\n");
  ASSERT_EQ(
      std::system(fmt::format("cd '{}' && {} writer.py", dir.path().string(), kPython).c_str()), 0);
  RunGdbench(fmt::format("import-grasps dexdiffuser '{}' --hand dexdiffuser-allegro --out '{}'",
                         (dir.path() / "res_diffuser.pkl").string(),
                         (dir.path() / "dexdiffuser.jsonl").string()));
  const fs::path imported_run = RunInto(
      base + "methods: [{name: imported, file: dexdiffuser.jsonl}]\n", dir.path(), "imported");
  const auto imported = SuccessByUnit(imported_run, "imported");
  int held = 0;
  for (const auto& [object, task_success] : exported) {
    held += task_success.second == 1;
    EXPECT_EQ(imported.at("dexdiffuser-allegro|" + object + "|" + task_success.first),
              task_success.second)
        << object;
  }
  EXPECT_GT(held, 0);
}

// TaskGrasp: a predictor's picks as GraspMolmo's results JSON, converted by
// `gdbench import-grasps graspmolmo`, are the same candidates, labels and
// physics as the run that chose them.
TEST(ImportedMethod, GraspMolmoPicksAreTheCandidatesTheyName) {
  gd::testing::ScratchDir dir("imported-molmo");
  const std::string base = R"(suite: molmo-test
benchmarks:
  - {name: mini-taskgrasp, split: t/0, hands: [robotiq-2f85], protocol: jaw-lift-shake}
hands: [robotiq-2f85]
)";
  const gd::harness::Suite chooser = gd::harness::WithGeneratedInputs(
      gd::harness::ParseSuite(base + "methods: [random-candidate]\n", "a.yaml", dir.path()),
      dir.path() / "inputs");
  std::map<std::string, gd::results::TrialRecord> chosen;  // object|task -> trial
  nlohmann::ordered_json results = nlohmann::ordered_json::object();
  for (const auto& trial : gd::harness::ExpandTrials(chooser)) {
    gd::results::TrialRecord r = gd::harness::RunOneTrial(chooser, trial);
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    results[fmt::format("{}-0-{}", r.object, r.task)] = {
        {"pred_grasp_id", r.grasp_index}, {"gt_grasp_ids", {}}, {"success", false}};
    chosen[r.object + "|" + r.task] = std::move(r);
  }
  ASSERT_GE(chosen.size(), 4u);
  gd::testing::WriteFile(dir.path() / "results_molmo.json",
                         nlohmann::ordered_json({{"0", {{"results", results}}}}).dump());
  RunGdbench(fmt::format("import-grasps graspmolmo '{}' --out '{}'",
                         (dir.path() / "results_molmo.json").string(),
                         (dir.path() / "molmo.jsonl").string()));
  const gd::harness::Suite imported = gd::harness::WithGeneratedInputs(
      gd::harness::ParseSuite(base + "methods: [{name: imported, file: molmo.jsonl}]\n", "b.yaml",
                              dir.path()),
      dir.path() / "inputs");
  int positives = 0;
  for (const auto& trial : gd::harness::ExpandTrials(imported)) {
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(imported, trial);
    const gd::results::TrialRecord& original = chosen.at(r.object + "|" + r.task);
    EXPECT_EQ(r.grasp_index, original.grasp_index) << r.reason;
    EXPECT_EQ(r.metrics.at("success"), original.metrics.at("success"));
    EXPECT_EQ(r.metrics.at("physics_success"), original.metrics.at("physics_success"));
    positives += r.metrics.at("success") == 1;
  }
  EXPECT_GT(positives, 0);
}

}  // namespace

// The `objects` benchmark on the shared real objects with the repository's
// annotations: one trial per (object, task), the object's own mass and
// inertia in the simulation, and its hull warnings kept with each trial.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "harness/runner.h"
#include "harness/suite.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(ObjectsBenchmark, RunsEachAnnotatedTaskOfRealObjectsAndKeepsTheirWarnings) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("objects-benchmark");
  const std::string yaml =
      fmt::format(R"(suite: objects-test
benchmarks:
  - name: objects
    root: "{}"
    annotations: "{}"
    split: real
    objects: [mujoco_mug, workshop_tools/Screwdriver]
hands: [allegro]
methods: [heuristic-palm-facing]
protocol: {{name: dexgraspnet, test_time: 0.3, settle_time: 0.1}}
)",
                  (gd::testing::SharedDataDir() / "real_objects").string(),
                  (fs::path(GD_SOURCE_DIR) / "benchmarks/annotations/real_objects").string());
  const gd::harness::Suite suite = gd::harness::ParseSuite(yaml, "objects.yaml", dir.path());
  gd::harness::RunOptions options;
  options.out = dir.path() / "run";
  options.progress = false;
  const auto report = gd::harness::RunSuite(suite, options);
  EXPECT_EQ(report.trials_in_shard, 4);
  EXPECT_EQ(report.errors, 0);

  const auto store = gd::results::RunStore::Open(options.out / "results.sqlite");
  std::map<std::string, int> tasks_of;
  for (const gd::results::TrialRecord& r : store.LoadAll()) {
    tasks_of[r.object]++;
    const nlohmann::json details = nlohmann::json::parse(r.details_json);
    if (r.object == "workshop_tools/Screwdriver") {
      ASSERT_TRUE(details.contains("object_warnings")) << r.trial_id;
      EXPECT_THAT(details["object_warnings"][0].get<std::string>(), HasSubstr("part handle"));
    } else {
      EXPECT_FALSE(details.contains("object_warnings")) << r.trial_id;
    }
    // PIA is measured: every object here has part labels.
    EXPECT_TRUE(r.metrics.count("pia")) << r.trial_id;
  }
  EXPECT_EQ(tasks_of,
            (std::map<std::string, int>{{"mujoco_mug", 2}, {"workshop_tools/Screwdriver", 2}}));
  const std::string config = gd::testing::ReadFile(options.out / "config.resolved.yaml");
  EXPECT_THAT(config, HasSubstr("workshop_tools/Screwdriver"));
}

}  // namespace

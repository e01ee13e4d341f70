// Can the success metric tell real grasps from broken ones? DexGraspNet's
// released grasps were all validated by their authors in simulation; the same
// grasps with the palm moved 3 cm back along its approach mostly do not hold.

#include <gtest/gtest.h>

#include <map>

#include "harness/runner.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

TEST(SuccessFiguresTest, ReleasedGraspsHoldAndDisplacedOnesDoNot) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("figures");
  // 25 evenly spaced grasps of each sample object (75 of the 699), both ways.
  gd::harness::Suite suite =
      gd::harness::LoadSuite(fs::path(GD_SOURCE_DIR) / "benchmarks/dexgraspnet_sample.yaml",
                             {"benchmarks.0.grasps_per_object=25"});
  gd::harness::RunOptions options;
  options.out = dir.path();
  options.threads = 2;
  options.progress = false;
  gd::harness::RunSuite(suite, options);

  std::map<std::string, std::pair<int, int>> figures;  // "variant object" -> (held, evaluated)
  for (const gd::results::TrialRecord& r :
       gd::results::RunStore::Open(dir.path() / "results.sqlite").LoadAll()) {
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    for (const std::string& key : {r.variant + " " + r.object, r.variant + " all"}) {
      figures[key].first += r.status == gd::results::TrialStatus::kSuccess;
      figures[key].second += 1;
    }
  }
  for (const auto& [key, f] : figures) {
    std::printf("[ figure   ] %s: %d/%d = %.3f\n", key.c_str(), f.first, f.second,
                double(f.first) / f.second);
  }
  const auto rate = [&](const std::string& key) {
    return double(figures[key].first) / figures[key].second;
  };
  EXPECT_EQ(figures["full all"].second, 75);
  EXPECT_GE(rate("full all"), 0.60);
  EXPECT_LE(rate("palm-3cm-back all"), 0.15);
}

}  // namespace

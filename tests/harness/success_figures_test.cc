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

// Held / evaluated per "variant object" and "variant all" for one preset.
std::map<std::string, std::pair<int, int>> Figures(const std::string& preset, const fs::path& out) {
  // 25 evenly spaced grasps of each sample object (75 of the 699), both ways.
  gd::harness::Suite suite =
      gd::harness::LoadSuite(fs::path(GD_SOURCE_DIR) / "benchmarks/dexgraspnet_sample.yaml",
                             {"benchmarks.0.grasps_per_object=25", "protocol=" + preset});
  gd::harness::RunOptions options;
  options.out = out;
  options.threads = 2;
  options.progress = false;
  gd::harness::RunSuite(suite, options);
  std::map<std::string, std::pair<int, int>> figures;
  for (const gd::results::TrialRecord& r :
       gd::results::RunStore::Open(out / "results.sqlite").LoadAll()) {
    EXPECT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    for (const std::string& key : {r.variant + " " + r.object, r.variant + " all"}) {
      figures[key].first += r.status == gd::results::TrialStatus::kSuccess;
      figures[key].second += 1;
    }
  }
  for (const auto& [key, f] : figures) {
    std::printf("[ figure   ] %s %s: %d/%d = %.3f\n", preset.c_str(), key.c_str(), f.first,
                f.second, double(f.first) / f.second);
  }
  return figures;
}

double Rate(std::map<std::string, std::pair<int, int>>& figures, const std::string& key) {
  return double(figures[key].first) / figures[key].second;
}

TEST(SuccessFiguresTest, ReleasedGraspsHoldAndDisplacedOnesDoNot) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("figures");
  // DexGraspNet's own rule (contact at the end), under which its authors
  // validated these grasps: most hold.
  auto isaac = Figures("dexgraspnet-isaac", dir.path() / "isaac");
  EXPECT_EQ(isaac["full all"].second, 75);
  EXPECT_GE(Rate(isaac, "full all"), 0.60);
  EXPECT_LE(Rate(isaac, "palm-3cm-back all"), 0.15);
  // Bounded motion (5 cm, 15° from the grasp as given, the squeeze
  // included): with version 4's squeeze most released grasps still hold and
  // the displaced ones do not (version 3's squeeze flung them: 8 %).
  auto bounded = Figures("dexgraspnet", dir.path() / "bounded");
  EXPECT_GE(Rate(bounded, "full all"), 0.5);
  EXPECT_LE(Rate(bounded, "palm-3cm-back all"), 0.15);
}

}  // namespace

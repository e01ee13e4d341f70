// `gdbench nightly`: each night is appended to the history with its summary;
// a night is compared trial by trial with the last night of the same suite
// and config, and a significant drop exits 3.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>

#include "results/history.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

constexpr char kChromium[] = "/usr/bin/chromium";

int Nightly(const fs::path& suite, const fs::path& history, const fs::path& out,
            const fs::path& log) {
  const int status = std::system(fmt::format("'{}' nightly '{}' --history '{}' --out '{}' "
                                             "--no-progress > '{}' 2>&1",
                                             GD_GDBENCH, suite.string(), history.string(),
                                             out.string(), log.string())
                                     .c_str());
  return WEXITSTATUS(status);
}

TEST(NightlyTest, NightsAreRecordedComparedAndADropExitsThree) {
  gd::testing::ScratchDir dir("nightly");
  const fs::path suite = dir.path() / "nightly.yaml", history = dir.path() / "history.sqlite",
                 log = dir.path() / "log.txt";
  gd::testing::WriteFile(suite, R"(suite: nightly-test
benchmarks: [{name: mini, split: mini}]
hands: [allegro]
methods: [heuristic-palm-facing]
protocol: {name: dexgraspnet, test_time: 0.3, settle_time: 0.1}
render: {enabled: true, width: 160, height: 120, cameras: [front]}
)");
  // The first night has nothing to compare with; the second the same trials.
  ASSERT_EQ(Nightly(suite, history, dir.path() / "n1", log), 0) << gd::testing::ReadFile(log);
  EXPECT_NE(gd::testing::ReadFile(log).find("not compared: no earlier night"), std::string::npos);
  ASSERT_EQ(Nightly(suite, history, dir.path() / "n2", log), 0) << gd::testing::ReadFile(log);
  EXPECT_NE(gd::testing::ReadFile(log).find("compared with night 1, 0 significant"),
            std::string::npos)
      << gd::testing::ReadFile(log);

  // Night 2 as a better build would have run it: every trial held. Night 3
  // (this build again) is then a significant drop.
  gd::results::RunStore store = gd::results::RunStore::Open(dir.path() / "n2/results.sqlite");
  std::vector<gd::results::TrialRecord> records = store.LoadAll();
  int held = 0;
  for (auto& r : records) {
    held += r.metrics.at("success") == 1;
    r.metrics["success"] = 1;
    r.outcome = "held";
  }
  store.PutBatch(records);
  ASSERT_LT(held + 6, static_cast<int>(records.size()));  // enough clusters to tell
  EXPECT_EQ(Nightly(suite, history, dir.path() / "n3", log), 3) << gd::testing::ReadFile(log);
  EXPECT_NE(gd::testing::ReadFile(log).find("regression"), std::string::npos);

  const std::vector<gd::results::Night> nights = gd::results::RunHistory::Open(history).Nights();
  ASSERT_EQ(nights.size(), 3u);
  EXPECT_FALSE(nights[0].compared_with);
  EXPECT_EQ(nights[1].compared_with, nights[0].id);
  EXPECT_EQ(nights[2].compared_with, nights[1].id);
  EXPECT_EQ(nights[1].regressions, 0);
  EXPECT_EQ(nights[2].regressions, 1);
  EXPECT_EQ(nights[2].suite, "nightly-test");
  EXPECT_EQ(nights[2].config_hash, nights[0].config_hash);
  EXPECT_EQ(nights[2].run_dir, fs::absolute(dir.path() / "n3"));
  EXPECT_EQ(nights[2].summary.at("rows").size(), 1u);  // one group: mini, allegro, the heuristic

  // A night already recorded is not run again into its folder.
  EXPECT_EQ(Nightly(suite, history, dir.path() / "n3", log), 2);
  EXPECT_NE(gd::testing::ReadFile(log).find("night 3"), std::string::npos);
  EXPECT_EQ(gd::results::RunHistory::Open(history).Nights().size(), 3u);
  // A file that is not a history is refused, untouched.
  EXPECT_EQ(Nightly(suite, dir.path() / "n1/results.sqlite", dir.path() / "n4", log), 2)
      << gd::testing::ReadFile(log);
  EXPECT_NE(gd::testing::ReadFile(log).find("not a nightly history"), std::string::npos);

  // The dashboard over the three nights: one trend, the latest night's drop
  // flagged, with the renders of the trials that held the night before.
  const fs::path page = dir.path() / "dashboard";
  ASSERT_EQ(std::system(fmt::format("'{}' dashboard '{}' --out '{}' > '{}' 2>&1", GD_GDBENCH,
                                    history.string(), page.string(), log.string())
                            .c_str()),
            0)
      << gd::testing::ReadFile(log);
  const std::string html = gd::testing::ReadFile(page / "index.html");
  EXPECT_NE(html.find("trend_0.svg"), std::string::npos);
  EXPECT_EQ(html.find("trend_1.svg"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"regression\">"), std::string::npos);
  EXPECT_NE(html.find("../n3/renders/"), std::string::npos) << html;
  EXPECT_NE(gd::testing::ReadFile(page / "trend_0.svg").find("<svg"), std::string::npos);

  // And as a reader's browser shows it.
  if (!fs::exists(kChromium)) {
    const std::string why = fmt::format("{} is absent: scripts/setup.sh installs it", kChromium);
    if (std::getenv("CI") != nullptr) FAIL() << why;
    GTEST_SKIP() << why;
  }
  const fs::path browser = fs::path(GD_SOURCE_DIR) / "tests/harness/browser";
  const char* keep = std::getenv("GD_DASHBOARD_SCREENSHOT");
  const fs::path screenshot = keep ? fs::path(keep) : dir.path() / "dashboard.png";
  ASSERT_EQ(
      std::system(fmt::format("node '{}' '{}' 1 1 '{}' > '{}' 2>&1",
                              (browser / "dashboard_test.mjs").string(),
                              (page / "index.html").string(), screenshot.string(), log.string())
                      .c_str()),
      0)
      << gd::testing::ReadFile(log);
  EXPECT_TRUE(fs::is_regular_file(screenshot));
}

}  // namespace

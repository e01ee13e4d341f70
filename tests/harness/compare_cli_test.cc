#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>

#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

// A run folder whose store holds `n` trials of one group, the first
// `successes` of them held.
void WriteRun(const fs::path& dir, int n, int successes) {
  fs::create_directories(dir);
  gd::results::RunStore store = gd::results::RunStore::Open(dir / "results.sqlite");
  std::vector<gd::results::TrialRecord> records;
  for (int i = 0; i < n; ++i) {
    gd::results::TrialRecord r;
    r.trial_id = fmt::format("{:016x}", i);
    r.config_hash = "c";
    r.benchmark = r.split = "mini";
    r.hand = "shadow";
    r.method = "graspdreamer";
    r.variant = "full";
    r.demos = "clean";
    r.object = fmt::format("o{}", i);
    r.task = "t";
    const bool held = i < successes;
    r.status = held ? gd::results::TrialStatus::kSuccess : gd::results::TrialStatus::kFailed;
    r.outcome = held ? "held" : "dropped";
    r.metrics["success"] = held ? 1 : 0;
    records.push_back(r);
  }
  store.PutBatch(records);
}

int Compare(const fs::path& a, const fs::path& b, const fs::path& out) {
  const int status = std::system(fmt::format("'{}' compare '{}' '{}' > '{}' 2>&1", GD_GDBENCH,
                                             a.string(), b.string(), out.string())
                                     .c_str());
  return WEXITSTATUS(status);
}

TEST(CompareCliTest, ExitsThreeOnASignificantRegressionOnly) {
  gd::testing::ScratchDir dir("compare_cli");
  WriteRun(dir.path() / "good", 12, 10);
  WriteRun(dir.path() / "bad", 12, 2);
  WriteRun(dir.path() / "same", 12, 9);
  const fs::path out = dir.path() / "out.txt";
  EXPECT_EQ(Compare(dir.path() / "good", dir.path() / "bad", out), 3);
  EXPECT_NE(gd::testing::ReadFile(out).find("regression"), std::string::npos);
  EXPECT_EQ(Compare(dir.path() / "bad", dir.path() / "good", out), 0);  // an improvement
  EXPECT_EQ(Compare(dir.path() / "good", dir.path() / "same", out),
            0);                                                 // one pair apart: not significant
  EXPECT_EQ(Compare(dir.path() / "good", dir.path(), out), 2);  // not a run folder
  EXPECT_NE(gd::testing::ReadFile(out).find("results.sqlite"), std::string::npos);
}

}  // namespace

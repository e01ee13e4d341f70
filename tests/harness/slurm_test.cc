// `gdbench submit --slurm`: the job array and merge scripts, submitted with
// sbatch (here a stand-in on PATH that records its calls: no Slurm daemon
// runs in these tests), and the scripts run as Slurm runs them, one task
// killed and run again (a requeue), the merge giving every trial once.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <set>

#include "harness/runner.h"
#include "harness/suite.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::testing::ReadFile;
using gd::testing::WriteFile;

int Shell(const std::string& command, const fs::path& log) {
  return WEXITSTATUS(std::system(fmt::format("{} > '{}' 2>&1", command, log.string()).c_str()));
}

TEST(SlurmSubmit, ScriptsSubmitRunResumeAndMerge) {
  gd::testing::ScratchDir dir("slurm");
  const fs::path suite = dir.path() / "suite.yaml", log = dir.path() / "log.txt",
                 out = dir.path() / "out";
  WriteFile(suite, R"(suite: slurm-test
benchmarks: [{name: mini, split: mini, objects: [mini-mug, mini-hammer, mini-knife]}]
hands: [allegro]
methods: [heuristic-palm-facing]
protocol: {name: dexgraspnet, test_time: 0.3, settle_time: 0.1}
)");
  const std::string submit = fmt::format(
      "'{}' submit '{}' --slurm --shards 3 --out '{}' "
      "--partition debug --cpus-per-task 2",
      GD_GDBENCH, suite.string(), out.string());
  ASSERT_EQ(Shell(submit + " --dry-run", log), 0) << ReadFile(log);
  const std::string dry = ReadFile(log);
  for (const char* line : {"#SBATCH --array=0-2", "#SBATCH --partition=debug", "#SBATCH --requeue",
                           "#SBATCH --cpus-per-task=2", "--shard \"$shard/3\" --threads 2",
                           "--dependency=afterok:<array job>"})
    EXPECT_NE(dry.find(line), std::string::npos) << line << "\n" << dry;
  EXPECT_FALSE(fs::exists(out / "slurm"));  // a dry run writes nothing

  // sbatch as a stand-in that records its arguments and answers job ids.
  const fs::path bin = dir.path() / "bin";
  WriteFile(bin / "sbatch",
            "#!/bin/sh\necho \"$@\" >> \"$(dirname \"$0\")/calls\"\n"
            "n=$(wc -l < \"$(dirname \"$0\")/calls\")\necho \"$((4241 + n));cluster\"\n");
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  ASSERT_EQ(Shell(fmt::format("PATH='{}':\"$PATH\" {}", bin.string(), submit), log), 0)
      << ReadFile(log);
  EXPECT_NE(ReadFile(log).find("job array 4242 (3 shards) and merge job 4243"), std::string::npos)
      << ReadFile(log);
  const std::string calls = ReadFile(bin / "calls");
  EXPECT_NE(calls.find("--parsable " + (out / "slurm/array.sbatch").string()), std::string::npos)
      << calls;
  EXPECT_NE(calls.find("--dependency=afterok:4242 " + (out / "slurm/merge.sbatch").string()),
            std::string::npos)
      << calls;
  // Without sbatch on PATH: a clear error, nothing submitted.
  EXPECT_EQ(Shell(fmt::format("PATH=/nonexistent {}", submit), log), 2);
  EXPECT_NE(ReadFile(log).find("sbatch is not on PATH"), std::string::npos) << ReadFile(log);

  // The tasks as Slurm runs them; task 1 killed early, then requeued (run again).
  const fs::path array = out / "slurm/array.sbatch";
  Shell(fmt::format("SLURM_ARRAY_TASK_ID=1 timeout -s KILL 1 bash '{}'", array.string()), log);
  for (int task = 0; task < 3; ++task)
    ASSERT_EQ(Shell(fmt::format("SLURM_ARRAY_TASK_ID={} bash '{}'", task, array.string()), log), 0)
        << ReadFile(log);
  ASSERT_EQ(Shell(fmt::format("bash '{}'", (out / "slurm/merge.sbatch").string()), log), 0)
      << ReadFile(log);
  const auto merged = gd::results::RunStore::Open(out / "merged/results.sqlite").LoadAll();
  const auto trials = gd::harness::ExpandTrials(gd::harness::LoadSuite(suite, {}));
  std::set<std::string> ids;
  for (const auto& r : merged) ids.insert(r.trial_id);
  EXPECT_EQ(merged.size(), trials.size());
  EXPECT_EQ(ids.size(), trials.size());
}

}  // namespace

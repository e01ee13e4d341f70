// `gdbench submit --slurm`: the job array and merge scripts, submitted with
// sbatch (first a stand-in on PATH that records its calls, the scripts run
// as Slurm runs them), then on a real single-node Slurm started by the test
// (slurm_cluster.sh): one task requeued while it runs, the merge giving
// every trial once.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <set>
#include <thread>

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

// stdout and stderr of `command`, and its exit status.
std::pair<std::string, int> Capture(const std::string& command) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  return {out, WEXITSTATUS(pclose(pipe))};
}

// A private Slurm (munged, slurmctld, slurmd), stopped and removed on scope exit.
class SlurmCluster {
 public:
  SlurmCluster() {
    auto [out, rc] =
        Capture(fmt::format("bash '{}/tests/harness/slurm_cluster.sh' start", GD_SOURCE_DIR));
    status_ = rc;
    while (!out.empty() && out.back() == '\n') out.pop_back();
    if (rc == 0) {
      dir_ = out.substr(out.rfind('\n') + 1);
      setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    } else {
      reason_ = out;
    }
  }
  ~SlurmCluster() {
    if (status_ == 0)
      Capture(fmt::format("bash '{}/tests/harness/slurm_cluster.sh' stop '{}'", GD_SOURCE_DIR,
                          dir_.string()));
    unsetenv("SLURM_CONF");
  }
  int status() const { return status_; }
  const std::string& reason() const { return reason_; }
  std::string Logs() const {
    std::string logs;
    for (const char* name : {"slurmctld.log", "slurmd.log"})
      logs += fmt::format("--- {}\n{}", name, ReadFile(dir_ / name));
    return logs;
  }
  // `scontrol show job ID`'s value of `key` (e.g. JobState), "" when absent.
  static std::string JobField(const std::string& job, const std::string& key) {
    const std::string shown = Capture("scontrol show job " + job).first;
    std::smatch match;
    if (!std::regex_search(shown, match, std::regex("\\b" + key + "=(\\S+)"))) return "";
    return match[1];
  }

 private:
  int status_ = 0;
  std::string reason_;
  fs::path dir_;
};

template <typename Predicate>
bool WaitFor(double seconds, Predicate done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(SlurmCluster, ArrayRunsATaskRequeuedMidShardResumesAndTheMergeHasEveryTrialOnce) {
  SlurmCluster cluster;
  if (cluster.status() == 3) GTEST_SKIP() << cluster.reason();
  ASSERT_EQ(cluster.status(), 0) << cluster.reason();

  gd::testing::ScratchDir dir("slurm_cluster");
  const fs::path suite = dir.path() / "suite.yaml", out = dir.path() / "out";
  // Two shards of 33 trials, about 10 s each: long enough to requeue one mid-shard.
  WriteFile(suite, R"(suite: slurm-cluster-test
benchmarks: [{name: mini, split: mini}]
hands: [allegro, shadow]
methods: [heuristic-palm-facing]
protocol: dexgraspnet
seeds: 3
)");
  const auto [submitted, rc] = Capture(fmt::format("'{}' submit '{}' --slurm --shards 2 --out '{}'",
                                                   GD_GDBENCH, suite.string(), out.string()));
  ASSERT_EQ(rc, 0) << submitted;
  std::smatch ids;
  ASSERT_TRUE(
      std::regex_search(submitted, ids, std::regex(R"(job array (\d+) .* merge job (\d+))")))
      << submitted;
  const std::string array = ids[1], merge = ids[2], task = array + "_1";

  // Requeue task 1 once it has stored a trial: Slurm kills it and queues it
  // again. A requeued job waits 120 s before it may start (Slurm's fixed
  // delay); StartTime=now lifts the wait, as an operator would.
  std::size_t stored_before = 0;
  const bool part_done = WaitFor(120, [&] {
    if (!fs::exists(out / "shard_1/results.sqlite")) return false;
    try {
      stored_before =
          gd::results::RunStore::Open(out / "shard_1/results.sqlite").FinishedIds().size();
    } catch (const std::exception&) {  // the shard is writing: look again
      return false;
    }
    return stored_before > 0;
  });
  ASSERT_TRUE(part_done) << cluster.Logs();
  const auto [requeued, requeue_rc] = Capture("scontrol requeue " + task);
  ASSERT_EQ(requeue_rc, 0) << requeued;
  ASSERT_TRUE(WaitFor(30, [&] { return SlurmCluster::JobField(task, "JobState") == "PENDING"; }))
      << SlurmCluster::JobField(task, "JobState");
  const auto [released, release_rc] = Capture("scontrol update jobid=" + task + " StartTime=now");
  ASSERT_EQ(release_rc, 0) << released;

  const bool merged_done = WaitFor(300, [&] {
    const std::string state = SlurmCluster::JobField(merge, "JobState");
    return state == "COMPLETED" || state == "FAILED" || state == "CANCELLED";
  });
  ASSERT_TRUE(merged_done) << "merge job " << SlurmCluster::JobField(merge, "JobState") << "\n"
                           << cluster.Logs();
  EXPECT_EQ(SlurmCluster::JobField(merge, "JobState"), "COMPLETED")
      << ReadFile(out / "slurm/merge.log");
  EXPECT_EQ(SlurmCluster::JobField(task, "Restarts"), "1");

  // The requeued task's log holds its killed run (no summary) and the run
  // that resumed: some trials already done, the rest run.
  const std::string shard_log = ReadFile(out / "slurm/shard_1.log");
  std::smatch resumed;
  ASSERT_TRUE(std::regex_search(
      shard_log, resumed, std::regex(R"((\d+) in this shard, (\d+) already done, (\d+) run)")))
      << shard_log;
  const int in_shard = std::stoi(resumed[1]), already = std::stoi(resumed[2]);
  EXPECT_EQ(in_shard, 33);
  EXPECT_GE(already, static_cast<int>(stored_before));
  EXPECT_LT(already, in_shard) << "the task finished before the requeue reached it";
  EXPECT_EQ(std::stoi(resumed[3]), in_shard - already);

  const auto merged = gd::results::RunStore::Open(out / "merged/results.sqlite").LoadAll();
  const auto trials = gd::harness::ExpandTrials(gd::harness::LoadSuite(suite, {}));
  std::set<std::string> merged_ids;
  for (const auto& r : merged) merged_ids.insert(r.trial_id);
  EXPECT_EQ(trials.size(), 66u);
  EXPECT_EQ(merged.size(), trials.size());
  EXPECT_EQ(merged_ids.size(), trials.size());
}

}  // namespace

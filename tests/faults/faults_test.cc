// What the harness promises when things go wrong (README, "What the harness
// promises"), checked on the real command line.

#include <fcntl.h>
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// `gdbench ARGS` in `dir` through /bin/sh (ARGS is shell text), with
// `prefix` run first in the same shell (limits, traps).
Outcome Gdbench(const fs::path& dir, const std::string& args, const std::string& prefix = "") {
  const fs::path log = dir / "gdbench.log";
  const std::string command =
      fmt::format("cd '{}' && {} '{}' {} > '{}' 2>&1", dir.string(),
                  prefix.empty() ? "" : prefix + ";", GD_GDBENCH, args, log.string());
  const int status = std::system(fmt::format("/bin/sh -c \"{}\"", command).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, gd::testing::ReadFile(log)};
}

constexpr char kHeuristicSuite[] =
    "suite: faults\nbenchmarks: [{name: mini, split: mini}]\n"
    "hands: [allegro, shadow, robotiq-2f85]\nmethods: [heuristic-palm-facing]\n";

// A disk that fills mid-run (here each file is capped at 100 kB with the
// shell's `ulimit -f`, which fails the store's writes as a full disk does):
// the run stops with exit 1 and a message naming the store, keeps what it
// stored intact, and a rerun resumes to the whole suite without duplicates.
TEST(FaultsTest, AStoreThatCannotBeWrittenStopsTheRunAndKeepsWhatItStored) {
  gd::testing::ScratchDir dir("faults_full");
  gd::testing::WriteFile(dir.path() / "s.yaml", kHeuristicSuite);
  const Outcome full =
      Gdbench(dir.path(), "run s.yaml --out out --no-progress", "ulimit -f 200; trap '' XFSZ");
  ASSERT_EQ(full.exit_code, 1) << full.output;
  EXPECT_THAT(full.output, HasSubstr("the results store could not be written, so the run stopped"));
  EXPECT_THAT(full.output, HasSubstr("out/results.sqlite"));
  size_t kept = 0;
  {
    const auto records = gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll();
    kept = records.size();
  }
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, 33u);
  const Outcome resumed = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(fmt::format("{} already done", kept)));
  const auto records = gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll();
  std::set<std::string> ids;
  for (const auto& r : records) ids.insert(r.trial_id);
  EXPECT_EQ(records.size(), 33u);
  EXPECT_EQ(ids.size(), 33u);
}

// One writer per run folder: while another process holds the run's lock, a
// second run exits 2 naming the holder, and writes nothing.
TEST(FaultsTest, ASecondRunIntoAFolderInUseIsRefusedNamingTheHolder) {
  gd::testing::ScratchDir dir("faults_lock");
  gd::testing::WriteFile(dir.path() / "s.yaml", kHeuristicSuite);
  fs::create_directories(dir.path() / "out");
  const int fd = ::open((dir.path() / "out/run.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string holder = "pid 4242 on test-host\n";
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), static_cast<ssize_t>(holder.size()));
  const Outcome second = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_THAT(second.output, HasSubstr("another gdbench run is writing into this folder"));
  EXPECT_THAT(second.output, HasSubstr("pid 4242 on test-host"));
  EXPECT_FALSE(fs::exists(dir.path() / "out/results.sqlite"));
  ::close(fd);  // the lock goes with the descriptor, as it would with a killed holder
  gd::testing::WriteFile(
      dir.path() / "one.yaml",
      "suite: one\nbenchmarks: [{name: mini, split: mini, objects: [mini-mug]}]\n"
      "hands: [allegro]\nmethods: [heuristic-palm-facing]\n");
  EXPECT_EQ(Gdbench(dir.path(), "run one.yaml --out out1 --no-progress").exit_code, 0);
}

// Configuration mistakes end the run before any trial, exit 2, with the file,
// the key (or the argument) and what was expected.
TEST(FaultsTest, ConfigurationMistakesExitTwoNamingTheKey) {
  gd::testing::ScratchDir dir("faults_config");
  const std::string mini = "benchmarks: [{name: mini, split: mini, objects: [mini-mug]}]\n";
  struct Case {
    std::string suite, args, expected;
  };
  const Case cases[] = {
      {mini + "hands: [{name: robotiq-2f85}]\nmethods: [heuristic-palm-facing]\n", "",
       "s.yaml: line 3: key 'hands.0.source': missing: expected a built-in hand or a file"},
      {mini + "hands: [allegro]\nmethods: [{demos: \\\"synthetic:clean\\\"}]\n", "",
       "s.yaml: line 4: key 'methods.0.name': missing: expected a method name"},
      {mini + "hands: [nohand]\nmethods: [heuristic-palm-facing]\n", "",
       "s.yaml: key 'hands.0' (nohand): hand 'nohand': neither a built-in hand"},
      {mini + "hands: [missing.urdf]\nmethods: [heuristic-palm-facing]\n", "",
       "key 'hands.0' (missing):"},
      {"benchmarks: [{name: mini, split: mini, objects: [mini-nothing]}]\nhands: [allegro]\n"
       "methods: [heuristic-palm-facing]\n",
       "", "key 'benchmarks.0.objects': 'mini-nothing' gives no trial"},
      {mini + "hands: [allegro]\nhands: [shadow]\nmethods: [heuristic-palm-facing]\n", "",
       "s.yaml: line 4: key 'hands': given twice"},
      {mini + "hands: [allegro]\nmethods: [{name: graspdreamer, demos: \\\"folder:nothere\\\"}]\n",
       "", "key 'methods.0.demos': "},
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n", "hands.0.kp=-3",
       "override 'hands.0.kp=-3' (command line): key 'hands.0.kp': expected a number in (0, 1e6]"},
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n", "--shard 0/2/3",
       "--shard: expected I/N (e.g. 0/4), found '0/2/3'"},
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n", "--shard 1x/2",
       "--shard: expected I/N (e.g. 0/4), found '1x/2'"},
  };
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.expected);
    const fs::path case_dir = dir.path() / std::to_string(n++);
    fs::create_directories(case_dir);
    gd::testing::WriteFile(case_dir / "s.yaml", "suite: s\n" + c.suite);
    const Outcome outcome =
        Gdbench(case_dir, fmt::format("run s.yaml --out out --no-progress {}", c.args));
    EXPECT_EQ(outcome.exit_code, 2) << outcome.output;
    EXPECT_THAT(outcome.output, HasSubstr(c.expected));
  }
  // The README's own override on a suite whose hands are bare names.
  const fs::path kp = dir.path() / "kp";
  fs::create_directories(kp);
  gd::testing::WriteFile(
      kp / "s.yaml", "suite: s\n" + mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n");
  const Outcome with_kp = Gdbench(kp, "run s.yaml --out out --no-progress hands.0.kp=10");
  EXPECT_EQ(with_kp.exit_code, 0) << with_kp.output;
  // Empty paths would mean the current folder.
  EXPECT_THAT(Gdbench(kp, "run s.yaml --out ''").output, HasSubstr("--out: an empty path"));
  const Outcome empty_mini = Gdbench(kp, "assets make-mini ''");
  EXPECT_EQ(empty_mini.exit_code, 2);
  EXPECT_THAT(empty_mini.output, HasSubstr("DIR: an empty path"));
}

// `eval` builds its suite as a YAML tree: quotes and backslashes in paths
// reach the readers as they are.
TEST(FaultsTest, EvalTakesPathsWithQuotesAndBackslashes) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("faults_eval");
  const fs::path odd = dir.path() / "we\"ird\\dir";
  fs::create_directory_symlink(gd::testing::SharedDataDir() / "dexgraspnet_sample", odd);
  const fs::path hand = gd::testing::SharedDataDir() / "hands/dexgraspnet_shadow";
  const Outcome outcome = Gdbench(
      dir.path(),
      fmt::format("eval --root 'we\\\"ird\\\\dir' --hand '{}' --asset-root '{}' "
                  "--grasps-per-object 1 --out out --no-progress protocol.test_time=0.3",
                  (hand / "shadow_hand_wrist_free.xml").string(), (hand / "meshes").string()));
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output;
  EXPECT_THAT(outcome.output, HasSubstr("3 trials in the suite"));
}

// Whether `pid` is a live process (a zombie waiting for its reaper is not).
bool Alive(pid_t pid) {
  std::ifstream stat(fmt::format("/proc/{}/stat", pid));
  std::string text;
  if (!std::getline(stat, text)) return false;
  const size_t paren = text.rfind(')');
  return paren == std::string::npos || paren + 2 >= text.size() || text[paren + 2] != 'Z';
}

// SIGTERM to a run whose providers hang: it stops within seconds, kills the
// providers' process groups (the children that ignore SIGTERM included),
// discards the trials in flight, keeps the store and exits 128 + 15.
TEST(FaultsTest, SigtermStopsARunAndLeavesNoProviderBehind) {
  gd::testing::ScratchDir dir("faults_sigterm");
  const fs::path pids = dir.path() / "provider_pids";
  gd::testing::WriteFile(
      dir.path() / "hang.yaml",
      fmt::format("generator: {{command: [/bin/sh, \"{}\", \"{}\"], timeout_s: 300, retries: 0}}\n",
                  (fs::path(GD_SOURCE_DIR) / "tests/harness/providers/hang.sh").string(),
                  pids.string()));
  gd::testing::WriteFile(dir.path() / "s.yaml",
                         "suite: s\nbenchmarks: [{name: mini, split: mini}]\nhands: [allegro]\n"
                         "methods: [{name: graspdreamer, demos: \"providers:hang.yaml\"}]\n");
  const pid_t run = fork();
  ASSERT_GE(run, 0);
  if (run == 0) {
    ::chdir(dir.path().c_str());
    const int log = ::open("gdbench.log", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(log, 1);
    ::dup2(log, 2);
    ::execl(GD_GDBENCH, GD_GDBENCH, "run", "s.yaml", "--out", "out", "--threads", "2",
            "--no-progress", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<pid_t> children;
  for (int i = 0; i < 600 && children.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(pids);
    for (pid_t pid; in >> pid;) children.push_back(pid);
  }
  ASSERT_FALSE(children.empty()) << gd::testing::ReadFile(dir.path() / "gdbench.log");
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(run, SIGTERM), 0);
  int status = 0;
  pid_t waited = 0;
  while ((waited = ::waitpid(run, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - sent < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (waited == 0) ::kill(run, SIGKILL);
  ASSERT_EQ(waited, run) << "the run did not stop within 30 s";
  const std::string log = gd::testing::ReadFile(dir.path() / "gdbench.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << log;
  EXPECT_THAT(log, HasSubstr("stopped by signal 15: 0 trials stored"));
  for (int i = 0; i < 40 && std::any_of(children.begin(), children.end(), Alive); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (pid_t child : children) EXPECT_FALSE(Alive(child)) << "provider child " << child;
  EXPECT_TRUE(gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll().empty());
}

}  // namespace

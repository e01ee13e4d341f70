// What the harness promises when things go wrong (README, "What the harness
// promises"), checked on the real command line.

#include <fcntl.h>
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "results/run_dir.h"
#include "results/run_store.h"
#include "results/summary.h"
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

// `script` (shell text) run by /bin/sh in `dir`, from a file, so that it
// needs no quoting for a second shell.
Outcome Shell(const fs::path& dir, const std::string& script) {
  const fs::path log = dir / "shell.log";
  gd::testing::WriteFile(dir / "command.sh", script + "\n");
  const int status = std::system(
      fmt::format("cd '{}' && /bin/sh command.sh > '{}' 2>&1", dir.string(), log.string()).c_str());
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
      // A sequence as a mapping's key (suite_fuzz found it escaping as a YAML exception).
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n? [a, b]\n: 1\n", "",
       "s.yaml: line 5: expected names as keys, found the key '[a, b]'"},
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\nseeds: 0\n", "",
       "s.yaml: line 5: key 'seeds': expected an integer in [1, 1000], found 0"},
      {mini + "hands: [allegro]\nmethods: [heuristic-palm-facing]\n", "seeds=5000",
       "override 'seeds=5000' (command line): key 'seeds': expected an integer in [1, 1000], "
       "found 5000"},
      {mini + "hands: [allegro]\nmethods: [{name: heuristic-palm-facing, palm_backoff: 5}]\n", "",
       "s.yaml: line 4: key 'methods.0.palm_backoff': expected a number in [-0.1, 0.1] m, "
       "found 5"},
      {mini + "hands: [allegro]\nmethods: [{name: graspdreamer, demo_strength: .nan}]\n", "",
       "key 'methods.0.demo_strength': expected a number in [0, 10], found .nan"},
      {"benchmarks: [{name: mini, split: mini, grasps_per_object: -1}]\nhands: [allegro]\n"
       "methods: [heuristic-palm-facing]\n",
       "", "key 'benchmarks.0.grasps_per_object': expected an integer in [0, 100000], found -1"},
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

std::string SummaryWithoutTimings(const fs::path& dir) {
  return gd::results::WithoutTimings(gd::results::SummarizeRun(dir)).dump(1);
}

// `gdbench run` started in `dir` with its output in gdbench.log; returns its pid.
pid_t StartRun(const fs::path& dir, const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  ::chdir(dir.c_str());
  const int log = ::open("gdbench.log", O_WRONLY | O_CREAT | O_APPEND, 0644);
  ::dup2(log, 1);
  ::dup2(log, 2);
  std::vector<char*> argv = {const_cast<char*>(GD_GDBENCH), const_cast<char*>("run")};
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  ::execv(GD_GDBENCH, argv.data());
  ::_exit(127);
}

// SIGKILL ten times at random moments (start-up, mid-trial, mid-commit,
// while writing the summary), then a run to the end: the same summary as an
// unbroken run, every trial once, no journal left behind.
TEST(FaultsTest, TenKillsAtRandomMomentsThenAResumeGiveTheUnbrokenRunsSummary) {
  gd::testing::ScratchDir dir("faults_kill");
  gd::testing::WriteFile(dir.path() / "s.yaml", kHeuristicSuite);
  const std::vector<std::string> args = {"s.yaml", "--out", "out", "--no-progress"};
  ASSERT_EQ(Gdbench(dir.path(), "run s.yaml --out whole --no-progress").exit_code, 0);

  std::mt19937 random(16);
  std::uniform_int_distribution<int> delay_ms(20, 1500);
  std::vector<size_t> stored_after_kill;
  for (int kill = 0; kill < 10; ++kill) {
    const pid_t run = StartRun(dir.path(), args);
    ASSERT_GT(run, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    ::kill(run, SIGKILL);
    ::waitpid(run, nullptr, 0);
    const fs::path store = dir.path() / "out/results.sqlite";
    stored_after_kill.push_back(
        fs::exists(store) ? gd::results::RunStore::Open(store).FinishedIds().size() : 0);
  }
  // The kills landed before the end: some trials were still to run.
  EXPECT_LT(stored_after_kill.back(), 33u) << "every kill came after the run had finished";
  EXPECT_TRUE(std::is_sorted(stored_after_kill.begin(), stored_after_kill.end()))
      << "a kill lost stored trials";

  const Outcome resumed = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(fmt::format("{} already done", stored_after_kill.back())));
  const auto records = gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll();
  std::set<std::string> ids;
  for (const auto& r : records) ids.insert(r.trial_id);
  EXPECT_EQ(records.size(), 33u);
  EXPECT_EQ(ids.size(), 33u);
  EXPECT_FALSE(fs::exists(dir.path() / "out/results.sqlite-journal"));
  EXPECT_EQ(SummaryWithoutTimings(dir.path() / "whole"), SummaryWithoutTimings(dir.path() / "out"));
}

// Another process holding the store's exclusive lock past the writer's 10 s
// wait: the run stops with exit 1 naming the store, keeps what it stored, and
// a rerun once the lock is gone finishes the suite without duplicates.
TEST(FaultsTest, AStoreLockedByAnotherProcessStopsTheRunAndKeepsWhatItStored) {
  gd::testing::ScratchDir dir("faults_locked");
  gd::testing::WriteFile(dir.path() / "s.yaml", kHeuristicSuite);
  const fs::path store = dir.path() / "out/results.sqlite";
  const pid_t run = StartRun(dir.path(), {"s.yaml", "--out", "out", "--no-progress"});
  ASSERT_GT(run, 0);
  size_t stored = 0;
  for (int i = 0; i < 600 && stored < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (fs::exists(store)) stored = gd::results::RunStore::Open(store).FinishedIds().size();
    } catch (const std::exception&) {
    }
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 10000);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  int status = 0;
  pid_t waited = 0;
  for (int i = 0; i < 600 && (waited = ::waitpid(run, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const fs::path log = dir.path() / "gdbench.log";
  const auto count = [&] {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, "SELECT count(*) FROM trials", -1, &stmt, nullptr);
    sqlite3_step(stmt);
    const int n = sqlite3_column_int(stmt, 0);
    sqlite3_finalize(stmt);
    return static_cast<size_t>(n);
  };
  const size_t kept = count();
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  if (waited == 0) ::kill(run, SIGKILL);
  ASSERT_EQ(waited, run) << "the run did not stop while the store was locked";
  ASSERT_TRUE(WIFEXITED(status)) << gd::testing::ReadFile(log);
  EXPECT_EQ(WEXITSTATUS(status), 1) << gd::testing::ReadFile(log);
  EXPECT_THAT(gd::testing::ReadFile(log),
              HasSubstr("the results store could not be written, so the run stopped"));
  EXPECT_GE(kept, stored);
  EXPECT_LT(kept, 33u);
  const Outcome resumed = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(fmt::format("{} already done", kept)));
  const auto records = gd::results::RunStore::Open(store).LoadAll();
  std::set<std::string> ids;
  for (const auto& r : records) ids.insert(r.trial_id);
  EXPECT_EQ(records.size(), 33u);
  EXPECT_EQ(ids.size(), 33u);
}

// A store that is not ours to write (random bytes, a torn file, an
// overwritten page, another program's database) is refused with exit 2,
// naming it and how to recover, and is not changed by a byte; `report`
// refuses it too.
TEST(FaultsTest, ADamagedOrForeignStoreIsRefusedAndLeftAsItIs) {
  gd::testing::ScratchDir dir("faults_corrupt");
  gd::testing::WriteFile(dir.path() / "s.yaml",
                         "suite: s\nbenchmarks: [{name: mini, split: mini, objects: [mini-mug]}]\n"
                         "hands: [allegro]\nmethods: [heuristic-palm-facing]\n");
  ASSERT_EQ(Gdbench(dir.path(), "run s.yaml --out good --no-progress").exit_code, 0);
  const std::string good = gd::testing::ReadFile(dir.path() / "good/results.sqlite");
  ASSERT_GT(good.size(), 3 * 4096u);

  std::string foreign_bytes;
  {
    const fs::path foreign = dir.path() / "foreign.sqlite";
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE notes (text TEXT)", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
    foreign_bytes = gd::testing::ReadFile(foreign);
  }
  std::string random_bytes(5000, '\0');
  std::mt19937 random(3);
  for (char& c : random_bytes) c = static_cast<char>(random());
  std::string overwritten_page = good;
  overwritten_page.replace(4096, 16, std::string(16, '\0'));  // page 2: the trials table's root
  struct Case {
    std::string name, bytes, expected;
  };
  const Case cases[] = {
      {"random", random_bytes, "not a readable results store (file is not a database)"},
      {"torn", good.substr(0, 4096), "not a readable results store"},
      {"page", overwritten_page, "the results store is damaged (SQLite's quick_check:"},
      {"foreign", foreign_bytes, "a SQLite database that is not a results store"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    fs::create_directories(dir.path() / c.name);
    const fs::path store = dir.path() / c.name / "results.sqlite";
    gd::testing::WriteFile(store, c.bytes);
    const Outcome run =
        Gdbench(dir.path(), fmt::format("run s.yaml --out {} --no-progress", c.name));
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_THAT(run.output, HasSubstr(c.name + "/results.sqlite: " + c.expected));
    EXPECT_THAT(run.output, HasSubstr("the file was left as it is"));
    EXPECT_EQ(gd::testing::ReadFile(store), c.bytes) << "the store was written to";
    const Outcome report = Gdbench(dir.path(), "report " + c.name);
    EXPECT_EQ(report.exit_code, 2) << report.output;
    EXPECT_THAT(report.output, HasSubstr(c.expected));
    EXPECT_EQ(gd::testing::ReadFile(store), c.bytes);
  }
}

// Read-only folders, made so with a read-only bind mount in a private mount
// namespace (unshare), which also binds root, for whom permissions are no
// bar: a run that cannot create its folder or take its lock exits 1 naming
// the path and the system's reason; a finished run can still be reported.
TEST(FaultsTest, AReadOnlyFolderStopsTheRunNamingThePathAndTheReason) {
  gd::testing::ScratchDir dir("faults_readonly");
  if (std::system("unshare -rm true > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -rm (a user and mount namespace) is not allowed on this machine";
  gd::testing::WriteFile(dir.path() / "s.yaml",
                         "suite: s\nbenchmarks: [{name: mini, split: mini, objects: [mini-mug]}]\n"
                         "hands: [allegro]\nmethods: [heuristic-palm-facing]\n");
  ASSERT_EQ(Gdbench(dir.path(), "run s.yaml --out done --no-progress").exit_code, 0);
  fs::create_directories(dir.path() / "empty");
  const std::string store_before = gd::testing::ReadFile(dir.path() / "done/results.sqlite");
  const auto read_only = [&](const std::string& folder, const std::string& args) {
    return Shell(dir.path(), fmt::format("exec unshare -rm /bin/sh -c \"mount --bind {0} {0} && "
                                         "mount -o remount,bind,ro {0} && exec '{1}' {2}\"",
                                         folder, GD_GDBENCH, args));
  };
  const Outcome no_folder = read_only("empty", "run s.yaml --out empty/out --no-progress");
  EXPECT_EQ(no_folder.exit_code, 1) << no_folder.output;
  EXPECT_THAT(no_folder.output,
              HasSubstr("empty/out: cannot create the run folder: Read-only file system"));
  const Outcome no_lock = read_only("done", "run s.yaml --out done --no-progress");
  EXPECT_EQ(no_lock.exit_code, 1) << no_lock.output;
  EXPECT_THAT(no_lock.output,
              HasSubstr("done/run.lock: cannot open the run lock: Read-only file system"));
  const Outcome report = read_only("done", "report done");
  EXPECT_EQ(report.exit_code, 0) << report.output;
  EXPECT_THAT(report.output, HasSubstr("heuristic-palm-facing"));
  EXPECT_EQ(gd::testing::ReadFile(dir.path() / "done/results.sqlite"), store_before);
}

// A file the run cannot write (here its summary's temporary file is a
// folder) is the system's failure, exit 1 with the system's reason, not bad
// input; the trials stay stored and a rerun finishes the summary.
TEST(FaultsTest, AnOutputFileThatCannotBeWrittenExitsOneWithTheReason) {
  gd::testing::ScratchDir dir("faults_write");
  gd::testing::WriteFile(dir.path() / "s.yaml",
                         "suite: s\nbenchmarks: [{name: mini, split: mini, objects: [mini-mug]}]\n"
                         "hands: [allegro]\nmethods: [heuristic-palm-facing]\n");
  fs::create_directories(dir.path() / "out/summary.json.tmp");
  const Outcome blocked = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  EXPECT_EQ(blocked.exit_code, 1) << blocked.output;
  EXPECT_THAT(blocked.output, HasSubstr("out/summary.json.tmp: cannot write: Is a directory"));
  const size_t stored =
      gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll().size();
  EXPECT_GT(stored, 0u);
  fs::remove(dir.path() / "out/summary.json.tmp");
  const Outcome rerun = Gdbench(dir.path(), "run s.yaml --out out --no-progress");
  EXPECT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_THAT(rerun.output, HasSubstr(fmt::format("{} already done", stored)));
  EXPECT_TRUE(fs::exists(dir.path() / "out/summary.json"));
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

#include "harness/runner.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>

#include "assets/error.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "results/summary.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::harness::ParseSuite;
using gd::harness::RunOptions;
using gd::harness::Suite;

// A small, fast suite over the real sample: 4 grasps per object, short tests.
Suite SampleSuite(const std::string& extra = "") {
  const fs::path data = gd::testing::SharedDataDir();
  const std::string yaml =
      fmt::format(R"(suite: test
benchmarks:
  - {{name: dexgraspnet, root: "{}", split: sample, grasps_per_object: 4}}
hands:
  - {{source: "{}", asset_root: "{}"}}
methods: [dataset]
protocol: {{name: dexgraspnet, test_time: 0.3, settle_time: 0.1}}
{})",
                  (data / "dexgraspnet_sample").string(),
                  (data / "hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml").string(),
                  (data / "hands/dexgraspnet_shadow/meshes").string(), extra);
  return ParseSuite(yaml, "test.yaml", fs::current_path());
}

RunOptions Options(const fs::path& out, int threads = 1) {
  RunOptions options;
  options.out = out;
  options.threads = threads;
  options.progress = false;
  return options;
}

std::string SummaryText(const fs::path& dir) {
  return gd::results::WithoutTimings(gd::results::SummarizeRun(dir)).dump(1);
}

TEST(RunnerTest, TrialIdsAreStableAndSeedsDeriveFromThem) {
  GD_REQUIRE_SHARED_DATA();
  const auto a = gd::harness::ExpandTrials(SampleSuite());
  const auto b = gd::harness::ExpandTrials(SampleSuite());
  ASSERT_EQ(a.size(), 12u);
  std::set<std::string> ids;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].seed, b[i].seed);
    ids.insert(a[i].id);
  }
  EXPECT_EQ(ids.size(), a.size());
  // A different variant is a different trial.
  Suite other = SampleSuite();
  other.methods[0].variant = "other";
  EXPECT_NE(gd::harness::ExpandTrials(other)[0].id, a[0].id);
}

TEST(RunnerTest, ThreadsAndShardsGiveTheSameSummary) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("runner");
  const Suite suite = SampleSuite();
  const auto one = gd::harness::RunSuite(suite, Options(dir.path() / "t1", 1));
  EXPECT_EQ(one.ran, 12);
  gd::harness::RunSuite(suite, Options(dir.path() / "t2", 2));
  EXPECT_EQ(SummaryText(dir.path() / "t1"), SummaryText(dir.path() / "t2"));

  std::vector<fs::path> shards;
  int in_shards = 0;
  for (int i = 0; i < 3; ++i) {
    RunOptions options = Options(dir.path() / fmt::format("s{}", i));
    options.shard_index = i;
    options.shard_count = 3;
    in_shards += gd::harness::RunSuite(suite, options).trials_in_shard;
    shards.push_back(options.out);
  }
  EXPECT_EQ(in_shards, 12);
  gd::results::MergeRuns(shards, dir.path() / "merged");
  EXPECT_EQ(SummaryText(dir.path() / "t1"), SummaryText(dir.path() / "merged"));
  // The summary on disk is the contract's.
  const auto summary = nlohmann::json::parse(gd::testing::ReadFile(dir.path() / "t1/summary.json"));
  EXPECT_EQ(summary["schema"], 1);
  EXPECT_EQ(summary["rows"][0]["n"], 12);
  EXPECT_TRUE(fs::exists(dir.path() / "t1/config.resolved.yaml"));
  EXPECT_TRUE(fs::exists(dir.path() / "t1/tables/summary.tex"));
}

TEST(RunnerTest, AKilledRunResumesToTheSameSummaryWithoutDuplicates) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("runner");
  const Suite suite = SampleSuite();
  gd::harness::RunSuite(suite, Options(dir.path() / "whole"));

  const fs::path killed = dir.path() / "killed";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    gd::harness::RunSuite(suite, Options(killed));
    _exit(0);
  }
  // Kill it once some, but not all, trials are stored.
  size_t stored = 0;
  for (int i = 0; i < 600 && stored < 3; ++i) {
    usleep(50000);
    if (fs::exists(killed / "results.sqlite")) {
      try {
        stored = gd::results::RunStore::Open(killed / "results.sqlite").FinishedIds().size();
      } catch (const std::exception&) {
      }
    }
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  ASSERT_GE(stored, 3u);
  const size_t before = gd::results::RunStore::Open(killed / "results.sqlite").FinishedIds().size();
  ASSERT_LT(before, 12u) << "the run finished before it could be killed";

  const auto resumed = gd::harness::RunSuite(suite, Options(killed));
  EXPECT_EQ(resumed.already_done, static_cast<int>(before));
  EXPECT_EQ(resumed.ran, 12 - static_cast<int>(before));
  EXPECT_EQ(gd::results::RunStore::Open(killed / "results.sqlite").LoadAll().size(), 12u);
  EXPECT_EQ(SummaryText(dir.path() / "whole"), SummaryText(killed));
}

TEST(RunnerTest, ResumingWithAnotherConfigIsRefused) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("runner");
  Suite suite = SampleSuite();
  suite.benchmarks[0].grasps_per_object = 1;
  gd::harness::RunSuite(suite, Options(dir.path()));
  suite.protocol.friction = 1.0;
  EXPECT_THROW(gd::harness::RunSuite(suite, Options(dir.path())), gd::InputError);
}

// Replaces the first double after `key` in a pickle (opcode 'G', 8 bytes
// big-endian) with a NaN.
std::string WithNanAfter(std::string bytes, const std::string& key) {
  const size_t at = bytes.find('G', bytes.find(key));
  const unsigned char nan[8] = {0x7f, 0xf8, 0, 0, 0, 0, 0, 0};
  bytes.replace(at + 1, 8, std::string(reinterpret_cast<const char*>(nan), 8));
  return bytes;
}

TEST(RunnerTest, BadInputsEndTheirTrialsInErrorAndTheRestRun) {
  GD_REQUIRE_SHARED_DATA();
  gd::testing::ScratchDir dir("runner");
  const fs::path sample = gd::testing::SharedDataDir() / "dexgraspnet_sample";
  const fs::path root = dir.path() / "tree";
  const std::string mug = "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03",
                    banana = "ddg-gd_banana_poisson_002";
  // The mug: its first record's first joint is NaN. The banana: its mesh is missing.
  fs::create_directories(root / "meshdata" / mug / "coacd");
  fs::copy_file(sample / "meshdata" / mug / "coacd/decomposed.obj",
                root / "meshdata" / mug / "coacd/decomposed.obj");
  fs::create_directories(root / "meshdata" / banana / "coacd");
  gd::testing::WriteFile(
      root / "dataset" / (mug + ".npy"),
      WithNanAfter(gd::testing::ReadFile(sample / "dataset" / (mug + ".npy")), "robot0:FFJ3"));
  fs::copy_file(sample / "dataset" / (banana + ".npy"), root / "dataset" / (banana + ".npy"));
  const fs::path data = gd::testing::SharedDataDir();
  const std::string suite_text = fmt::format(
      R"(suite: bad-inputs
benchmarks: [{{name: dexgraspnet, root: "{}", grasps_per_object: 3}}]
methods: [dataset]
protocol: {{name: dexgraspnet, test_time: 0.3, settle_time: 0.1}}
hands:
  - {{source: "{}", asset_root: "{}"}}
)",
      root.string(), (data / "hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml").string(),
      (data / "hands/dexgraspnet_shadow/meshes").string());
  // A hand whose file does not compile is the configuration's error: the
  // run refuses before any trial, naming the hand and its file.
  gd::testing::WriteFile(dir.path() / "broken.xml",
                         "<mujoco><worldbody><body name='palm'><joint name='j' range='0 1'/>"
                         "<geom type='mesh' mesh='no_such_mesh'/></body></worldbody></mujoco>");
  try {
    gd::harness::RunSuite(
        ParseSuite(suite_text + fmt::format("  - \"{}\"\n", (dir.path() / "broken.xml").string()),
                   "bad.yaml", dir.path(), {}),
        Options(dir.path() / "refused", 2));
    ADD_FAILURE() << "a broken hand was run";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: key 'hands.1' (broken): "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("broken.xml"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() / "refused"));
  const Suite suite = ParseSuite(suite_text, "bad.yaml", dir.path());
  const auto report = gd::harness::RunSuite(suite, Options(dir.path() / "out", 2));
  ASSERT_EQ(report.ran, 6);
  int evaluated = 0;
  for (const gd::results::TrialRecord& r :
       gd::results::RunStore::Open(dir.path() / "out/results.sqlite").LoadAll()) {
    SCOPED_TRACE(r.hand + " " + r.object + " " + std::to_string(r.grasp_index) + ": " + r.reason);
    if (r.object == banana) {
      EXPECT_EQ(r.status, gd::results::TrialStatus::kError);
      EXPECT_NE(r.reason.find("decomposed.obj"), std::string::npos);
    } else if (r.grasp_index == 0) {
      // A stored grasp that cannot be used is the method's failure.
      EXPECT_EQ(r.status, gd::results::TrialStatus::kFailed);
      EXPECT_EQ(r.outcome, "invalid_input");
      EXPECT_NE(r.reason.find("robot0:FFJ3"), std::string::npos);
    } else {
      EXPECT_NE(r.status, gd::results::TrialStatus::kError);
      EXPECT_TRUE(r.metrics.count("success"));
      ++evaluated;
    }
  }
  EXPECT_EQ(evaluated, 2);
  EXPECT_EQ(report.errors, 3);
}

TEST(SuiteTest, UnknownKeysAndBadOverridesNameTheKey) {
  try {
    ParseSuite(
        "suite: x\nbenchmarks: [{name: mini}]\nhands: [shadow]\nmethods: [dataset]\nprotocl: "
        "dexgraspnet\n",
        "s.yaml", ".");
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("protocl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("s.yaml"), std::string::npos) << e.what();
  }
  const std::string ok =
      "suite: x\nbenchmarks: [{name: mini}]\nhands: [shadow]\nmethods: [heuristic-palm-facing]\n";
  const Suite overridden =
      ParseSuite(ok, "s.yaml", ".", {"protocol.test_time=0.5", "hands.0=allegro", "seeds=2"});
  EXPECT_DOUBLE_EQ(overridden.protocol.test_time, 0.5);
  EXPECT_EQ(overridden.hands[0].source, "allegro");
  EXPECT_EQ(overridden.seeds, 2);
  EXPECT_THROW(ParseSuite(ok, "s.yaml", ".", {"protocol.test_time=fast"}), gd::InputError);
  EXPECT_THROW(ParseSuite(ok, "s.yaml", ".", {"protocol.no_such=1"}), gd::InputError);
  EXPECT_THROW(ParseSuite(ok, "s.yaml", ".", {"hands.7.kp=1"}), gd::InputError);
  EXPECT_THROW(ParseSuite(ok, "s.yaml", ".", {"nonsense"}), gd::InputError);
  // Every protocol parameter is echoed in the resolved config.
  const std::string resolved = gd::harness::ResolvedYaml(overridden);
  EXPECT_NE(resolved.find("test_time: 0.5"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("squeeze_depth"), std::string::npos);
  EXPECT_NE(gd::harness::ConfigHash(overridden),
            gd::harness::ConfigHash(ParseSuite(ok, "s.yaml", ".")));
}

// A protocol setting a trial could only fail on is refused when the suite is
// read, naming the key (exit 2 from the command line), not in every trial.
TEST(SuiteTest, ProtocolSettingsThatCannotRunAreRefusedAtRead) {
  const std::string ok =
      "suite: x\nbenchmarks: [{name: mini}]\nhands: [shadow]\nmethods: [heuristic-palm-facing]\n";
  const std::pair<const char*, const char*> cases[] = {
      {"protocol.test_motion=shake",
       "key 'protocol.test_motion': expected pull, lift-shake or postgrasp, found 'shake'"},
      {"protocol.success_rule=contact+grip",
       "key 'protocol.success_rule': expected terms contact, pose"},
      {"protocol.motion_frame=object", "key 'protocol.motion_frame': expected hand or world"},
      {"protocol.start_check=never", "key 'protocol.start_check': expected grasp or pregrasp"},
      {"protocol.integrator=implicitfast",
       "key 'protocol.integrator': expected Euler, RK4 or implicit"},
      {"protocol.timestep=0", "key 'protocol.timestep': expected > 0 and <= 0.05 s"},
      {"protocol.timestep=-0.002", "key 'protocol.timestep': expected > 0 and <= 0.05 s"},
      {"protocol.timestep=1e308", "key 'protocol.timestep': expected > 0 and <= 0.05 s"},
      {"protocol.test_time=-1", "key 'protocol.test_time': expected a finite number >= 0"},
      {"protocol.test_time=1e9", "key 'protocol.test_time': expected <= 600 s"},
      {"protocol.friction=.nan", "key 'protocol.friction': expected a finite number >= 0"},
      {"protocol.solver_iterations=1000000000", "key 'protocol.solver_iterations': expected <="},
  };
  for (const auto& [override_text, message] : cases) {
    try {
      ParseSuite(ok, "s.yaml", ".", {override_text});
      ADD_FAILURE() << override_text << " was accepted";
    } catch (const gd::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      // The override set it, so the message blames the command line, not the file.
      EXPECT_EQ(std::string(e.what()).rfind(
                    fmt::format("override '{}' (command line): ", override_text), 0),
                0u)
          << e.what();
    }
  }
  // Every preset passes its own check.
  for (const std::string& name : gd::metrics::SuccessProtocolNames())
    EXPECT_FALSE(gd::metrics::ProtocolProblem(gd::metrics::SuccessProtocolPreset(name))) << name;
}

}  // namespace

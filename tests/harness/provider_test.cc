#include "harness/provider.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::harness::GenerateVerified;
using gd::harness::ParseProviderSpec;
using gd::harness::ProviderResult;
using gd::harness::ProviderRunOptions;
using gd::harness::ProviderSpec;
using gd::harness::ProviderStatus;
using gd::harness::RunProvider;
using gd::harness::Verdict;
using gd::harness::VerificationOutcome;
using gd::testing::InputErrorOf;
using gd::testing::ReadFile;
using gd::testing::ScratchDir;
using nlohmann::json;

// Run through /bin/sh, so that the scripts' file mode does not matter.
ProviderSpec Script(const std::string& name,
                    std::vector<std::string> args = {"{request}", "{out}"}) {
  ProviderSpec spec;
  spec.name = name;
  spec.command = {"/bin/sh", (fs::path(GD_SOURCE_DIR) / "tests/harness/providers" / name).string()};
  spec.command.insert(spec.command.end(), args.begin(), args.end());
  return spec;
}

ProviderRunOptions InCache(const fs::path& dir) {
  ProviderRunOptions options;
  options.cache_dir = dir;
  options.kill_grace_s = 0.2;
  return options;
}

int Lines(const fs::path& path) {
  if (!fs::exists(path)) return 0;
  const std::string text = ReadFile(path);
  return int(std::count(text.begin(), text.end(), '\n'));
}

// Dead, or a zombie that nobody reaped yet (in a container, PID 1 may not reap).
bool Gone(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_field, name, state;
  return !(stat >> pid_field >> name >> state) || state == "Z";
}

std::string ResultIsJson(const fs::path& out) {
  return json::accept(ReadFile(out / "result.json")) ? "" : "result.json is not JSON";
}

YAML::Node Yaml(const std::string& text) { return YAML::Load(text); }

TEST(ProviderSpecTest, ReadsArgvListsShellStringsAndDefaults) {
  const ProviderSpec argv = ParseProviderSpec(
      Yaml("command: [python3, gen.py, '{request}', '{out}']\nenv: {CUDA_VISIBLE_DEVICES: '1'}\n"),
      "suite.yaml", "providers.video");
  EXPECT_EQ(argv.name, "providers.video");
  EXPECT_EQ(argv.command, (std::vector<std::string>{"python3", "gen.py", "{request}", "{out}"}));
  EXPECT_FALSE(argv.shell);
  EXPECT_EQ(argv.timeout_s, 600);
  EXPECT_EQ(argv.retries, 1);
  EXPECT_TRUE(argv.cache);
  EXPECT_EQ(argv.env.at("CUDA_VISIBLE_DEVICES"), "1");

  const ProviderSpec shell = ParseProviderSpec(
      Yaml("command: depth.sh < {request} > {out}/depth.npy\ntimeout_s: 30.5\nretries: 0\n"
           "cache: false\n"),
      "suite.yaml", "providers.depth");
  EXPECT_TRUE(shell.shell);
  EXPECT_EQ(shell.command, (std::vector<std::string>{"depth.sh < {request} > {out}/depth.npy"}));
  EXPECT_EQ(shell.timeout_s, 30.5);
  EXPECT_EQ(shell.retries, 0);
  EXPECT_FALSE(shell.cache);
}

TEST(ProviderSpecTest, ErrorsNameTheFileLineAndKey) {
  auto error = [](const std::string& yaml) {
    return InputErrorOf([&] { ParseProviderSpec(Yaml(yaml), "suite.yaml", "providers.video"); });
  };
  EXPECT_EQ(error("command: [a]\ntimeot_s: 3\n"),
            "suite.yaml: line 2: key 'providers.video.timeot_s': unknown key (known: cache, "
            "command, env, retries, timeout_s)");
  EXPECT_EQ(error("command: [a]\ntimeout_s: 0\n"),
            "suite.yaml: line 2: key 'providers.video.timeout_s': expected a number in [0.001, "
            "86400] s, found 0");
  EXPECT_EQ(error("command: [a]\nretries: many\n"),
            "suite.yaml: line 2: key 'providers.video.retries': expected an integer in [0, 100], "
            "found 'many'");
  EXPECT_EQ(error("command: [a]\nretries: 1000000\n"),
            "suite.yaml: line 2: key 'providers.video.retries': expected an integer in [0, 100], "
            "found 1000000");
  EXPECT_EQ(error("command: [a]\ntimeout_s: .inf\n"),
            "suite.yaml: line 2: key 'providers.video.timeout_s': expected a number in [0.001, "
            "86400] s, found .inf");
  EXPECT_EQ(error("command: []\n"),
            "suite.yaml: line 1: key 'providers.video.command': the command is empty");
  EXPECT_EQ(error("command: ''\n"),
            "suite.yaml: line 1: key 'providers.video.command': the command is empty");
  EXPECT_EQ(error("timeout_s: 3\n"),
            "suite.yaml: line 1: key 'providers.video.command': expected a command (an argv list "
            "or a string)");
  EXPECT_EQ(error("command: [a]\ncache: sometimes\n"),
            "suite.yaml: line 2: key 'providers.video.cache': expected true or false, found "
            "'sometimes'");
}

TEST(ProviderTest, BadSpecsThrowInputError) {
  ScratchDir dir("provider");
  ProviderSpec empty;
  empty.name = "video";
  EXPECT_EQ(InputErrorOf([&] { RunProvider(empty, json::object(), InCache(dir.path())); }),
            "provider 'video': the command is empty");
  ProviderSpec no_time = Script("ok.sh");
  no_time.timeout_s = 0;
  EXPECT_NE(InputErrorOf([&] {
              RunProvider(no_time, json::object(), InCache(dir.path()));
            }).find("timeout_s must be > 0 s"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
              RunProvider(Script("ok.sh"), json::object(), InCache(""));
            }).find("no cache folder"),
            std::string::npos);
}

TEST(ProviderTest, SameRequestRunsOnceThenComesFromTheCache) {
  ScratchDir dir("provider");
  const fs::path counter = dir.path() / "counter.txt";
  const json request = {{"counter", counter.string()}, {"object", "mug"}};
  ProviderRunOptions options = InCache(dir.path() / "cache");
  options.validate = ResultIsJson;

  const ProviderResult first = RunProvider(Script("ok.sh"), request, options);
  ASSERT_TRUE(first.ok()) << first.reason;
  EXPECT_FALSE(first.cached);
  EXPECT_EQ(first.attempts, 1);
  EXPECT_EQ(first.exit_code, 0);
  EXPECT_EQ(json::parse(ReadFile(first.out / "result.json")), request);
  EXPECT_EQ(json::parse(ReadFile(first.dir / "request.json")), request);
  EXPECT_EQ(first.out, first.dir / "out");
  const json done = json::parse(ReadFile(first.dir / "done.json"));
  EXPECT_EQ(done["attempts"], 1);
  EXPECT_EQ(done["exit_code"], 0);
  EXPECT_FALSE(fs::exists(first.dir / "done.json.tmp"));

  const ProviderResult second = RunProvider(Script("ok.sh"), request, options);
  ASSERT_TRUE(second.ok()) << second.reason;
  EXPECT_TRUE(second.cached);
  EXPECT_EQ(second.attempts, 0);
  EXPECT_EQ(second.dir, first.dir);
  EXPECT_EQ(Lines(counter), 1);

  json other = request;
  other["object"] = "knife";
  const ProviderResult third = RunProvider(Script("ok.sh"), other, options);
  EXPECT_FALSE(third.cached);
  EXPECT_NE(third.dir, first.dir);
  EXPECT_EQ(Lines(counter), 2);

  // Another command with the same request is another run.
  const ProviderResult fourth =
      RunProvider(Script("ok.sh", {"{request}", "{out}", "--extra"}), request, options);
  EXPECT_FALSE(fourth.cached);
  EXPECT_NE(fourth.dir, first.dir);
  EXPECT_EQ(Lines(counter), 3);

  ProviderSpec uncached = Script("ok.sh");
  uncached.cache = false;
  EXPECT_FALSE(RunProvider(uncached, request, options).cached);
  EXPECT_EQ(Lines(counter), 4);
}

TEST(ProviderTest, ARunWithoutItsDoneMarkerIsRedone) {
  ScratchDir dir("provider");
  const fs::path counter = dir.path() / "counter.txt";
  const json request = {{"counter", counter.string()}};
  const ProviderResult first = RunProvider(Script("ok.sh"), request, InCache(dir.path()));
  ASSERT_TRUE(first.ok()) << first.reason;
  // What a crash before the marker's rename leaves: outputs, a half-written
  // temporary marker, no done.json.
  fs::remove(first.dir / "done.json");
  gd::testing::WriteFile(first.dir / "done.json.tmp", "{\"attemp");
  const ProviderResult second = RunProvider(Script("ok.sh"), request, InCache(dir.path()));
  EXPECT_TRUE(second.ok());
  EXPECT_FALSE(second.cached);
  EXPECT_EQ(Lines(counter), 2);
  EXPECT_TRUE(fs::exists(first.dir / "done.json"));
}

TEST(ProviderTest, ConcurrentCallsWithOneRequestRunItOnce) {
  ScratchDir dir("provider");
  const fs::path counter = dir.path() / "counter.txt";
  const json request = {{"counter", counter.string()}};
  std::vector<ProviderResult> results(4);
  std::vector<std::thread> threads;
  for (ProviderResult& r : results)
    threads.emplace_back([&] { r = RunProvider(Script("ok.sh"), request, InCache(dir.path())); });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(Lines(counter), 1);
  EXPECT_EQ(std::count_if(results.begin(), results.end(),
                          [](const ProviderResult& r) { return r.ok() && r.cached; }),
            3);
}

TEST(ProviderTest, ShellStringsQuoteThePathsAndSeeTheEnvironment) {
  ScratchDir dir("provider");
  ProviderSpec spec;
  spec.name = "greeter";
  spec.command = {"printf '%s' \"$GREETING\" > {out}/greeting.txt && cat {request} > {out}/copy"};
  spec.shell = true;
  spec.env = {{"GREETING", "hello $HOME"}};
  const json request = {{"x", 1}};
  const ProviderResult result = RunProvider(spec, request, InCache(dir.path() / "with space"));
  ASSERT_TRUE(result.ok()) << result.reason << "\n" << result.stderr_tail;
  EXPECT_EQ(ReadFile(result.out / "greeting.txt"), "hello $HOME");
  EXPECT_EQ(json::parse(ReadFile(result.out / "copy")), request);
}

TEST(ProviderTest, AHangingCommandTimesOutAndItsWholeGroupIsKilled) {
  ScratchDir dir("provider");
  const fs::path pids = dir.path() / "pids.txt";
  ProviderSpec spec = Script("hang.sh", {pids.string()});
  spec.timeout_s = 1;
  spec.retries = 1;
  const auto start = std::chrono::steady_clock::now();
  const ProviderResult result = RunProvider(spec, json::object(), InCache(dir.path()));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(result.status, ProviderStatus::kTimedOut);
  EXPECT_EQ(result.attempts, 2);
  EXPECT_NE(result.signal, 0);
  EXPECT_EQ(result.exit_code, -1);
  EXPECT_NE(result.reason.find("timed out after 1 s (attempt 2 of 2)"), std::string::npos)
      << result.reason;
  // Each attempt waits its full second; the kill takes at most the 0.2 s grace.
  // The bound is loose: a kill that failed would wait out the 60 s sleeps.
  EXPECT_GE(seconds, 2.0);
  EXPECT_LT(seconds, 6.0);
  EXPECT_NEAR(result.seconds, seconds, 0.1);
  EXPECT_FALSE(fs::exists(result.dir / "done.json"));

  std::ifstream in(pids);
  std::vector<int> children{std::istream_iterator<int>(in), std::istream_iterator<int>()};
  ASSERT_EQ(children.size(), 2u);
  for (int pid : children) {
    bool gone = false;
    for (int i = 0; i < 100 && !(gone = Gone(pid)); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_TRUE(gone) << "the SIGTERM-ignoring child " << pid << " outlived its provider";
    if (!gone) kill(pid, SIGKILL);
  }
  // The next call runs it again: a timeout is not cached.
  spec.retries = 0;
  EXPECT_EQ(RunProvider(spec, json::object(), InCache(dir.path())).attempts, 1);
}

TEST(ProviderTest, AFailingCommandReportsItsExitCodeAndStderr) {
  ScratchDir dir("provider");
  ProviderSpec spec = Script("fail.sh");
  spec.retries = 2;
  const ProviderResult result = RunProvider(spec, json::object(), InCache(dir.path()));
  EXPECT_EQ(result.status, ProviderStatus::kFailed);
  EXPECT_EQ(result.attempts, 3);
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_EQ(result.signal, 0);
  EXPECT_FALSE(result.cached);
  EXPECT_NE(result.stderr_tail.find("loading the video model\nerror: weights not found"),
            std::string::npos);
  EXPECT_EQ(result.reason,
            "provider 'fail.sh' exited with code 3 (attempt 3 of 3): error: weights not found at "
            "/nowhere/model.safetensors");
  EXPECT_FALSE(fs::exists(result.dir / "done.json"));
}

TEST(ProviderTest, StderrTailKeepsTheEnd) {
  ScratchDir dir("provider");
  ProviderSpec spec;
  spec.command = {"for i in $(seq 1 2000); do echo line $i >&2; done; exit 1"};
  spec.shell = true;
  spec.retries = 0;
  const ProviderResult result = RunProvider(spec, json::object(), InCache(dir.path()));
  EXPECT_LE(result.stderr_tail.size(), 2048u);
  EXPECT_GE(result.stderr_tail.size(), 2000u);
  EXPECT_EQ(result.stderr_tail.substr(result.stderr_tail.size() - 10), "line 2000\n");
}

TEST(ProviderTest, AMissingProgramFailsWithoutRetries) {
  ScratchDir dir("provider");
  ProviderSpec spec;
  spec.name = "hands";
  spec.command = {"/nonexistent/hamer", "{request}"};
  spec.retries = 3;
  const ProviderResult result = RunProvider(spec, json::object(), InCache(dir.path()));
  EXPECT_EQ(result.status, ProviderStatus::kFailed);
  EXPECT_EQ(result.attempts, 1);
  EXPECT_NE(result.reason.find("could not start '/nonexistent/hamer': No such file or directory"),
            std::string::npos)
      << result.reason;
}

TEST(ProviderTest, GarbageOutputIsInvalidAndRetried) {
  ScratchDir dir("provider");
  ProviderRunOptions options = InCache(dir.path());
  options.validate = ResultIsJson;
  const ProviderResult result = RunProvider(Script("garbage.sh"), json::object(), options);
  EXPECT_EQ(result.status, ProviderStatus::kInvalidOutput);
  EXPECT_EQ(result.attempts, 2);
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_EQ(result.reason,
            "provider 'garbage.sh' wrote invalid output: result.json is not JSON (attempt 2 of 2)");
  EXPECT_FALSE(fs::exists(result.dir / "done.json"));

  // A validator that throws has found garbage too.
  options.validate = [](const fs::path& out) {
    return json::parse(ReadFile(out / "result.json")).is_object() ? "" : "not an object";
  };
  const ProviderResult thrown = RunProvider(Script("garbage.sh"), json::object(), options);
  EXPECT_EQ(thrown.status, ProviderStatus::kInvalidOutput);
  EXPECT_NE(thrown.reason.find("parse error"), std::string::npos) << thrown.reason;
}

TEST(ProviderTest, ACachedOutputThatNoLongerValidatesIsRedone) {
  ScratchDir dir("provider");
  const fs::path counter = dir.path() / "counter.txt";
  const json request = {{"counter", counter.string()}};
  ProviderRunOptions options = InCache(dir.path());
  ASSERT_TRUE(RunProvider(Script("ok.sh"), request, options).ok());
  options.validate = [](const fs::path& out) {
    return fs::exists(out / "depth.npy") ? "" : "no depth.npy";
  };
  const ProviderResult result = RunProvider(Script("ok.sh"), request, options);
  EXPECT_FALSE(result.cached);
  EXPECT_EQ(result.status, ProviderStatus::kInvalidOutput);
  EXPECT_EQ(Lines(counter), 3);  // the rerun and its retry
}

// The verification loop: the generator shows the blade until `right_from`,
// the verifier wants the handle.
struct Loop {
  ScratchDir dir{"provider"};
  int verifier_calls = 0;

  ProviderResult Generate(int attempt, int right_from) {
    return RunProvider(Script("generate.sh"),
                       {{"task", "cut"}, {"attempt", attempt}, {"right_from", right_from}},
                       InCache(dir.path()));
  }
  Verdict Verify(const ProviderResult& generation) {
    ++verifier_calls;
    const std::string part = ReadFile(generation.out / "grasped_part.txt");
    if (part == "handle\n") return {true, "the hand holds the handle"};
    return {false, "wrong part: the hand holds the " + part.substr(0, part.size() - 1)};
  }
  gd::harness::VerifiedResult Run(int right_from, int max_tries) {
    return GenerateVerified([&](int attempt) { return Generate(attempt, right_from); },
                            [&](const ProviderResult& g) { return Verify(g); }, max_tries);
  }
};

TEST(VerificationTest, RegeneratesUntilTheVerifierAccepts) {
  Loop loop;
  const auto result = loop.Run(/*right_from=*/2, /*max_tries=*/5);
  EXPECT_EQ(result.outcome, VerificationOutcome::kAccepted);
  ASSERT_EQ(result.tries.size(), 3u);
  EXPECT_EQ(loop.verifier_calls, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(result.tries[i].attempt, i);
    EXPECT_TRUE(result.tries[i].generation.ok());
    EXPECT_EQ(result.tries[i].verdict.accepted, i == 2);
  }
  EXPECT_EQ(result.tries[0].verdict.reason, "wrong part: the hand holds the blade");
  EXPECT_NE(result.tries[0].generation.dir, result.tries[1].generation.dir);
  EXPECT_EQ(result.out(), result.tries[2].generation.out);
  EXPECT_EQ(result.reason,
            "accepted on try 3 of 5 after rejections: try 1: wrong part: the hand holds the blade; "
            "try 2: wrong part: the hand holds the blade");

  // Run again, every try comes from the cache.
  const auto again = loop.Run(2, 5);
  ASSERT_EQ(again.tries.size(), 3u);
  for (const auto& t : again.tries) EXPECT_TRUE(t.generation.cached);
}

TEST(VerificationTest, GivesUpAfterMaxTriesWithEveryReason) {
  Loop loop;
  const auto result = loop.Run(/*right_from=*/2, /*max_tries=*/2);
  EXPECT_EQ(result.outcome, VerificationOutcome::kRejected);
  EXPECT_FALSE(result.accepted());
  EXPECT_TRUE(result.out().empty());
  ASSERT_EQ(result.tries.size(), 2u);
  EXPECT_FALSE(result.tries[0].verdict.accepted);
  EXPECT_FALSE(result.tries[1].verdict.accepted);
  EXPECT_EQ(result.reason,
            "every try of 2 was rejected: try 1: wrong part: the hand holds the blade; try 2: "
            "wrong part: the hand holds the blade");
  EXPECT_NE(InputErrorOf([&] { loop.Run(2, 0); }).find("max_tries"), std::string::npos);
}

TEST(VerificationTest, AFailedGenerationOrVerifierEndsTheLoop) {
  ScratchDir dir("provider");
  ProviderSpec failing = Script("fail.sh");
  failing.retries = 0;
  int calls = 0;
  const auto generator_failed = GenerateVerified(
      [&](int attempt) {
        return RunProvider(failing, {{"attempt", attempt}}, InCache(dir.path()));
      },
      [&](const ProviderResult&) {
        ++calls;
        return Verdict{true, ""};
      },
      3);
  EXPECT_EQ(generator_failed.outcome, VerificationOutcome::kGeneratorFailed);
  EXPECT_EQ(generator_failed.tries.size(), 1u);
  EXPECT_EQ(calls, 0);
  EXPECT_NE(generator_failed.reason.find("try 1: the generation failed: provider 'fail.sh' exited "
                                         "with code 3"),
            std::string::npos)
      << generator_failed.reason;

  Loop loop;
  const auto verifier_failed =
      GenerateVerified([&](int attempt) { return loop.Generate(attempt, 0); },
                       [](const ProviderResult&) {
                         return Verdict{false, "the verifier timed out", true};
                       },
                       3);
  EXPECT_EQ(verifier_failed.outcome, VerificationOutcome::kVerifierFailed);
  EXPECT_EQ(verifier_failed.tries.size(), 1u);
  EXPECT_EQ(verifier_failed.reason, "try 1: the verifier failed: the verifier timed out");
}

TEST(KeyFramesTest, UniformIncludesFirstAndLast) {
  using gd::harness::UniformKeyFrames;
  EXPECT_EQ(UniformKeyFrames(10, 4), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(UniformKeyFrames(10, 2), (std::vector<int>{0, 9}));
  EXPECT_EQ(UniformKeyFrames(49, 5), (std::vector<int>{0, 12, 24, 36, 48}));
  EXPECT_EQ(UniformKeyFrames(8, 3), (std::vector<int>{0, 4, 7}));  // 3.5 rounds up
  EXPECT_EQ(UniformKeyFrames(3, 5), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(UniformKeyFrames(10, 1), (std::vector<int>{9}));
  EXPECT_TRUE(UniformKeyFrames(0, 3).empty());
  EXPECT_TRUE(UniformKeyFrames(10, 0).empty());
}

}  // namespace

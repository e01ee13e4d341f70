#include "harness/provider.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "assets/error.h"
#include "assets/yaml_input.h"
#include "harness/stop.h"
#include "harness/suite.h"

extern char** environ;

namespace gd::harness {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr size_t kStderrTailBytes = 2048;

void CheckSpec(const ProviderSpec& spec) {
  const std::string who = spec.name.empty() ? "provider" : fmt::format("provider '{}'", spec.name);
  if (spec.command.empty() || spec.command[0].empty())
    throw InputError(fmt::format("{}: the command is empty", who));
  if (spec.shell && spec.command.size() != 1)
    throw InputError(
        fmt::format("{}: a shell command is one string, found {}", who, spec.command.size()));
  if (!(spec.timeout_s > 0))
    throw InputError(fmt::format("{}: timeout_s must be > 0 s, found {}", who, spec.timeout_s));
  if (spec.retries < 0)
    throw InputError(fmt::format("{}: retries must be >= 0, found {}", who, spec.retries));
}

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

std::vector<std::string> Argv(const ProviderSpec& spec, const fs::path& request,
                              const fs::path& out) {
  if (spec.shell) {
    const std::string line =
        ReplaceAll(ReplaceAll(spec.command[0], "{request}", ShellQuote(request.string())), "{out}",
                   ShellQuote(out.string()));
    return {"/bin/sh", "-c", line};
  }
  std::vector<std::string> argv;
  for (const std::string& arg : spec.command)
    argv.push_back(
        ReplaceAll(ReplaceAll(arg, "{request}", request.string()), "{out}", out.string()));
  return argv;
}

// The caller's environment with the spec's variables set over it.
std::vector<std::string> Environment(const ProviderSpec& spec) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (!spec.env.count(entry.substr(0, entry.find('=')))) env.push_back(entry);
  }
  for (const auto& [name, value] : spec.env) env.push_back(name + "=" + value);
  return env;
}

std::vector<char*> CStrings(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (std::string& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

std::string ReadTail(const fs::path& path, size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff start = std::max<std::streamoff>(0, size - std::streamoff(bytes));
  in.seekg(start);
  std::string tail(size_t(size - start), '\0');
  in.read(tail.data(), std::streamsize(tail.size()));
  return tail;
}

// The last non-empty line, for reasons that fit in a sentence.
std::string LastLine(const std::string& text) {
  std::stringstream ss(text);
  std::string last;
  for (std::string line; std::getline(ss, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

void WriteAtomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
  }
  fs::rename(tmp, path);
}

// Holds an exclusive flock on <dir>/lock. flock belongs to the open file, so
// two threads of one process exclude each other as two processes do, and the
// kernel drops it when a holder dies.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir)
      : fd_(open((dir / "lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0)
      throw std::runtime_error(
          fmt::format("cannot open {}: {}", (dir / "lock").string(), std::strerror(errno)));
    while (flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~DirLock() { close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_;
};

struct Attempt {
  ProviderStatus status = ProviderStatus::kFailed;
  int exit_code = -1;
  int signal = 0;
  bool started = false;
  std::string problem;  // why it failed, a clause; empty when it ran and exited 0
};

// Whether the process exited, without reaping it: while it is an unreaped
// zombie its pid, and so its process group id, cannot be reused, which makes
// the killpg after it safe.
bool Exited(pid_t pid) {
  siginfo_t info{};
  return waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
}

// False at the deadline, or at once when the run is asked to stop.
bool WaitForExit(pid_t pid, Clock::time_point deadline) {
  auto pause = std::chrono::milliseconds(1);
  while (!Exited(pid)) {
    if (Clock::now() >= deadline || StopRequested()) return false;
    std::this_thread::sleep_for(std::min<Clock::duration>(pause, deadline - Clock::now()));
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  return true;
}

Attempt RunOnce(const ProviderSpec& spec, const ProviderRunOptions& options, const fs::path& dir) {
  std::vector<std::string> argv =
      Argv(spec, fs::absolute(dir / "request.json"), fs::absolute(dir / "out"));
  std::vector<std::string> env = Environment(spec);
  std::vector<char*> c_argv = CStrings(argv), c_env = CStrings(env);
  const std::string stdout_path = (dir / "stdout.txt").string();
  const std::string stderr_path = (dir / "stderr.txt").string();

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own group, so that the kill reaches whatever it started; default
  // signal handling, whatever this process ignores or blocks.
  sigset_t no_signals, all_signals;
  sigemptyset(&no_signals);
  sigfillset(&all_signals);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setsigmask(&attr, &no_signals);
  posix_spawnattr_setsigdefault(&attr, &all_signals);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int spawn_error =
      posix_spawnp(&pid, c_argv[0], &actions, &attr, c_argv.data(), c_env.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  Attempt attempt;
  if (spawn_error != 0) {
    attempt.problem = fmt::format("could not start '{}': {}", argv[0], std::strerror(spawn_error));
    return attempt;
  }
  attempt.started = true;

  const Clock::time_point start = Clock::now();
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(spec.timeout_s));
  const bool timed_out = !WaitForExit(pid, start + timeout);
  const bool stopped = timed_out && StopRequested();
  if (timed_out) {
    killpg(pid, SIGTERM);
    // A stopping run gives the group a moment, not the full grace.
    const double grace = stopped ? std::min(options.kill_grace_s, 0.5) : options.kill_grace_s;
    const Clock::time_point until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(grace));
    while (!Exited(pid) && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  killpg(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) attempt.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) attempt.signal = WTERMSIG(status);
  if (stopped) {
    attempt.problem = "was stopped: the run was interrupted";
  } else if (timed_out) {
    attempt.status = ProviderStatus::kTimedOut;
    attempt.problem = fmt::format("timed out after {:g} s", spec.timeout_s);
  } else if (attempt.signal != 0) {
    attempt.problem = fmt::format("was killed by signal {}", attempt.signal);
  } else if (attempt.exit_code != 0) {
    attempt.problem = fmt::format("exited with code {}", attempt.exit_code);
  } else {
    attempt.status = ProviderStatus::kOk;
  }
  return attempt;
}

// "" when valid; a validator that throws has found garbage too.
std::string Validate(const ProviderRunOptions& options, const fs::path& out) {
  if (!options.validate) return "";
  try {
    return options.validate(out);
  } catch (const std::exception& e) {
    return e.what();
  }
}

// The done.json of a finished run, if there is one that parses.
std::optional<nlohmann::json> ReadDone(const fs::path& dir) {
  std::ifstream in(dir / "done.json");
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

const char* ToString(ProviderStatus status) {
  switch (status) {
    case ProviderStatus::kOk:
      return "ok";
    case ProviderStatus::kFailed:
      return "failed";
    case ProviderStatus::kTimedOut:
      return "timed_out";
    case ProviderStatus::kInvalidOutput:
      return "invalid_output";
  }
  return "?";
}

const char* ToString(VerificationOutcome outcome) {
  switch (outcome) {
    case VerificationOutcome::kAccepted:
      return "accepted";
    case VerificationOutcome::kRejected:
      return "rejected";
    case VerificationOutcome::kGeneratorFailed:
      return "generator_failed";
    case VerificationOutcome::kVerifierFailed:
      return "verifier_failed";
  }
  return "?";
}

void EmitProviderSpec(YAML::Emitter& out, const ProviderSpec& spec) {
  out << YAML::BeginMap << YAML::Key << "command" << YAML::Value;
  if (spec.shell)
    out << spec.command.front();
  else
    out << YAML::Flow << spec.command;
  out << YAML::Key << "timeout_s" << YAML::Value << spec.timeout_s << YAML::Key << "retries"
      << YAML::Value << spec.retries << YAML::Key << "cache" << YAML::Value << spec.cache
      << YAML::EndMap;
}

ProviderSpec ParseProviderSpec(const YAML::Node& node, const std::string& source,
                               const std::string& key) {
  if (!node) throw InputError(fmt::format("{}: key '{}': expected a provider", source, key));
  if (!node.IsMap()) assets::FailAtKey(source, node, key, "expected a mapping with a command");
  assets::CheckYamlKeys(node, {"command", "timeout_s", "retries", "env", "cache"}, source, key);
  ProviderSpec spec;
  spec.name = key;
  const YAML::Node command = node["command"];
  const std::string command_key = key + ".command";
  if (!command)
    assets::FailAtKey(source, node, command_key, "expected a command (an argv list or a string)");
  if (command.IsSequence()) {
    spec.command =
        assets::YamlAs<std::vector<std::string>>(command, source, command_key, "a list of strings");
  } else if (command.IsScalar()) {
    spec.shell = true;
    spec.command = {command.as<std::string>()};
  } else {
    assets::FailAtKey(source, command, command_key, "expected an argv list or a shell string");
  }
  if (spec.command.empty() || spec.command[0].empty())
    assets::FailAtKey(source, command, command_key, "the command is empty");
  if (node["timeout_s"]) {
    spec.timeout_s =
        assets::YamlNumberIn(node["timeout_s"], source, key + ".timeout_s", 0.001, 86400.0, "s");
  }
  if (node["retries"]) {
    spec.retries = assets::YamlNumberIn(node["retries"], source, key + ".retries", 0, 100);
  }
  if (node["env"])
    spec.env = assets::YamlAs<std::map<std::string, std::string>>(node["env"], source, key + ".env",
                                                                  "a mapping of names to strings");
  if (node["cache"])
    spec.cache = assets::YamlAs<bool>(node["cache"], source, key + ".cache", "true or false");
  return spec;
}

ProviderResult RunProvider(const ProviderSpec& spec, const nlohmann::json& request,
                           const ProviderRunOptions& options) {
  CheckSpec(spec);
  if (options.cache_dir.empty())
    throw InputError(fmt::format("provider '{}': no cache folder given", spec.name));
  const Clock::time_point start = Clock::now();
  const nlohmann::json command = {
      {"command", spec.command}, {"shell", spec.shell}, {"env", spec.env}};
  const std::string who =
      spec.name.empty() ? "the provider" : fmt::format("provider '{}'", spec.name);

  ProviderResult result;
  result.dir = options.cache_dir / StableHash(request.dump() + "\n" + command.dump());
  result.out = result.dir / "out";
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  try {
    fs::create_directories(result.dir);
    const DirLock lock(result.dir);
    if (spec.cache) {
      if (const auto done = ReadDone(result.dir); done && Validate(options, result.out).empty()) {
        result.status = ProviderStatus::kOk;
        result.cached = true;
        result.exit_code = done->value("exit_code", 0);
        result.stderr_tail = ReadTail(result.dir / "stderr.txt", kStderrTailBytes);
        result.seconds = seconds();
        result.reason = fmt::format("{} reused the finished run in {}", who, result.dir.string());
        return result;
      }
    }
    // Gone before anything else is touched, so that an interrupted rerun does
    // not read as done.
    fs::remove(result.dir / "done.json");
    {
      std::ofstream out(result.dir / "request.json", std::ios::trunc);
      out << request.dump(2) << "\n";
    }
    std::string problem;
    for (int attempt = 1; attempt <= spec.retries + 1; ++attempt) {
      fs::remove_all(result.out);
      fs::create_directories(result.out);
      const Clock::time_point attempt_start = Clock::now();
      const Attempt run = RunOnce(spec, options, result.dir);
      result.attempts = attempt;
      result.status = run.status;
      result.exit_code = run.exit_code;
      result.signal = run.signal;
      problem = run.problem;
      if (result.status == ProviderStatus::kOk) {
        if (const std::string invalid = Validate(options, result.out); !invalid.empty()) {
          result.status = ProviderStatus::kInvalidOutput;
          problem = "wrote invalid output: " + invalid;
        }
      }
      if (result.status == ProviderStatus::kOk) {
        const nlohmann::json done = {
            {"attempts", attempt},
            {"seconds", std::chrono::duration<double>(Clock::now() - attempt_start).count()},
            {"exit_code", run.exit_code},
            {"command", command}};
        WriteAtomically(result.dir / "done.json", done.dump(2) + "\n");
        break;
      }
      // A command that cannot start will not start on a retry either; a
      // stopping run tries nothing more.
      if (!run.started || StopRequested()) break;
    }
    result.stderr_tail = ReadTail(result.dir / "stderr.txt", kStderrTailBytes);
    if (result.ok()) {
      result.reason = fmt::format("{} ran in {:.1f} s ({} attempt{})", who, seconds(),
                                  result.attempts, result.attempts == 1 ? "" : "s");
    } else {
      const std::string last = LastLine(result.stderr_tail);
      result.reason = fmt::format("{} {} (attempt {} of {}){}", who, problem, result.attempts,
                                  spec.retries + 1, last.empty() ? "" : ": " + last);
    }
  } catch (const std::exception& e) {
    // The cache folder itself failed us (disk full, permissions): still the
    // provider's failure, not the run's.
    result.status = ProviderStatus::kFailed;
    result.reason = fmt::format("{} could not use {}: {}", who, result.dir.string(), e.what());
  }
  result.seconds = seconds();
  return result;
}

VerifiedResult GenerateVerified(const std::function<ProviderResult(int attempt)>& generate,
                                const std::function<Verdict(const ProviderResult&)>& verify,
                                int max_tries) {
  if (max_tries < 1)
    throw InputError(fmt::format("verification: max_tries must be >= 1, found {}", max_tries));
  VerifiedResult result;
  std::string rejections;
  for (int attempt = 0; attempt < max_tries; ++attempt) {
    VerificationTry& current = result.tries.emplace_back();
    current.attempt = attempt;
    current.generation = generate(attempt);
    if (!current.generation.ok()) {
      result.outcome = VerificationOutcome::kGeneratorFailed;
      result.reason =
          fmt::format("try {}: the generation failed: {}", attempt + 1, current.generation.reason);
      return result;
    }
    current.verdict = verify(current.generation);
    if (current.verdict.error) {
      result.outcome = VerificationOutcome::kVerifierFailed;
      result.reason =
          fmt::format("try {}: the verifier failed: {}", attempt + 1, current.verdict.reason);
      return result;
    }
    if (current.verdict.accepted) {
      result.outcome = VerificationOutcome::kAccepted;
      result.reason = fmt::format("accepted on try {} of {}{}", attempt + 1, max_tries,
                                  rejections.empty() ? "" : " after rejections: " + rejections);
      return result;
    }
    rejections += fmt::format("{}try {}: {}", rejections.empty() ? "" : "; ", attempt + 1,
                              current.verdict.reason);
  }
  result.outcome = VerificationOutcome::kRejected;
  result.reason = fmt::format("every try of {} was rejected: {}", max_tries, rejections);
  return result;
}

std::vector<int> UniformKeyFrames(int frame_count, int k) {
  if (frame_count <= 0 || k <= 0) return {};
  if (k >= frame_count) {
    std::vector<int> all(frame_count);
    for (int i = 0; i < frame_count; ++i) all[i] = i;
    return all;
  }
  if (k == 1) return {frame_count - 1};
  std::vector<int> frames;
  const int64_t span = frame_count - 1, steps = k - 1;
  for (int64_t i = 0; i < k; ++i) frames.push_back(int((2 * i * span + steps) / (2 * steps)));
  return frames;
}

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace gd::harness

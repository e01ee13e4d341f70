#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace gd::harness {

// A provider (generator, depth, hand estimator, verifier, grasp-type VLM)
// failed, hung or wrote garbage: the trial's status says so, with the
// provider's reason and stderr tail; the run goes on.
class ProviderFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A user-configured command that stands in for one of GraspDreamer's neural
// steps (video generator, depth model, hand estimator, verifier). It reads a
// request (JSON) and writes files into an output folder.
//
// The command is either an argv list, executed directly (the program is looked
// up on PATH; relative paths resolve against the working directory of the
// caller), or one shell string, run by `/bin/sh -c`. In both, every `{request}`
// is replaced by the absolute path of request.json and every `{out}` by the
// absolute path of the output folder; in a shell string the replacements are
// single-quoted, so paths with spaces stay one word. No other text is touched.
struct ProviderSpec {
  std::string name;  // for messages; ParseProviderSpec sets the YAML key
  std::vector<std::string> command;
  bool shell = false;      // command holds one string for /bin/sh -c
  double timeout_s = 600;  // s per attempt; then the process group is killed
  int retries = 1;         // further attempts after a failed, timed-out or invalid one
  std::map<std::string, std::string> env;  // set over the caller's environment
  bool cache = true;  // false: always run, even when a finished run of the request exists
};

// Reads a provider from YAML: a mapping with `command` (a list: argv; a string:
// shell), `timeout_s`, `retries`, `env` (a mapping) and `cache`. `key` is the
// node's dotted key path; errors name `source`, the line and the key, and are
// gd::InputError: unknown keys, wrong types, an empty command, timeout_s <= 0,
// retries < 0.
ProviderSpec ParseProviderSpec(const YAML::Node& node, const std::string& source,
                               const std::string& key);
// The spec as a mapping ParseProviderSpec reads back (env left out: it may hold secrets).
void EmitProviderSpec(YAML::Emitter& out, const ProviderSpec& spec);

struct ProviderRunOptions {
  // Runs live in <cache_dir>/<hash>/: request.json, stdout.txt, stderr.txt,
  // out/ and, once a run succeeded, done.json.
  std::filesystem::path cache_dir;
  // Checks a finished run's output folder: "" when it is usable, else why not.
  // An invalid output counts as a failed attempt (and is retried); a cached
  // output is checked again, and rerun when it no longer passes. Unset: any
  // run that exits 0 is valid.
  std::function<std::string(const std::filesystem::path& out)> validate;
  double kill_grace_s = 5;  // s between SIGTERM and SIGKILL to the process group
};

enum class ProviderStatus { kOk, kFailed, kTimedOut, kInvalidOutput };

const char* ToString(ProviderStatus status);

// What a provider did; the fields describe the last attempt unless said.
struct ProviderResult {
  ProviderStatus status = ProviderStatus::kFailed;
  bool cached = false;        // a finished earlier run was reused; the command did not run
  int attempts = 0;           // runs of the command in this call (0 when cached)
  int exit_code = -1;         // -1: killed by a signal, or never started
  int signal = 0;             // the signal that ended the command, 0 if none
  double seconds = 0;         // s, wall time of this call
  std::string stderr_tail;    // the last ~2 KB the command wrote to stderr
  std::filesystem::path dir;  // <cache_dir>/<hash>
  std::filesystem::path out;  // dir / "out"
  std::string reason;         // a sentence: what happened, for the trial's record

  bool ok() const { return status == ProviderStatus::kOk; }
};

// Runs `spec` on `request`, or reuses a finished run of the same request and
// command (hash: StableHash of the canonical request JSON, the command and its
// environment; the timeout and retries do not change what a run produces). The
// command runs in its own process group, which is killed whole after each
// attempt, so children it left behind do not outlive it. Concurrent calls with
// the same request, from threads or processes, run it once: the later ones
// wait and read the cache. A run that was interrupted (crash, kill) leaves no
// done.json and is redone. Never throws for what the command does; throws
// gd::InputError for a bad spec (empty command, timeout_s <= 0, retries < 0)
// or an empty cache_dir.
ProviderResult RunProvider(const ProviderSpec& spec, const nlohmann::json& request,
                           const ProviderRunOptions& options);

// The paper's closed loop: generate a demonstration, ask a verifier whether it
// shows the intended grasp, regenerate when it does not.

struct Verdict {
  bool accepted = false;
  std::string reason;  // why (a rejection must say what was wrong)
  bool error = false;  // the verifier could not answer (its provider failed): ends the loop
};

struct VerificationTry {
  int attempt = 0;  // 0-based: what the generator was called with
  ProviderResult generation;
  Verdict verdict;  // empty when the generation failed
};

enum class VerificationOutcome { kAccepted, kRejected, kGeneratorFailed, kVerifierFailed };

const char* ToString(VerificationOutcome outcome);

struct VerifiedResult {
  VerificationOutcome outcome = VerificationOutcome::kRejected;
  std::vector<VerificationTry> tries;  // every try, in order; the accepted one last
  std::string reason;                  // a sentence naming each rejection's reason

  bool accepted() const { return outcome == VerificationOutcome::kAccepted; }
  // The accepted generation's output folder; empty unless accepted.
  std::filesystem::path out() const { return accepted() ? tries.back().generation.out : ""; }
};

// Calls `generate(attempt)` for attempt = 0, 1, ... and `verify` on each
// successful generation, stopping at the first acceptance or after `max_tries`
// (>= 1, else gd::InputError). A generator should put the attempt into its
// request, so that each try is a distinct cached run and a resumed loop reuses
// the tries already made. A failed generation (after its provider's own
// retries) or a verifier error ends the loop: those are provider failures,
// not the generator's answer.
VerifiedResult GenerateVerified(const std::function<ProviderResult(int attempt)>& generate,
                                const std::function<Verdict(const ProviderResult&)>& verify,
                                int max_tries);

// `k` frame indices spread uniformly over [0, frame_count): index i is
// round(i * (frame_count - 1) / (k - 1)), halves up, so the first and last
// frames are always in; k >= frame_count gives every frame; k == 1 gives the
// last frame alone, because the grasp is at the end of a demonstration; empty
// when either is <= 0. For the verifier's key frames.
std::vector<int> UniformKeyFrames(int frame_count, int k);

// `text` single-quoted for a POSIX shell (provider shell commands, Slurm scripts).
std::string ShellQuote(const std::string& text);

}  // namespace gd::harness

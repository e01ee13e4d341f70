#include "harness/runner.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "assets/error.h"
#include "harness/benchmark.h"
#include "harness/method.h"
#include "harness/progress.h"
#include "harness/provider.h"
#include "harness/registry.h"
#include "harness/run_cache.h"
#include "harness/stop.h"
#include "results/run_dir.h"
#include "results/run_store.h"

#ifndef GD_GIT_COMMIT
#define GD_GIT_COMMIT "unknown"
#endif

namespace gd::harness {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Whether method `m` runs on benchmark `b` (the suite reader has refused the
// pairs a benchmark names that cannot run).
bool RunsOn(const Suite& suite, size_t b, size_t m) {
  const BenchmarkSpec& benchmark = suite.benchmarks[b];
  const MethodSpec& method = suite.methods[m];
  if (!benchmark.methods.empty())
    return std::find(benchmark.methods.begin(), benchmark.methods.end(), method.name) !=
           benchmark.methods.end();
  const BenchmarkKind* kind = FindBenchmarkKind(benchmark.name);
  return kind != nullptr && WhyNotRunnable(method.method->Needs(), *kind).empty();
}

// What one run shares across its trials and threads.
class RunContext {
 public:
  RunContext(const Suite& suite, fs::path provider_cache)
      : suite_(suite), provider_cache_(std::move(provider_cache)) {
    for (const BenchmarkSpec& spec : suite.benchmarks) benchmarks_.push_back(MakeBenchmark(spec));
  }

  const Suite& suite() const { return suite_; }
  const Benchmark& benchmark(int index) const { return *benchmarks_[index]; }
  RunCache& cache() { return cache_; }

  const BenchmarkObject& Object(int benchmark, const std::string& code) {
    return cache_.Get<BenchmarkObject>(fmt::format("{}|{}", benchmark, code), [&] {
      BenchmarkObject object = benchmarks_[benchmark]->LoadObject(code);
      // Once per run and object: what the simulation will not be faithful to.
      for (const std::string& warning : object.warnings) {
        fmt::print(stderr, "gdbench: warning: {} object '{}': {}\n",
                   benchmarks_[benchmark]->spec().name, code, warning);
      }
      return object;
    });
  }

  // What the trial's method may see (harness/method.h).
  MethodInput InputFor(const TrialSpec& trial, const BenchmarkObject& object,
                       const assets::HandModel& hand, const StoredGrasp* stored,
                       const MethodNeeds& needs) {
    MethodInput input;
    input.hand = &hand;
    input.hand_name = suite_.hands[trial.hand].name;
    input.object = trial.object;
    input.object_category = object.category;
    if (const assets::ObjectTask* task = object.FindTask(trial.task); !trial.task.empty() && task)
      input.task = *task;
    input.stored_grasp = stored;
    if (!object.candidates_X_WT.empty()) input.candidates_X_WT = &object.candidates_X_WT;
    if (object.support_z) input.support_z = trial.scale * *object.support_z;
    input.object_scale = trial.scale;
    input.seed_index = trial.seed_index;
    input.seed = trial.seed;
    if (!object.pieces.empty()) input.oracle.pieces_W = &ScaledPieces(trial, object);
    if (!object.piece_labels.empty()) input.oracle.piece_labels = &object.piece_labels;
    if (object.demo_model) input.oracle.demo_model = &ScaledDemoModel(trial, object);
    if ((needs.inputs & kObservation) && !object.pieces.empty())
      input.observation = &ObservationOf(trial, object, input.support_z);
    return input;
  }

  MethodServices Services() { return {&cache_, provider_cache_}; }

  std::map<std::string, std::string> InputHashes() const {
    std::map<std::string, std::string> hashes;
    cache_.ForEach<BenchmarkObject>([&](const std::string& key, const BenchmarkObject& object) {
      if (!object.input_hash.empty()) hashes[key] = object.input_hash;
    });
    return hashes;
  }

 private:
  const std::vector<assets::TriangleMesh>& ScaledPieces(const TrialSpec& trial,
                                                        const BenchmarkObject& object) {
    if (trial.scale == 1) return object.pieces;
    return cache_.Get<std::vector<assets::TriangleMesh>>(
        fmt::format("{}|{}|{:.17g}", trial.benchmark, object.code, trial.scale), [&] {
          std::vector<assets::TriangleMesh> pieces = object.pieces;
          for (assets::TriangleMesh& piece : pieces) piece.vertices *= trial.scale;
          return pieces;
        });
  }

  const DemoModel& ScaledDemoModel(const TrialSpec& trial, const BenchmarkObject& object) {
    if (trial.scale == 1) return *object.demo_model;
    return cache_.Get<DemoModel>(
        fmt::format("demo-model|{}|{}|{:.17g}", trial.benchmark, object.code, trial.scale), [&] {
          DemoModel model = *object.demo_model;
          for (assets::TriangleMesh& piece : model.object.pieces) piece.vertices *= trial.scale;
          model.p_WM *= trial.scale;
          return model;
        });
  }

  // One view per (object, scale, seed): every hand and method of a seed sees
  // the same scene, as one robot cell's camera would.
  const assets::Observation& ObservationOf(const TrialSpec& trial, const BenchmarkObject& object,
                                           std::optional<double> support_z) {
    const std::string key = fmt::format("observation|{}|{}|{:.17g}|{}", trial.benchmark,
                                        object.code, trial.scale, trial.seed_index);
    return cache_.Get<assets::Observation>(key, [&] {
      const ObservationOptions& options = suite_.observation;
      assets::Observation observation;
      if (!options.capture.empty()) {
        observation = assets::ReadObservationCapture(options.capture / object.code);
      } else {
        const uint64_t seed = std::stoull(StableHash(key), nullptr, 16) >> 8;
        std::vector<assets::TriangleMesh> fixtures = object.fixtures;
        for (assets::TriangleMesh& piece : fixtures) piece.vertices *= trial.scale;
        observation =
            RenderObservation(options, ScaledPieces(trial, object), support_z, seed, fixtures);
      }
      if (options.segmenter)
        SegmentObservation(*options.segmenter, object.category, provider_cache_, observation);
      return observation;
    });
  }

  const Suite& suite_;
  const fs::path provider_cache_;
  std::vector<std::unique_ptr<const Benchmark>> benchmarks_;
  RunCache cache_;
};

// The method's plan, or its typed failure. Whatever the method throws is its
// own failure too (a broken demonstration, a provider that died): the trial
// failed, it is not a fault of the harness.
MethodResult PlanTrial(const Method& method, const MethodInput& input, MethodServices& services) {
  try {
    return method.Plan(input, services);
  } catch (const InputError& e) {
    return MethodResult::Failure("invalid_input", e.what());
  } catch (const ProviderFailure& e) {
    return MethodResult::Failure("provider_failed", e.what());
  } catch (const std::exception& e) {
    return MethodResult::Failure("method_exception", e.what());
  }
}

// One trial: the method plans from what it may see, the benchmark scores the
// plan. Never throws for what a trial can do wrong: that is its status. A
// method that does not plan fails the trial (success 0); a fault before or
// after it (an unreadable hand or object, scoring that cannot run) is an
// error, which leaves its row incomplete.
results::TrialRecord Evaluate(RunContext& run, const TrialSpec& trial, DataPool& pool,
                              const fs::path& render_out = {},
                              const TrialObserver* observer = nullptr) {
  const Clock::time_point start = Clock::now();
  const Suite& suite = run.suite();
  const BenchmarkSpec& benchmark = suite.benchmarks[trial.benchmark];
  const MethodSpec& method = suite.methods[trial.method];
  results::TrialRecord record;
  record.trial_id = trial.id;
  record.benchmark = benchmark.name;
  record.split = benchmark.split;
  record.hand = suite.hands[trial.hand].name;
  record.method = method.name;
  record.variant = method.variant;
  record.object = trial.object;
  record.task = trial.task;
  record.grasp_index = trial.grasp_index;
  record.seed = trial.seed;
  auto fail = [&](const std::string& outcome, const std::string& reason) {
    record.status = results::TrialStatus::kError;
    record.outcome = outcome;
    record.reason = reason;
  };
  try {
    const assets::HandModel& hand = LoadSuiteHand(suite, trial.hand, run.cache());
    const BenchmarkObject& object = run.Object(trial.benchmark, trial.object);
    const Benchmark& kind = run.benchmark(trial.benchmark);
    std::optional<StoredGrasp> stored;
    if (trial.grasp_index >= 0) stored = kind.StoredGraspFor(object, trial.grasp_index, hand);
    const MethodInput input =
        run.InputFor(trial, object, hand, stored ? &*stored : nullptr, method.method->Needs());
    MethodServices services = run.Services();
    MethodResult planned = PlanTrial(*method.method, input, services);
    record.demos = planned.demos;
    for (const auto& [stage, seconds] : planned.timings) record.timings[stage] = seconds;
    nlohmann::ordered_json details = std::move(planned.details);
    if (!planned.plan) {
      record.status = results::TrialStatus::kFailed;
      record.outcome = planned.failure_outcome;
      record.reason = planned.failure_reason;
      record.metrics["success"] = 0;
      if (!details.empty()) record.details_json = details.dump();
    } else {
      GraspPlan& plan = *planned.plan;
      if (method.palm_backoff != 0) {
        plan.grasp.X_WR.translation() -=
            method.palm_backoff * (plan.grasp.X_WR.linear() * hand.X_RG.linear().col(2));
      }
      // The grasp as executed, so that `gdbench export-plans` can hand it on.
      const Eigen::Quaterniond q_WR(plan.grasp.X_WR.linear());
      const Eigen::Vector3d p_WR = plan.grasp.X_WR.translation();
      nlohmann::ordered_json joints = nlohmann::ordered_json::object();
      for (size_t i = 0; i < plan.grasp.q.size() && i < hand.joints.size(); ++i)
        joints[hand.joints[i].name] = plan.grasp.q[i];
      details["grasp_W"] = {
          {"pose", {p_WR.x(), p_WR.y(), p_WR.z(), q_WR.w(), q_WR.x(), q_WR.y(), q_WR.z()}},
          {"joints", joints}};
      TrialEnv env(suite, trial, run.cache(), pool, render_out, observer);
      kind.Score({&trial, &object, &plan}, env, record, details);
      record.details_json = details.dump();
    }
  } catch (const InputError& e) {
    fail("invalid_input", e.what());
  } catch (const ProviderFailure& e) {  // the observation's segmenter: the trial failed
    record.status = results::TrialStatus::kFailed;
    record.outcome = "provider_failed";
    record.reason = e.what();
    record.metrics["success"] = 0;
  } catch (const assets::MujocoError& e) {
    fail("mujoco_error", e.what());
  } catch (const std::exception& e) {
    fail("exception", e.what());
  }
  record.timings["total"] = std::chrono::duration<double>(Clock::now() - start).count();
  return record;
}

}  // namespace

std::vector<TrialSpec> ExpandTrials(const Suite& suite) {
  std::vector<TrialSpec> trials;
  for (size_t b = 0; b < suite.benchmarks.size(); ++b) {
    const BenchmarkSpec& spec = suite.benchmarks[b];
    const std::unique_ptr<const Benchmark> benchmark = MakeBenchmark(spec);
    std::map<UnitKind, std::vector<TrialUnit>> units_of;
    for (size_t m = 0; m < suite.methods.size(); ++m) {
      if (!RunsOn(suite, b, m)) continue;
      const MethodSpec& method = suite.methods[m];
      const UnitKind kind = method.method->Needs().units;
      if (!units_of.count(kind)) units_of[kind] = benchmark->Units(kind);
      for (size_t h = 0; h < suite.hands.size(); ++h) {
        if (!spec.hands.empty() && std::find(spec.hands.begin(), spec.hands.end(),
                                             suite.hands[h].name) == spec.hands.end())
          continue;
        for (const TrialUnit& unit : units_of[kind]) {
          for (int s = 0; s < suite.seeds; ++s) {
            TrialSpec trial;
            trial.benchmark = static_cast<int>(b);
            trial.hand = static_cast<int>(h);
            trial.method = static_cast<int>(m);
            trial.object = unit.object;
            trial.grasp_index = unit.grasp_index;
            trial.task = unit.task;
            trial.scale = unit.scale;
            trial.seed_index = s;
            const std::string identity =
                fmt::format(
                    "benchmark={}|split={}|object={}|grasp={}|task={}|hand={}|method={}|"
                    "variant={}|seed={}",
                    spec.name, spec.split, unit.object, unit.grasp_index, unit.task,
                    suite.hands[h].name, method.name, method.variant, s) +
                method.method->TrialIdentity();
            trial.id = StableHash(identity);
            trial.seed = std::stoull(StableHash("seed:" + trial.id), nullptr, 16);
            trials.push_back(trial);
          }
        }
      }
    }
    // An object the suite names but no method can run on is a typo or a
    // missing annotation, not an empty row.
    for (const std::string& code : spec.objects) {
      const bool found = std::any_of(units_of.begin(), units_of.end(), [&](const auto& kind) {
        return std::any_of(kind.second.begin(), kind.second.end(),
                           [&](const TrialUnit& unit) { return unit.object == code; });
      });
      if (!found && !units_of.empty()) {
        throw InputError(fmt::format(
            "{}: key 'benchmarks.{}.objects': '{}' gives no trial: {} has no such object, or it "
            "has none of the units (tasks, grasps) the suite's methods need",
            suite.source.string(), b, code, spec.name));
      }
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const TrialSpec& a, const TrialSpec& b) { return a.id < b.id; });
  for (size_t i = 1; i < trials.size(); ++i) {
    if (trials[i].id == trials[i - 1].id) {
      throw InputError(fmt::format(
          "{}: two trials share the id {} (a hand or method listed twice under one name?)",
          suite.source.string(), trials[i].id));
    }
  }
  return trials;
}

results::TrialRecord RunOneTrial(const Suite& suite, const TrialSpec& trial,
                                 const TrialObserver* observer) {
  // Providers' runs are cached across processes by their request.
  RunContext run(suite, fs::temp_directory_path() / "gdbench-cache" / "providers");
  DataPool pool;
  results::TrialRecord record = Evaluate(run, trial, pool, {}, observer);
  record.config_hash = ConfigHash(suite);
  return record;
}

Suite WithGeneratedInputs(const Suite& suite, const fs::path& inputs) {
  Suite resolved = suite;
  std::map<std::string, fs::path> generated;  // kind → its tree, written once
  for (BenchmarkSpec& benchmark : resolved.benchmarks) {
    const BenchmarkKind* kind = FindBenchmarkKind(benchmark.name);
    if (!benchmark.root.empty() || kind == nullptr || !kind->generate) continue;
    auto it = generated.find(benchmark.name);
    if (it == generated.end()) it = generated.emplace(benchmark.name, kind->generate(inputs)).first;
    benchmark.root = it->second;
  }
  return resolved;
}

namespace {

// One writer per run folder: an advisory lock on <out>/run.lock, which the
// system drops when the holder exits (killed or requeued included). The
// holder's pid and host are in the file, for the message of whoever waits.
class RunLock {
 public:
  explicit RunLock(const fs::path& dir) {
    const fs::path path = dir / "run.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error(
          fmt::format("{}: cannot open the run lock: {}", path.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char holder[256] = {0};
      const ssize_t n = ::pread(fd_, holder, sizeof(holder) - 1, 0);
      ::close(fd_);
      if (error != EWOULDBLOCK)
        throw std::runtime_error(
            fmt::format("{}: cannot take the run lock: {}", path.string(), std::strerror(error)));
      std::string who(holder, n > 0 ? n : 0);
      while (!who.empty() && std::isspace(static_cast<unsigned char>(who.back()))) who.pop_back();
      throw InputError(fmt::format(
          "{}: another gdbench run is writing into this folder ({}): wait for it, or use "
          "another --out",
          dir.string(), who.empty() ? "holder unknown" : who));
    }
    char host[256] = {0};
    ::gethostname(host, sizeof(host) - 1);
    const std::string who = fmt::format("pid {} on {}\n", ::getpid(), host);
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, who.data(), who.size(), 0) < 0) {
      // The lock holds without the note; only the waiting run's message is poorer.
    }
  }
  ~RunLock() { ::close(fd_); }  // closing drops the lock
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

RunReport RunSuite(const Suite& given_suite, const RunOptions& options) {
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    throw InputError(fmt::format("--shard {}/{}: expected I/N with 0 <= I < N", options.shard_index,
                                 options.shard_count));
  }
  const Clock::time_point start = Clock::now();
  // A hand that cannot be loaded would fail every one of its trials: it is
  // the configuration's error, reported before anything is written.
  RunCache hands;
  for (size_t h = 0; h < given_suite.hands.size(); ++h) {
    try {
      LoadSuiteHand(given_suite, static_cast<int>(h), hands);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: key 'hands.{}' ({}): {}", given_suite.source.string(), h,
                                   given_suite.hands[h].name, e.what()));
    }
  }
  if (std::error_code error; !fs::create_directories(options.out, error) && error)
    throw std::runtime_error(
        fmt::format("{}: cannot create the run folder: {}", options.out.string(), error.message()));
  const RunLock run_lock(options.out);
  // The hash is of the suite as given: generated inputs are a function of it.
  const std::string config_hash = ConfigHash(given_suite);
  const Suite suite = WithGeneratedInputs(given_suite, options.out / "inputs");
  const std::vector<TrialSpec> all = ExpandTrials(suite);
  if (all.empty()) {
    throw InputError(fmt::format(
        "{}: the suite gives no trials: its benchmarks have no units (objects with tasks, "
        "stored grasps) its methods and hands run on",
        suite.source.string()));
  }
  results::RunStore store = results::RunStore::Open(options.out / results::kStoreFileName);
  if (const std::optional<std::string> existing = store.GetMeta("config_hash");
      existing && *existing != config_hash) {
    throw InputError(fmt::format(
        "{}: holds a run of another configuration (config hash {}, this suite's is {}): "
        "use another --out folder",
        options.out.string(), *existing, config_hash));
  }
  store.SetMeta("suite", suite.name);
  store.SetMeta("config_hash", config_hash);
  store.SetMeta("git", GD_GIT_COMMIT);

  RunReport report;
  report.trials_in_suite = static_cast<int>(all.size());
  const std::set<std::string> finished = store.FinishedIds();
  std::vector<const TrialSpec*> todo;
  for (size_t i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i % options.shard_count) != options.shard_index) continue;
    ++report.trials_in_shard;
    if (finished.count(all[i].id))
      ++report.already_done;
    else
      todo.push_back(&all[i]);
  }

  RunContext run(suite, options.out / "cache" / "providers");
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<results::TrialRecord> pending;
  std::atomic<size_t> next{0};
  std::atomic<int> running{std::max(1, options.threads)};
  auto worker = [&] {
    DataPool pool;
    for (size_t i; !StopRequested() && (i = next.fetch_add(1)) < todo.size();) {
      results::TrialRecord record = Evaluate(run, *todo[i], pool, options.out);
      record.config_hash = config_hash;
      std::lock_guard lock(mutex);
      pending.push_back(std::move(record));
      wake.notify_one();
    }
    --running;
    wake.notify_one();
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, options.threads); ++t) threads.emplace_back(worker);

  // This thread is the store's only writer: a batch per wake-up, so a killed
  // run loses at most the trials in flight and the batch being written.
  Progress progress(todo.size(), options.progress);
  std::string write_failure;
  for (;;) {
    std::vector<results::TrialRecord> batch;
    {
      std::unique_lock lock(mutex);
      wake.wait_for(lock, std::chrono::milliseconds(500),
                    [&] { return !pending.empty() || running == 0; });
      batch.swap(pending);
    }
    // After a stop request the trials still arriving were cut short (their
    // providers killed): not stored, so a rerun redoes them.
    if (!batch.empty() && write_failure.empty() && !StopRequested()) {
      try {
        store.PutBatch(batch);
        for (const results::TrialRecord& r : batch)
          report.errors += r.status == results::TrialStatus::kError;
        report.ran += static_cast<int>(batch.size());
        progress.Update(report.ran, report.errors);
      } catch (const std::exception& e) {
        // The store cannot take more (disk full, locked by another
        // process): stop handing out trials, let the workers finish the ones
        // in flight, and end the run with what is stored intact.
        write_failure = e.what();
        next = todo.size();
      }
    }
    if (running == 0) {
      std::lock_guard lock(mutex);
      if (pending.empty()) break;
    }
  }
  for (std::thread& t : threads) t.join();
  if (StopRequested()) {
    progress.Finish(report.ran, report.errors);
    throw RunInterrupted(
        StopSignal(),
        fmt::format("stopped{}: {} trials stored in {}; the trials in flight were discarded, and "
                    "a rerun into the folder resumes after the stored ones",
                    StopSignal() ? fmt::format(" by signal {}", StopSignal()) : "", report.ran,
                    options.out.string()));
  }
  if (!write_failure.empty()) {
    throw std::runtime_error(fmt::format(
        "the results store could not be written, so the run stopped: {}; the {} trials stored "
        "before are kept, and a rerun into {} resumes after them",
        write_failure, report.ran, options.out.string()));
  }
  progress.Finish(report.ran, report.errors);

  // config.resolved.yaml: the suite as run, with versions and input hashes.
  std::string provenance =
      fmt::format("provenance:\n  gdbench_git: {}\n  mujoco: {}\n  config_hash: {}\n  inputs:\n",
                  GD_GIT_COMMIT, mj_versionString(), config_hash);
  for (const auto& [key, hash] : run.InputHashes())
    provenance += fmt::format("    \"{}\": {}\n", key, hash);
  std::ofstream(options.out / "config.resolved.yaml") << ResolvedYaml(given_suite) << provenance;

  report.summary = results::SummarizeRun(options.out);
  results::WriteSummary(options.out, report.summary);
  results::WriteTables(options.out, report.summary);
  report.ablation_table = results::WriteAblationTable(options.out);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace gd::harness

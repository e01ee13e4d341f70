#include "harness/slurm.h"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include "assets/error.h"
#include "harness/provider.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

// What `command` printed on stdout and its exit status.
std::pair<std::string, int> Capture(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw InputError(fmt::format("cannot start `{}`", command));
  std::string out;
  char buffer[512];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  const int status = pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

std::string Sbatch(const std::string& arguments, const fs::path& script) {
  const std::string command =
      fmt::format("sbatch --parsable {} {} 2>&1", arguments, ShellQuote(script.string()));
  const auto [out, status] = Capture(command);
  std::string id = out.substr(0, out.find_first_of(";\n"));
  if (status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw InputError(fmt::format("`{}` failed (exit {}): {}", command, status, out));
  return id;
}

}  // namespace

SlurmScripts MakeSlurmScripts(const fs::path& gdbench, const fs::path& suite,
                              const std::vector<std::string>& overrides, const fs::path& out,
                              const SlurmOptions& options) {
  if (options.shards < 1)
    throw InputError(fmt::format("--shards: expected at least 1, found {}", options.shards));
  if (options.cpus_per_task < 1)
    throw InputError(
        fmt::format("--cpus-per-task: expected at least 1, found {}", options.cpus_per_task));
  const fs::path root = fs::absolute(out);
  SlurmScripts scripts;
  scripts.dir = root / "slurm";
  std::string header = "#!/bin/bash\n";
  if (!options.partition.empty()) header += "#SBATCH --partition=" + options.partition + "\n";
  if (!options.time.empty()) header += "#SBATCH --time=" + options.time + "\n";
  std::string quoted_overrides;
  for (const std::string& o : overrides) quoted_overrides += " " + ShellQuote(o);
  // A requeued task (node failure, preemption, scontrol requeue) runs the
  // same command into the same shard folder: the run resumes there.
  scripts.array = fmt::format(
      "{0}#SBATCH --job-name=gdbench-shards\n"
      "#SBATCH --array=0-{1}\n"
      "#SBATCH --cpus-per-task={2}\n"
      "#SBATCH --requeue\n"
      "#SBATCH --open-mode=append\n"
      "#SBATCH --output={3}/shard_%a.log\n"
      "set -euo pipefail\n"
      "shard=${{SLURM_ARRAY_TASK_ID:?run by Slurm as a task of the array}}\n"
      "exec {4} run {5} --out {6}/shard_\"$shard\" --shard \"$shard/{7}\" --threads {2} "
      "--no-progress{8}\n",
      header, options.shards - 1, options.cpus_per_task, scripts.dir.string(),
      ShellQuote(fs::absolute(gdbench).string()), ShellQuote(fs::absolute(suite).string()),
      ShellQuote(root.string()), options.shards, quoted_overrides);
  std::string shard_dirs;
  for (int i = 0; i < options.shards; ++i)
    shard_dirs += " " + ShellQuote((root / fmt::format("shard_{}", i)).string());
  scripts.merge = fmt::format(
      "{0}#SBATCH --job-name=gdbench-merge\n"
      "#SBATCH --output={1}/merge.log\n"
      "set -euo pipefail\n"
      "exec {2} merge{3} --out {4}\n",
      header, scripts.dir.string(), ShellQuote(fs::absolute(gdbench).string()), shard_dirs,
      ShellQuote((root / "merged").string()));
  return scripts;
}

SlurmSubmission SubmitToSlurm(const SlurmScripts& scripts) {
  if (Capture("command -v sbatch").second != 0)
    throw InputError(
        "sbatch is not on PATH: run on a Slurm login node (Debian: slurm-client), or use "
        "--dry-run to print the scripts");
  fs::create_directories(scripts.dir);
  const fs::path array = scripts.dir / "array.sbatch", merge = scripts.dir / "merge.sbatch";
  for (const auto& [path, text] : {std::pair{array, scripts.array}, {merge, scripts.merge}}) {
    std::ofstream file(path);
    if (!(file << text) || !file.flush())
      throw InputError(fmt::format("{}: cannot be written", path.string()));
  }
  SlurmSubmission submission;
  submission.array_job = Sbatch("", array);
  submission.merge_job = Sbatch("--dependency=afterok:" + submission.array_job, merge);
  return submission;
}

}  // namespace gd::harness

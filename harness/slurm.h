#pragma once

// `gdbench submit SUITE --slurm`: a suite as a Slurm job array, one shard
// per task (`gdbench run --shard I/N` into OUT/shard_I, so a requeued task
// resumes its shard), and a merge job after it (`gdbench merge` into
// OUT/merged) that runs once every task has ended well.

#include <filesystem>
#include <string>
#include <vector>

namespace gd::harness {

struct SlurmOptions {
  int shards = 1;
  std::string partition;  // empty: the cluster's default
  std::string time;       // Slurm's --time (e.g. 02:00:00); empty: the partition's
  int cpus_per_task = 1;  // also the shard's --threads
};

struct SlurmScripts {
  std::filesystem::path dir;  // OUT/slurm
  std::string array, merge;   // the two sbatch scripts
};

// The scripts for `suite` (with its command-line `overrides`) run by the
// `gdbench` binary into `out` (made absolute). Throws gd::InputError for
// fewer than one shard or CPU.
SlurmScripts MakeSlurmScripts(const std::filesystem::path& gdbench,
                              const std::filesystem::path& suite,
                              const std::vector<std::string>& overrides,
                              const std::filesystem::path& out, const SlurmOptions& options);

struct SlurmSubmission {
  std::string array_job, merge_job;  // Slurm's job ids
};

// Writes the scripts into scripts.dir (array.sbatch, merge.sbatch) and
// submits them with `sbatch --parsable`, the merge with
// --dependency=afterok:<array job>. Throws gd::InputError when sbatch is not
// on PATH or refuses a script (its output in the message).
SlurmSubmission SubmitToSlurm(const SlurmScripts& scripts);

}  // namespace gd::harness

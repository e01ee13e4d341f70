#include "results/run_dir.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <utility>

#include "results/error.h"
#include "results/paired.h"
#include "results/run_store.h"
#include "results/tables.h"

namespace gd::results {
namespace {

constexpr char kConfigFileName[] = "config.resolved.yaml";

// Timings differ between two runs of the same trial; nothing else may.
bool SameResult(TrialRecord a, TrialRecord b) {
  a.timings.clear();
  b.timings.clear();
  return a == b;
}

}  // namespace

void WriteAtomically(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  // A write that fails is the system's fault, not the input's: runtime_error
  // (exit 1), with the system's reason.
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      throw std::runtime_error(fmt::format("{}: cannot write: {}", tmp.string(),
                                           errno ? std::strerror(errno) : "unknown error"));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    throw std::runtime_error(
        fmt::format("cannot rename {} to {}: {}", tmp.string(), path.string(), ec.message()));
  }
}

RunStore OpenRun(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kStoreFileName;
  if (!std::filesystem::is_regular_file(path)) {
    throw ResultsError(fmt::format("{}: no {} (not a run folder)", dir.string(), kStoreFileName));
  }
  return RunStore::Open(path);
}

void WriteSummary(const std::filesystem::path& dir, const nlohmann::ordered_json& summary) {
  WriteAtomically(dir / "summary.json", summary.dump(2) + "\n");
}

void WriteTables(const std::filesystem::path& dir, const nlohmann::ordered_json& summary) {
  for (const auto& [extension, format] :
       {std::pair{"md", TableFormat::kMarkdown}, std::pair{"tex", TableFormat::kLatex},
        std::pair{"csv", TableFormat::kCsv}}) {
    WriteAtomically(dir / "tables" / fmt::format("summary.{}", extension),
                    FormatTable(summary, format));
  }
}

nlohmann::ordered_json SummarizeRun(const std::filesystem::path& dir,
                                    const std::vector<std::string>& group_by) {
  const RunStore store = OpenRun(dir);
  const SummaryMeta meta{store.GetMeta("suite").value_or(""), store.GetMeta("git").value_or(""),
                         store.GetMeta("config_hash").value_or("")};
  return Summarize(store.LoadAll(), meta, group_by, store.LoadRatings());
}

std::string WriteAblationTable(const std::filesystem::path& dir) {
  const std::string table = FormatPairedTable(ComparePairedVariants(OpenRun(dir).LoadAll()));
  if (!table.empty()) WriteAtomically(dir / "tables" / "ablation.md", table);
  return table;
}

void MergeRuns(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out) {
  if (dirs.empty()) throw ResultsError("merge: no run folders given");
  const std::filesystem::path out_store = out / kStoreFileName;
  if (std::filesystem::exists(out_store)) {
    throw ResultsError(
        fmt::format("merge: {} exists; merge into a new folder", out_store.string()));
  }

  std::vector<RunStore> inputs;
  for (const std::filesystem::path& dir : dirs) inputs.push_back(OpenRun(dir));
  const std::string config_hash = inputs[0].GetMeta("config_hash").value_or("");
  for (size_t i = 1; i < inputs.size(); ++i) {
    const std::string other = inputs[i].GetMeta("config_hash").value_or("");
    if (other != config_hash) {
      throw ResultsError(
          fmt::format("merge: runs of different configs: {} has config_hash '{}', {} has '{}'",
                      dirs[0].string(), config_hash, dirs[i].string(), other));
    }
  }

  std::map<std::string, std::pair<TrialRecord, size_t>> trials;  // id -> (record, input index)
  for (size_t i = 0; i < inputs.size(); ++i) {
    for (TrialRecord& record : inputs[i].LoadAll()) {
      const std::string id = record.trial_id;
      const auto [it, inserted] = trials.try_emplace(id, std::move(record), i);
      if (!inserted && !SameResult(it->second.first, record)) {
        throw ResultsError(fmt::format("merge: trial {} differs between {} and {}", id,
                                       dirs[it->second.second].string(), dirs[i].string()));
      }
    }
  }

  std::filesystem::create_directories(out);
  RunStore merged = RunStore::Open(out_store);
  std::vector<TrialRecord> records;
  for (auto& [id, entry] : trials) records.push_back(std::move(entry.first));
  merged.PutBatch(records);
  // The survey's ratings travel with the trials (a rater's later answer wins).
  for (const RunStore& input : inputs) merged.PutRatings(input.LoadRatings());
  for (const auto& [key, value] : inputs[0].AllMeta()) merged.SetMeta(key, value);
  nlohmann::json merged_from = nlohmann::json::array();
  for (const std::filesystem::path& dir : dirs) merged_from.push_back(dir.string());
  merged.SetMeta("merged_from", merged_from.dump());
  if (std::filesystem::is_regular_file(dirs[0] / kConfigFileName)) {
    std::filesystem::copy_file(dirs[0] / kConfigFileName, out / kConfigFileName,
                               std::filesystem::copy_options::overwrite_existing);
  }

  const nlohmann::ordered_json summary = SummarizeRun(out);
  WriteSummary(out, summary);
  WriteTables(out, summary);
}

}  // namespace gd::results

#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results/run_store.h"
#include "results/summary.h"

namespace gd::results {

// A run folder (design: "Output directory") holds kStoreFileName, summary.json,
// config.resolved.yaml (the harness's) and tables/summary.{md,tex,csv}. The
// store's meta keys "suite", "git" and "config_hash" become summary.json's.
inline constexpr char kStoreFileName[] = "results.sqlite";

// Writes `text` to `path` (creating its folder) through a temporary file
// renamed over it, so a reader sees the old file or the new, whole. Throws
// std::runtime_error with the system's reason when it cannot.
void WriteAtomically(const std::filesystem::path& path, const std::string& text);

// DIR/results.sqlite; unlike RunStore::Open, does not create a store where
// there is none (throws ResultsError: "not a run folder").
RunStore OpenRun(const std::filesystem::path& dir);

// Writes DIR/summary.json, creating DIR if needed. Atomic (a temporary file
// renamed over the old one): a reader sees the old summary or the new, whole.
void WriteSummary(const std::filesystem::path& dir, const nlohmann::ordered_json& summary);

// Writes DIR/tables/summary.{md,tex,csv} (see FormatTable), each atomically.
void WriteTables(const std::filesystem::path& dir, const nlohmann::ordered_json& summary);

// Summarize() over every trial and rating of DIR/results.sqlite, with the run's meta.
// Throws ResultsError when DIR has no store.
nlohmann::ordered_json SummarizeRun(const std::filesystem::path& dir,
                                    const std::vector<std::string>& group_by = DefaultGroupBy());

// The run's variants against their `full` variant, pair by pair
// (results/paired.h), as Markdown; written to DIR/tables/ablation.md (and
// returned) when the run has any, else "" and no file.
std::string WriteAblationTable(const std::filesystem::path& dir);

// Merges run folders (shards) into OUT: the union of their trials into
// OUT/results.sqlite (and of their survey ratings), the first input's meta plus "merged_from" (a
// JSON array of the input folders), the first input's config.resolved.yaml when it has one, then
// summary.json and the tables. A trial found in several inputs is taken once, from the first, when
// its records agree in everything but timings. Throws ResultsError, naming what clashed, when an
// input has no store, OUT already has one, the inputs' config_hash meta differ (both hashes), or a
// trial's records disagree (the trial and both folders).
void MergeRuns(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out);

}  // namespace gd::results

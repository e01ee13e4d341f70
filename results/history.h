#pragma once

// The nightly history (`gdbench nightly --history DB`): one SQLite row per
// night, holding where its run is, what it ran (suite, git revision, config
// hash) and its summary.json (per group rates with their clustered
// intervals), so that a night can be compared with the last comparable one
// and a dashboard drawn over all of them.
//
//   CREATE TABLE nights (id INTEGER PRIMARY KEY AUTOINCREMENT,
//     recorded_at TEXT NOT NULL,      -- ISO 8601, UTC
//     run_dir TEXT NOT NULL, suite TEXT NOT NULL, git TEXT NOT NULL,
//     config_hash TEXT NOT NULL,
//     summary TEXT NOT NULL,          -- the run's summary.json
//     compared_with INTEGER,          -- the night it was compared with, or NULL
//     regressions INTEGER NOT NULL);  -- groups that dropped significantly

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace gd::results {

struct Night {
  int64_t id = 0;
  std::string recorded_at;
  std::filesystem::path run_dir;
  std::string suite, git, config_hash;
  nlohmann::ordered_json summary;
  std::optional<int64_t> compared_with;
  int regressions = 0;
};

class RunHistory {
 public:
  // Creates the file when absent. Throws ResultsError naming the file for a
  // database that is not a history (or a newer one).
  static RunHistory Open(const std::filesystem::path& path);

  // Stores `night` (its id is ignored) and returns its id.
  int64_t Append(const Night& night);
  // Every night, oldest first.
  std::vector<Night> Nights() const;
  // The latest night of `suite` with `config_hash`: the same trials, so a
  // trial-by-trial comparison; nullopt when there is none.
  std::optional<Night> LastComparable(const std::string& suite,
                                      const std::string& config_hash) const;

  // The night recorded from `run_dir`, if any.
  std::optional<Night> NightOf(const std::filesystem::path& run_dir) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  struct Closer {
    void operator()(sqlite3* db) const;
  };
  RunHistory(std::filesystem::path path, sqlite3* db);
  std::vector<Night> Query(const std::string& where, const std::vector<std::string>& args) const;

  std::filesystem::path path_;
  std::unique_ptr<sqlite3, Closer> db_;
};

}  // namespace gd::results

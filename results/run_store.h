#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "results/rating.h"
#include "results/trial_record.h"

struct sqlite3;

namespace gd::results {

// The results.sqlite of one run: every trial's record, keyed by trial id, and
// the run's key/value metadata. Schema (version 1, in PRAGMA user_version):
//
//   CREATE TABLE trials (
//     trial_id    TEXT PRIMARY KEY NOT NULL,
//     config_hash TEXT NOT NULL,
//     benchmark TEXT NOT NULL, split TEXT NOT NULL, hand TEXT NOT NULL,
//     method TEXT NOT NULL, variant TEXT NOT NULL, demos TEXT NOT NULL,
//     object TEXT NOT NULL, task TEXT NOT NULL,   -- '' when not applicable
//     grasp_index INTEGER NOT NULL,   -- -1 when not applicable
//     seed        INTEGER NOT NULL,   -- the uint64 seed as its two's-complement int64
//     status      TEXT NOT NULL CHECK (status IN ('success', 'failed', 'error')),
//     outcome     TEXT NOT NULL,
//     reason      TEXT NOT NULL,
//     metrics     TEXT NOT NULL,      -- JSON object {name: number}; absent = not measured
//     timings     TEXT NOT NULL,      -- JSON object {name: seconds}
//     details     TEXT);              -- TrialRecord::details_json verbatim, NULL when ""
//   CREATE TABLE meta (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);
//
// and, once `gdbench survey ingest` has stored ratings (older stores lack it,
// which reads as "no ratings", so the schema version stays 1):
//
//   CREATE TABLE ratings (
//     rater TEXT NOT NULL, item TEXT NOT NULL, trial_id TEXT NOT NULL,
//     intent       INTEGER CHECK (intent BETWEEN 1 AND 5),    -- NULL: not answered
//     part_correct INTEGER CHECK (part_correct IN (0, 1)),    -- NULL: not answered
//     source TEXT NOT NULL,                                   -- "FILE:LINE"
//     PRIMARY KEY (rater, item));
//
// Queried with plain sqlite3, e.g.
//   SELECT method, avg(json_extract(metrics, '$.success')) FROM trials
//     WHERE status != 'error' GROUP BY method;
//
// Each PutBatch is one transaction in a rollback (DELETE) journal with
// synchronous=FULL: a process killed at any point, or a power cut, loses at
// most the batch in flight, and the file stays whole. The rollback journal
// rather than WAL keeps the run one file and works on network file systems.
//
// Thread-safety: a RunStore is used by one thread at a time (the harness's
// writer thread). Several processes may open the same file; SQLite's locks
// serialise them, and a writer waits up to 10 s for a lock.
class RunStore {
 public:
  // Opens the store, creating the file and the schema when missing. Throws
  // ResultsError naming the path, having written nothing to the file, for a
  // file that is not such a store (not a database, another program's
  // database, a newer schema), a damaged one (SQLite's quick_check), or one
  // that cannot be opened.
  static RunStore Open(const std::filesystem::path& sqlite_path);

  // Writes `records` in one transaction, replacing any stored trial with the
  // same id. Throws ResultsError, having written none of them, when a metric
  // or timing is not finite, details_json is neither "" nor JSON, or SQLite fails.
  void PutBatch(const std::vector<TrialRecord>& records);

  // The ids of every stored trial, whatever its status.
  std::set<std::string> FinishedIds() const;
  // Every stored trial, ordered by trial_id (byte order).
  std::vector<TrialRecord> LoadAll() const;

  // Writes `ratings` in one transaction, replacing a stored rating of the
  // same (rater, item): a rater's corrected sheet, ingested again, wins.
  void PutRatings(const std::vector<Rating>& ratings);
  // Every stored rating, ordered by trial_id, rater, item; none when the
  // store has no ratings table.
  std::vector<Rating> LoadRatings() const;

  void SetMeta(const std::string& key, const std::string& value);
  std::optional<std::string> GetMeta(const std::string& key) const;
  std::map<std::string, std::string> AllMeta() const;

  const std::filesystem::path& path() const { return path_; }

 private:
  struct Closer {
    void operator()(sqlite3* db) const;
  };

  RunStore(std::filesystem::path path, sqlite3* db);
  void Exec(const char* sql) const;
  // Runs `body` in one BEGIN IMMEDIATE ... COMMIT, rolled back when it throws.
  void InTransaction(const std::function<void()>& body);

  std::filesystem::path path_;
  std::unique_ptr<sqlite3, Closer> db_;
};

}  // namespace gd::results

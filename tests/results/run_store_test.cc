#include "results/run_store.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "results/error.h"
#include "tests/support/test_support.h"

namespace {

using gd::results::ParseTrialStatus;
using gd::results::ResultsError;
using gd::results::RunStore;
using gd::results::ToString;
using gd::results::TrialRecord;
using gd::results::TrialStatus;
using gd::testing::ScratchDir;
using ::testing::HasSubstr;

// Every field away from its default, with values that do not survive a lossy
// round trip (0.1 + 0.2, the top bit of the seed, a quote and a newline).
TrialRecord Full(const std::string& id) {
  TrialRecord r;
  r.trial_id = id;
  r.config_hash = "cfg42";
  r.benchmark = "dexgraspnet";
  r.split = "seen";
  r.hand = "shadow";
  r.method = "graspdreamer";
  r.variant = "hand_opt=off";
  r.demos = "veo";
  r.object = "core-mug-8570d9a8";
  r.task = "pour";
  r.grasp_index = 17;
  r.seed = std::numeric_limits<uint64_t>::max();
  r.status = TrialStatus::kFailed;
  r.outcome = "slipped";
  r.reason = "object moved 6.1 cm along +z\n\"quoted\"";
  r.metrics = {{"success", 0}, {"pia", 1}, {"penetration_max_mm", 0.1 + 0.2}, {"n_contacts", 4}};
  r.timings = {{"total", 1.25e-3}, {"sim", 1e-9}};
  r.details_json = R"({"directions":[true,false],"links":{"ff_tip":2}})";
  return r;
}

// The message of the ResultsError that `f` throws, "" when it throws none.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ResultsError& e) {
    return e.what();
  }
  return "";
}

// A handle on the store file through plain SQLite, as a user would query it.
struct RawDb {
  explicit RawDb(const std::filesystem::path& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  }
  ~RawDb() { sqlite3_close(db); }
  // The first column of every row of `sql`, as text.
  std::vector<std::string> Column(const std::string& sql) const {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    std::vector<std::string> values;
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
      values.push_back(text ? text : "NULL");
    }
    sqlite3_finalize(stmt);
    return values;
  }
  sqlite3* db = nullptr;
};

TEST(TrialStatus, NamesRoundTrip) {
  for (TrialStatus s : {TrialStatus::kSuccess, TrialStatus::kFailed, TrialStatus::kError}) {
    EXPECT_EQ(ParseTrialStatus(ToString(s)), s);
  }
  EXPECT_EQ(ToString(TrialStatus::kFailed), "failed");
  EXPECT_THROW(ParseTrialStatus("ok"), ResultsError);
}

TEST(RunStore, EveryFieldSurvivesARoundTrip) {
  ScratchDir dir("store");
  const TrialRecord full = Full("a1");
  TrialRecord sparse;  // defaults: no metrics, no timings, no details
  sparse.trial_id = "0b";
  sparse.status = TrialStatus::kError;
  RunStore::Open(dir.path() / "results.sqlite").PutBatch({full, sparse});

  const std::vector<TrialRecord> loaded = RunStore::Open(dir.path() / "results.sqlite").LoadAll();
  ASSERT_EQ(loaded.size(), 2u);
  EXPECT_EQ(loaded[0], sparse);  // ordered by id: "0b" < "a1"
  EXPECT_EQ(loaded[1], full);
  EXPECT_EQ(loaded[1].metrics.at("penetration_max_mm"), 0.1 + 0.2);
  EXPECT_EQ(loaded[1].seed, std::numeric_limits<uint64_t>::max());
}

TEST(RunStore, ReplacingKeepsOneRowPerTrial) {
  ScratchDir dir("store");
  RunStore store = RunStore::Open(dir.path() / "results.sqlite");
  store.PutBatch({Full("a"), Full("b")});
  TrialRecord rerun = Full("a");
  rerun.status = TrialStatus::kSuccess;
  rerun.metrics["success"] = 1;
  store.PutBatch({rerun, Full("c")});

  EXPECT_EQ(store.FinishedIds(), (std::set<std::string>{"a", "b", "c"}));
  const std::vector<TrialRecord> loaded = store.LoadAll();
  ASSERT_EQ(loaded.size(), 3u);
  EXPECT_EQ(loaded[0], rerun);
  EXPECT_EQ(RawDb(store.path()).Column("SELECT count(*) FROM trials"),
            std::vector<std::string>{"3"});
}

TEST(RunStore, SchemaIsQueryableWithPlainSqlite) {
  ScratchDir dir("store");
  RunStore store = RunStore::Open(dir.path() / "results.sqlite");
  TrialRecord ok = Full("b");
  ok.status = TrialStatus::kSuccess;
  ok.metrics["success"] = 1;
  TrialRecord bare;
  bare.trial_id = "c";
  bare.status = TrialStatus::kError;
  store.PutBatch({Full("a"), ok, bare});
  const RawDb raw(store.path());
  EXPECT_EQ(raw.Column("SELECT avg(json_extract(metrics, '$.success')) FROM trials "
                       "WHERE status != 'error' GROUP BY method"),
            std::vector<std::string>{"0.5"});
  EXPECT_EQ(raw.Column("SELECT status || ' ' || grasp_index || ' ' || seed || ' ' || "
                       "json_extract(details, '$.links.ff_tip') FROM trials ORDER BY trial_id"),
            (std::vector<std::string>{"failed 17 -1 2", "success 17 -1 2", "NULL"}));
  EXPECT_EQ(raw.Column("PRAGMA user_version"), std::vector<std::string>{"1"});
}

TEST(RunStore, MetaKeysAreSetReplacedAndListed) {
  ScratchDir dir("store");
  {
    RunStore store = RunStore::Open(dir.path() / "results.sqlite");
    store.SetMeta("suite", "mini");
    store.SetMeta("config_hash", "old");
    store.SetMeta("config_hash", "cfg42");
  }
  const RunStore store = RunStore::Open(dir.path() / "results.sqlite");
  EXPECT_EQ(store.GetMeta("config_hash"), "cfg42");
  EXPECT_EQ(store.GetMeta("git"), std::nullopt);
  EXPECT_EQ(store.AllMeta(),
            (std::map<std::string, std::string>{{"config_hash", "cfg42"}, {"suite", "mini"}}));
}

TEST(RunStore, InvalidRecordRejectsTheWholeBatch) {
  ScratchDir dir("store");
  RunStore store = RunStore::Open(dir.path() / "results.sqlite");
  TrialRecord bad = Full("bad");
  bad.metrics["pia"] = std::nan("");
  EXPECT_THAT(ErrorOf([&] {
                store.PutBatch({Full("good"), bad});
              }),
              HasSubstr("trial bad: metrics.pia is nan"));
  TrialRecord garbled = Full("garbled");
  garbled.details_json = "{\"links\": ";
  EXPECT_THAT(ErrorOf([&] { store.PutBatch({garbled}); }),
              HasSubstr("trial garbled: details_json is not a JSON document"));
  EXPECT_TRUE(store.FinishedIds().empty());
  store.PutBatch({Full("good")});  // the failed transaction was rolled back
  EXPECT_EQ(store.FinishedIds().size(), 1u);
}

TEST(RunStore, FileThatIsNotAStoreIsAnErrorNamingIt) {
  ScratchDir dir("store");
  const std::filesystem::path path = dir.path() / "results.sqlite";
  gd::testing::WriteFile(path, std::string(4096, 'x'));
  const std::string error = ErrorOf([&] { RunStore::Open(path); });
  EXPECT_THAT(error, HasSubstr(path.string()));
  EXPECT_THAT(error, HasSubstr("not a database"));
}

TEST(RunStore, NewerSchemaIsAnError) {
  ScratchDir dir("store");
  const std::filesystem::path path = dir.path() / "results.sqlite";
  RunStore::Open(path);
  {
    const RawDb raw(path);
    raw.Column("PRAGMA user_version = 7");
  }
  EXPECT_THAT(ErrorOf([&] { RunStore::Open(path); }),
              HasSubstr(path.string() + ": results store schema version 7"));
}

constexpr int kRowsPerBatch = 40;

// Batch b: rows "b<b>r<r>" carrying b and r, with a long reason so that the
// writer spends its time inside transactions, where the kill should land.
std::vector<TrialRecord> Batch(int b) {
  std::vector<TrialRecord> batch;
  for (int r = 0; r < kRowsPerBatch; ++r) {
    TrialRecord t = Full(fmt::format("b{:06d}r{:02d}", b, r));
    t.metrics = {{"batch", b}, {"row", r}};
    t.reason = std::string(2000, static_cast<char>('a' + r % 26));
    batch.push_back(t);
  }
  return batch;
}

// A child writes batches (each one transaction) and reports each commit on a
// pipe; the parent kills it with SIGKILL mid-stream, several times over the
// same file, each child resuming after the batches already stored.
TEST(RunStore, KilledWriterLosesAtMostTheBatchInFlight) {
  ScratchDir dir("crash");
  const std::filesystem::path path = dir.path() / "results.sqlite";
  constexpr int kRounds = 5;
  int acknowledged = 0;
  for (int round = 0; round < kRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(fds[0]);
      try {
        RunStore store = RunStore::Open(path);
        for (int b = static_cast<int>(store.FinishedIds().size()) / kRowsPerBatch;; ++b) {
          store.PutBatch(Batch(b));
          const char done = 1;
          if (write(fds[1], &done, 1) != 1) _exit(3);
        }
      } catch (...) {
        _exit(2);
      }
    }
    close(fds[1]);
    char done;
    for (int seen = 0; seen < 3 && read(fds[0], &done, 1) == 1; ++seen) ++acknowledged;
    // Vary the moment of the kill relative to the batch rhythm.
    std::this_thread::sleep_for(std::chrono::microseconds(700 * round));
    kill(pid, SIGKILL);
    while (read(fds[0], &done, 1) == 1) ++acknowledged;  // commits reported before the kill
    close(fds[0]);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the writer ended by itself, status " << status;
  }

  const std::vector<TrialRecord> loaded = RunStore::Open(path).LoadAll();
  std::map<int, std::vector<TrialRecord>> by_batch;
  for (const TrialRecord& t : loaded)
    by_batch[static_cast<int>(t.metrics.at("batch"))].push_back(t);
  int batches = 0;
  for (const auto& [b, rows] : by_batch) {
    EXPECT_EQ(b, batches++) << "batches are not contiguous";
    // LoadAll's id order is Batch's row order: each batch whole and as written.
    EXPECT_TRUE(rows == Batch(b)) << "batch " << b << " has " << rows.size() << " rows";
  }
  // Every reported commit is there; at most one unreported commit per kill.
  EXPECT_GE(batches, acknowledged);
  EXPECT_LE(batches, acknowledged + kRounds);
  EXPECT_EQ(RawDb(path).Column("PRAGMA integrity_check"), std::vector<std::string>{"ok"});
}

}  // namespace

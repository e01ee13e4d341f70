#include "results/run_store.h"

#include <fmt/format.h>
#include <sqlite3.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <utility>

#include "results/error.h"

namespace gd::results {
namespace {

constexpr int kSchemaVersion = 1;

constexpr const char* kCreateSchema = R"sql(
CREATE TABLE IF NOT EXISTS trials (
  trial_id    TEXT PRIMARY KEY NOT NULL,
  config_hash TEXT NOT NULL,
  benchmark TEXT NOT NULL, split TEXT NOT NULL, hand TEXT NOT NULL,
  method TEXT NOT NULL, variant TEXT NOT NULL, demos TEXT NOT NULL,
  object TEXT NOT NULL, task TEXT NOT NULL,
  grasp_index INTEGER NOT NULL,
  seed        INTEGER NOT NULL,
  status      TEXT NOT NULL CHECK (status IN ('success', 'failed', 'error')),
  outcome     TEXT NOT NULL,
  reason      TEXT NOT NULL,
  metrics     TEXT NOT NULL,
  timings     TEXT NOT NULL,
  details     TEXT);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);
)sql";

constexpr const char* kCreateRatings = R"sql(
CREATE TABLE IF NOT EXISTS ratings (
  rater TEXT NOT NULL, item TEXT NOT NULL, trial_id TEXT NOT NULL,
  intent       INTEGER CHECK (intent BETWEEN 1 AND 5),
  part_correct INTEGER CHECK (part_correct IN (0, 1)),
  source TEXT NOT NULL,
  PRIMARY KEY (rater, item));
)sql";

// Column order shared by the INSERT and the SELECT.
constexpr const char* kColumns =
    "trial_id, config_hash, benchmark, split, hand, method, variant, demos, object, task, "
    "grasp_index, seed, status, outcome, reason, metrics, timings, details";

struct Finalizer {
  void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};
using Statement = std::unique_ptr<sqlite3_stmt, Finalizer>;

[[noreturn]] void Fail(const std::filesystem::path& path, sqlite3* db, std::string_view what) {
  throw ResultsError(fmt::format("{}: {}: {}", path.string(), what, sqlite3_errmsg(db)));
}

Statement Prepare(const std::filesystem::path& path, sqlite3* db, const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    Fail(path, db, "preparing \"" + sql + "\"");
  }
  return Statement(stmt);
}

// Steps a SELECT: true while a row is ready.
bool NextRow(const std::filesystem::path& path, sqlite3* db, sqlite3_stmt* stmt) {
  const int rc = sqlite3_step(stmt);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) Fail(path, db, "reading");
  return false;
}

std::string Text(sqlite3_stmt* stmt, int column) {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, column));
  return text ? std::string(text, sqlite3_column_bytes(stmt, column)) : std::string();
}

void BindText(sqlite3_stmt* stmt, int index, const std::string& text) {
  sqlite3_bind_text(stmt, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}

std::string NumbersToJson(const std::map<std::string, double>& values, const TrialRecord& record,
                          std::string_view field) {
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [name, value] : values) {
    // JSON has no NaN or infinity; nlohmann would write null, which reads back
    // as "not measured" only by accident.
    if (!std::isfinite(value)) {
      throw ResultsError(
          fmt::format("trial {}: {}.{} is {}; store finite values only and leave "
                      "what was not measured out",
                      record.trial_id, field, name, value));
    }
    object[name] = value;
  }
  return object.dump();
}

std::map<std::string, double> JsonToNumbers(const std::filesystem::path& path,
                                            const std::string& trial_id, std::string_view column,
                                            const std::string& text) {
  const nlohmann::json object = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  std::map<std::string, double> values;
  bool ok = object.is_object();
  if (ok) {
    for (const auto& [name, value] : object.items()) {
      ok = ok && value.is_number();
      if (ok) values[name] = value.get<double>();
    }
  }
  if (!ok) {
    throw ResultsError(fmt::format("{}: trial {}: column {} is not a JSON object of numbers: {}",
                                   path.string(), trial_id, column, text));
  }
  return values;
}

}  // namespace

void RunStore::Closer::operator()(sqlite3* db) const { sqlite3_close(db); }

RunStore::RunStore(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}

void RunStore::Exec(const char* sql) const {
  if (sqlite3_exec(db_.get(), sql, nullptr, nullptr, nullptr) != SQLITE_OK) {
    Fail(path_, db_.get(), std::string("running \"") + sql + "\"");
  }
}

RunStore RunStore::Open(const std::filesystem::path& sqlite_path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(sqlite_path.c_str(), &raw,
                                 SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  RunStore store(sqlite_path, raw);
  if (rc != SQLITE_OK) Fail(sqlite_path, raw, "opening");
  sqlite3_busy_timeout(raw, 10000);
  // A damaged or foreign file is refused before anything is written to it:
  // what it still holds is the user's to recover.
  const auto refuse = [&](const std::string& what) {
    return ResultsError(fmt::format(
        "{}: {}; the file was left as it is (recover what it holds with `sqlite3 {} .recover`, "
        "or run into another folder)",
        sqlite_path.string(), what, sqlite_path.string()));
  };
  // The first value of a one-row PRAGMA; the first read of the header is
  // where a file that is not a database (or a torn one) fails.
  const auto pragma = [&](const char* sql) {
    sqlite3_stmt* raw_stmt = nullptr;
    const int prepared = sqlite3_prepare_v2(raw, sql, -1, &raw_stmt, nullptr);
    const Statement stmt(raw_stmt);
    if ((prepared == SQLITE_OK ? sqlite3_step(raw_stmt) : prepared) != SQLITE_ROW) {
      const int code = sqlite3_errcode(raw) & 0xff;
      if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
        throw refuse(fmt::format("not a readable results store ({})", sqlite3_errmsg(raw)));
      Fail(sqlite_path, raw, std::string("running \"") + sql + "\"");
    }
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(raw_stmt, 0));
    return std::string(text ? text : "");
  };
  // quick_check walks every page (milliseconds for 10⁴ trials): a torn or
  // overwritten page is found now, not halfway through a resumed run.
  if (const std::string check = pragma("PRAGMA quick_check(1)"); check != "ok")
    throw refuse(fmt::format("the results store is damaged (SQLite's quick_check: {})", check));
  const int version = std::stoi(pragma("PRAGMA user_version"));
  const bool has_tables = [&] {
    Statement tables = Prepare(sqlite_path, raw, "SELECT count(*) FROM sqlite_master");
    NextRow(sqlite_path, raw, tables.get());
    return sqlite3_column_int(tables.get(), 0) > 0;
  }();
  if (version == 0 && has_tables)
    throw refuse("a SQLite database that is not a results store (no schema version, other tables)");
  // FULL is the default for a rollback journal, but the crash guarantee rests on it.
  store.Exec("PRAGMA synchronous = FULL");
  if (version == 0) {
    store.Exec("BEGIN IMMEDIATE");
    store.Exec(kCreateSchema);
    store.Exec(fmt::format("PRAGMA user_version = {}", kSchemaVersion).c_str());
    store.Exec("COMMIT");
  } else if (version != kSchemaVersion) {
    throw ResultsError(fmt::format("{}: results store schema version {}, this build reads {}",
                                   sqlite_path.string(), version, kSchemaVersion));
  }
  return store;
}

void RunStore::InTransaction(const std::function<void()>& body) {
  Exec("BEGIN IMMEDIATE");
  try {
    body();
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void RunStore::PutBatch(const std::vector<TrialRecord>& records) {
  sqlite3* db = db_.get();
  InTransaction([&] {
    Statement insert = Prepare(path_, db,
                               fmt::format("INSERT OR REPLACE INTO trials ({}) VALUES "
                                           "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                                           kColumns));
    sqlite3_stmt* stmt = insert.get();
    for (const TrialRecord& r : records) {
      int i = 0;
      for (const std::string* text : {&r.trial_id, &r.config_hash, &r.benchmark, &r.split, &r.hand,
                                      &r.method, &r.variant, &r.demos, &r.object, &r.task}) {
        BindText(stmt, ++i, *text);
      }
      sqlite3_bind_int(stmt, ++i, r.grasp_index);
      sqlite3_bind_int64(stmt, ++i, static_cast<int64_t>(r.seed));
      BindText(stmt, ++i, ToString(r.status));
      BindText(stmt, ++i, r.outcome);
      BindText(stmt, ++i, r.reason);
      BindText(stmt, ++i, NumbersToJson(r.metrics, r, "metrics"));
      BindText(stmt, ++i, NumbersToJson(r.timings, r, "timings"));
      // NULL rather than '' keeps json_extract(details, ...) from failing on it.
      if (r.details_json.empty()) {
        sqlite3_bind_null(stmt, ++i);
      } else if (nlohmann::json::accept(r.details_json)) {
        BindText(stmt, ++i, r.details_json);
      } else {
        throw ResultsError("trial " + r.trial_id + ": details_json is not a JSON document");
      }
      if (sqlite3_step(stmt) != SQLITE_DONE) Fail(path_, db, "writing trial " + r.trial_id);
      sqlite3_reset(stmt);
    }
  });
}

std::set<std::string> RunStore::FinishedIds() const {
  Statement stmt = Prepare(path_, db_.get(), "SELECT trial_id FROM trials");
  std::set<std::string> ids;
  while (NextRow(path_, db_.get(), stmt.get())) ids.insert(Text(stmt.get(), 0));
  return ids;
}

std::vector<TrialRecord> RunStore::LoadAll() const {
  Statement stmt =
      Prepare(path_, db_.get(), fmt::format("SELECT {} FROM trials ORDER BY trial_id", kColumns));
  sqlite3_stmt* s = stmt.get();
  std::vector<TrialRecord> records;
  while (NextRow(path_, db_.get(), s)) {
    TrialRecord& r = records.emplace_back();
    int i = 0;
    for (std::string* text : {&r.trial_id, &r.config_hash, &r.benchmark, &r.split, &r.hand,
                              &r.method, &r.variant, &r.demos, &r.object, &r.task}) {
      *text = Text(s, i++);
    }
    r.grasp_index = sqlite3_column_int(s, i++);
    r.seed = static_cast<uint64_t>(sqlite3_column_int64(s, i++));
    r.status = ParseTrialStatus(Text(s, i++));
    r.outcome = Text(s, i++);
    r.reason = Text(s, i++);
    r.metrics = JsonToNumbers(path_, r.trial_id, "metrics", Text(s, i++));
    r.timings = JsonToNumbers(path_, r.trial_id, "timings", Text(s, i++));
    r.details_json = Text(s, i++);
  }
  return records;
}

void RunStore::PutRatings(const std::vector<Rating>& ratings) {
  sqlite3* db = db_.get();
  InTransaction([&] {
    Exec(kCreateRatings);
    Statement insert = Prepare(path_, db,
                               "INSERT OR REPLACE INTO ratings (rater, item, trial_id, intent, "
                               "part_correct, source) VALUES (?, ?, ?, ?, ?, ?)");
    sqlite3_stmt* stmt = insert.get();
    for (const Rating& r : ratings) {
      BindText(stmt, 1, r.rater);
      BindText(stmt, 2, r.item);
      BindText(stmt, 3, r.trial_id);
      r.intent ? sqlite3_bind_int(stmt, 4, *r.intent) : sqlite3_bind_null(stmt, 4);
      r.part_correct ? sqlite3_bind_int(stmt, 5, *r.part_correct) : sqlite3_bind_null(stmt, 5);
      BindText(stmt, 6, r.source);
      if (sqlite3_step(stmt) != SQLITE_DONE) {
        Fail(path_, db, fmt::format("writing rating {} × {} ({})", r.rater, r.item, r.source));
      }
      sqlite3_reset(stmt);
    }
  });
}

std::vector<Rating> RunStore::LoadRatings() const {
  Statement exists = Prepare(
      path_, db_.get(), "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'ratings'");
  if (!NextRow(path_, db_.get(), exists.get())) return {};
  Statement stmt = Prepare(path_, db_.get(),
                           "SELECT rater, item, trial_id, intent, part_correct, source FROM "
                           "ratings ORDER BY trial_id, rater, item");
  sqlite3_stmt* s = stmt.get();
  std::vector<Rating> ratings;
  while (NextRow(path_, db_.get(), s)) {
    Rating& r = ratings.emplace_back();
    r.rater = Text(s, 0);
    r.item = Text(s, 1);
    r.trial_id = Text(s, 2);
    if (sqlite3_column_type(s, 3) != SQLITE_NULL) r.intent = sqlite3_column_int(s, 3);
    if (sqlite3_column_type(s, 4) != SQLITE_NULL) r.part_correct = sqlite3_column_int(s, 4) != 0;
    r.source = Text(s, 5);
  }
  return ratings;
}

void RunStore::SetMeta(const std::string& key, const std::string& value) {
  Statement stmt =
      Prepare(path_, db_.get(), "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)");
  BindText(stmt.get(), 1, key);
  BindText(stmt.get(), 2, value);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) Fail(path_, db_.get(), "writing meta " + key);
}

std::optional<std::string> RunStore::GetMeta(const std::string& key) const {
  Statement stmt = Prepare(path_, db_.get(), "SELECT value FROM meta WHERE key = ?");
  BindText(stmt.get(), 1, key);
  if (!NextRow(path_, db_.get(), stmt.get())) return std::nullopt;
  return Text(stmt.get(), 0);
}

std::map<std::string, std::string> RunStore::AllMeta() const {
  Statement stmt = Prepare(path_, db_.get(), "SELECT key, value FROM meta");
  std::map<std::string, std::string> meta;
  while (NextRow(path_, db_.get(), stmt.get())) meta[Text(stmt.get(), 0)] = Text(stmt.get(), 1);
  return meta;
}

}  // namespace gd::results

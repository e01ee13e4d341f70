#include "results/history.h"

#include <fmt/format.h>
#include <sqlite3.h>

#include "results/error.h"

namespace gd::results {
namespace {

constexpr int kHistorySchemaVersion = 1;
constexpr int kHistoryApplicationId = 0x4744484e;  // "GDHN"

constexpr const char* kCreateHistory = R"(
CREATE TABLE nights (id INTEGER PRIMARY KEY AUTOINCREMENT, recorded_at TEXT NOT NULL,
  run_dir TEXT NOT NULL, suite TEXT NOT NULL, git TEXT NOT NULL, config_hash TEXT NOT NULL,
  summary TEXT NOT NULL, compared_with INTEGER, regressions INTEGER NOT NULL);
)";

[[noreturn]] void Fail(const std::filesystem::path& path, sqlite3* db, const std::string& what) {
  throw ResultsError(
      fmt::format("{}: {}: {}", path.string(), what, db ? sqlite3_errmsg(db) : "out of memory"));
}

struct StatementCloser {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Statement = std::unique_ptr<sqlite3_stmt, StatementCloser>;

Statement Prepare(const std::filesystem::path& path, sqlite3* db, const std::string& sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &raw, nullptr) != SQLITE_OK)
    Fail(path, db, "preparing \"" + sql + "\"");
  return Statement(raw);
}

std::string Text(sqlite3_stmt* s, int column) {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(s, column));
  return text ? text : "";
}

}  // namespace

void RunHistory::Closer::operator()(sqlite3* db) const { sqlite3_close(db); }

RunHistory::RunHistory(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}

RunHistory RunHistory::Open(const std::filesystem::path& path) {
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  RunHistory history(path, raw);
  if (rc != SQLITE_OK) Fail(path, raw, "opening");
  sqlite3_busy_timeout(raw, 10000);
  auto one_int = [&](const char* sql) {
    const Statement s = Prepare(path, raw, sql);
    if (sqlite3_step(s.get()) != SQLITE_ROW) Fail(path, raw, std::string("running ") + sql);
    return sqlite3_column_int(s.get(), 0);
  };
  // SQLite's application_id tells a history from a results store or any
  // other database, which is refused untouched.
  const int application = one_int("PRAGMA application_id");
  const int version = one_int("PRAGMA user_version");
  const bool empty = one_int("SELECT count(*) FROM sqlite_master") == 0;
  if (application != kHistoryApplicationId && !(application == 0 && empty))
    throw ResultsError(fmt::format(
        "{}: a SQLite database that is not a nightly history (a results store, or another "
        "program's); give --history a file of its own",
        path.string()));
  if (empty) {
    const std::string create = fmt::format(
        "BEGIN IMMEDIATE; {} PRAGMA user_version = {}; PRAGMA application_id = {}; COMMIT;",
        kCreateHistory, kHistorySchemaVersion, kHistoryApplicationId);
    if (sqlite3_exec(raw, create.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK)
      Fail(path, raw, "creating the history");
  } else if (version != kHistorySchemaVersion) {
    throw ResultsError(fmt::format("{}: nightly history schema version {}, this build reads {}",
                                   path.string(), version, kHistorySchemaVersion));
  }
  return history;
}

int64_t RunHistory::Append(const Night& night) {
  sqlite3* db = db_.get();
  const Statement s =
      Prepare(path_, db,
              "INSERT INTO nights (recorded_at, run_dir, suite, git, config_hash, "
              "summary, compared_with, regressions) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  const std::string run_dir = night.run_dir.string(), summary = night.summary.dump();
  const std::string* texts[] = {&night.recorded_at, &run_dir,           &night.suite,
                                &night.git,         &night.config_hash, &summary};
  for (int i = 0; i < 6; ++i)
    sqlite3_bind_text(s.get(), i + 1, texts[i]->c_str(), -1, SQLITE_TRANSIENT);
  if (night.compared_with)
    sqlite3_bind_int64(s.get(), 7, *night.compared_with);
  else
    sqlite3_bind_null(s.get(), 7);
  sqlite3_bind_int(s.get(), 8, night.regressions);
  if (sqlite3_step(s.get()) != SQLITE_DONE) Fail(path_, db, "adding a night");
  return sqlite3_last_insert_rowid(db);
}

std::vector<Night> RunHistory::Query(const std::string& where,
                                     const std::vector<std::string>& args) const {
  sqlite3* db = db_.get();
  const Statement s = Prepare(path_, db,
                              "SELECT id, recorded_at, run_dir, suite, git, config_hash, summary, "
                              "compared_with, regressions FROM nights " +
                                  where);
  for (size_t i = 0; i < args.size(); ++i)
    sqlite3_bind_text(s.get(), static_cast<int>(i + 1), args[i].c_str(), -1, SQLITE_TRANSIENT);
  std::vector<Night> nights;
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    Night n;
    n.id = sqlite3_column_int64(s.get(), 0);
    n.recorded_at = Text(s.get(), 1);
    n.run_dir = Text(s.get(), 2);
    n.suite = Text(s.get(), 3);
    n.git = Text(s.get(), 4);
    n.config_hash = Text(s.get(), 5);
    try {
      n.summary = nlohmann::ordered_json::parse(Text(s.get(), 6));
    } catch (const nlohmann::json::exception& e) {
      throw ResultsError(
          fmt::format("{}: night {}: its summary is not JSON: {}", path_.string(), n.id, e.what()));
    }
    if (sqlite3_column_type(s.get(), 7) != SQLITE_NULL)
      n.compared_with = sqlite3_column_int64(s.get(), 7);
    n.regressions = sqlite3_column_int(s.get(), 8);
    nights.push_back(std::move(n));
  }
  if (rc != SQLITE_DONE) Fail(path_, db, "reading the nights");
  return nights;
}

std::vector<Night> RunHistory::Nights() const { return Query("ORDER BY id", {}); }

std::optional<Night> RunHistory::NightOf(const std::filesystem::path& run_dir) const {
  std::vector<Night> nights = Query("WHERE run_dir = ? ORDER BY id LIMIT 1", {run_dir.string()});
  if (nights.empty()) return std::nullopt;
  return std::move(nights.front());
}

std::optional<Night> RunHistory::LastComparable(const std::string& suite,
                                                const std::string& config_hash) const {
  std::vector<Night> nights =
      Query("WHERE suite = ? AND config_hash = ? ORDER BY id DESC LIMIT 1", {suite, config_hash});
  if (nights.empty()) return std::nullopt;
  return std::move(nights.front());
}

}  // namespace gd::results

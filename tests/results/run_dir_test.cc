#include "results/run_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "results/error.h"
#include "results/run_store.h"
#include "results/tables.h"
#include "tests/support/test_support.h"

namespace {

using gd::results::MergeRuns;
using gd::results::ResultsError;
using gd::results::RunStore;
using gd::results::TrialRecord;
using gd::results::TrialStatus;
using gd::testing::ReadFile;
using gd::testing::ScratchDir;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ResultsError& e) {
    return e.what();
  }
  return "";
}

TrialRecord Trial(const std::string& id, double success, double seconds = 0.5) {
  TrialRecord r;
  r.trial_id = id;
  r.config_hash = "h1";
  r.benchmark = "dexgraspnet";
  r.split = "seen";
  r.hand = "shadow";
  r.method = "graspdreamer";
  r.variant = "full";
  r.status = success == 1 ? TrialStatus::kSuccess : TrialStatus::kFailed;
  r.outcome = success == 1 ? "held" : "slipped";
  r.metrics = {{"success", success}};
  r.timings = {{"total", seconds}};
  return r;
}

// A shard folder: a store with `trials` and meta, as the harness leaves it.
std::filesystem::path Shard(const ScratchDir& root, const std::string& name,
                            const std::vector<TrialRecord>& trials,
                            const std::string& config_hash = "h1") {
  const std::filesystem::path dir = root.path() / name;
  std::filesystem::create_directories(dir);
  RunStore store = RunStore::Open(dir / "results.sqlite");
  store.PutBatch(trials);
  store.SetMeta("suite", "mini");
  store.SetMeta("git", "abc");
  store.SetMeta("config_hash", config_hash);
  store.SetMeta("shard", name);
  return dir;
}

std::vector<std::string> Ids(const std::vector<TrialRecord>& records) {
  std::vector<std::string> ids;
  for (const TrialRecord& r : records) ids.push_back(r.trial_id);
  return ids;
}

TEST(MergeRuns, DisjointShardsMergeIntoTheirUnion) {
  ScratchDir root("merge");
  const auto a = Shard(root, "a", {Trial("t1", 1), Trial("t3", 0)});
  const auto b = Shard(root, "b", {Trial("t2", 1)});
  gd::testing::WriteFile(a / "config.resolved.yaml", "suite: mini\n");
  const auto out = root.path() / "all";
  MergeRuns({a, b}, out);

  const RunStore merged = RunStore::Open(out / "results.sqlite");
  EXPECT_EQ(Ids(merged.LoadAll()), (std::vector<std::string>{"t1", "t2", "t3"}));
  EXPECT_EQ(merged.GetMeta("shard"), "a");  // the first input's meta
  EXPECT_EQ(merged.GetMeta("merged_from"), Json({a.string(), b.string()}).dump());
  EXPECT_EQ(ReadFile(out / "config.resolved.yaml"), "suite: mini\n");

  const Json summary = Json::parse(ReadFile(out / "summary.json"));
  EXPECT_EQ(summary["suite"], "mini");
  EXPECT_EQ(summary["config_hash"], "h1");
  ASSERT_EQ(summary["rows"].size(), 1u);
  EXPECT_EQ(summary["rows"][0]["n"], 3);
  EXPECT_EQ(summary["rows"][0]["success"], 0.666667);
  EXPECT_EQ(ReadFile(out / "tables" / "summary.md"),
            gd::results::FormatTable(summary, gd::results::TableFormat::kMarkdown));
  EXPECT_TRUE(std::filesystem::exists(out / "tables" / "summary.tex"));
  EXPECT_TRUE(std::filesystem::exists(out / "tables" / "summary.csv"));
}

TEST(MergeRuns, TrialInSeveralShardsIsTakenOnceFromTheFirst) {
  ScratchDir root("merge");
  // Same trial, rerun elsewhere: only its timing differs.
  const auto a = Shard(root, "a", {Trial("t1", 1, 0.5), Trial("t2", 0)});
  const auto b = Shard(root, "b", {Trial("t1", 1, 0.9)});
  const auto out = root.path() / "all";
  MergeRuns({a, b}, out);
  const std::vector<TrialRecord> merged = RunStore::Open(out / "results.sqlite").LoadAll();
  EXPECT_EQ(Ids(merged), (std::vector<std::string>{"t1", "t2"}));
  EXPECT_EQ(merged[0].timings.at("total"), 0.5);
}

TEST(MergeRuns, ConflictingTrialIsAnErrorNamingItAndBothRuns) {
  ScratchDir root("merge");
  const auto a = Shard(root, "a", {Trial("t1", 1)});
  const auto b = Shard(root, "b", {Trial("t1", 0)});
  const auto out = root.path() / "all";
  EXPECT_EQ(ErrorOf([&] {
              MergeRuns({a, b}, out);
            }),
            "merge: trial t1 differs between " + a.string() + " and " + b.string());
  EXPECT_FALSE(std::filesystem::exists(out / "results.sqlite"));
}

TEST(MergeRuns, DifferentConfigsAreAnErrorNamingBothHashes) {
  ScratchDir root("merge");
  const auto a = Shard(root, "a", {Trial("t1", 1)}, "h1");
  const auto b = Shard(root, "b", {Trial("t2", 1)}, "h2");
  EXPECT_EQ(ErrorOf([&] {
              MergeRuns({a, b}, root.path() / "all");
            }),
            "merge: runs of different configs: " + a.string() + " has config_hash 'h1', " +
                b.string() + " has 'h2'");
}

TEST(MergeRuns, MissingInputOrExistingOutputIsAnError) {
  ScratchDir root("merge");
  const auto a = Shard(root, "a", {Trial("t1", 1)});
  EXPECT_THAT(ErrorOf([&] {
                MergeRuns({a, root.path() / "nowhere"}, root.path() / "all");
              }),
              HasSubstr("nowhere: no results.sqlite"));
  EXPECT_FALSE(std::filesystem::exists(root.path() / "nowhere"));
  EXPECT_THAT(ErrorOf([&] { MergeRuns({a}, a); }), HasSubstr("results.sqlite exists"));
}

TEST(WriteSummary, ReplacesTheFileWhole) {
  ScratchDir root("summary");
  const Json first = {{"schema", 1}, {"rows", Json::array()}};
  const Json second = {{"schema", 1}, {"rows", {{{"n", 2}}}}};
  gd::results::WriteSummary(root.path() / "run", first);
  gd::results::WriteSummary(root.path() / "run", second);
  EXPECT_EQ(ReadFile(root.path() / "run" / "summary.json"), second.dump(2) + "\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(root.path() / "run"),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left behind
}

}  // namespace

#include "results/summary.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "results/clustered.h"
#include "results/error.h"

namespace {

using gd::results::ResultsError;
using gd::results::Summarize;
using gd::results::SummaryMeta;
using gd::results::TrialRecord;
using gd::results::TrialStatus;
using gd::results::WilsonInterval95;
using gd::results::WithoutTimings;

// References: the closed formula (Wilson 1927; Newcombe 1998, Stat. Med. 17:857,
// method 3) with z = 1.959963984540054, evaluated by hand in double precision:
//   centre = (p + z²/2n) / (1 + z²/n),
//   half   = z / (1 + z²/n) · sqrt(p(1-p)/n + z²/4n²).
TEST(WilsonInterval95, MatchesClosedFormula) {
  struct Case {
    int successes, n;
    double lo, hi;
  };
  for (const Case& c :
       {Case{0, 10, 0.0, 0.277532800}, Case{5, 10, 0.236593091, 0.763406909},
        Case{10, 10, 0.722467200, 1.0}, Case{81, 263, 0.255288520, 0.366209577},
        Case{15, 148, 0.062386400, 0.160487242}, Case{1, 29, 0.006113214, 0.171755219}}) {
    const auto [lo, hi] = WilsonInterval95(c.successes, c.n);
    EXPECT_NEAR(lo, c.lo, 1e-6) << c.successes << "/" << c.n;
    EXPECT_NEAR(hi, c.hi, 1e-6) << c.successes << "/" << c.n;
  }
}

// Newcombe 1998, Table II, "score method" to 4 decimals: 81/263 -> 0.2553-0.3662,
// 15/148 -> 0.0624-0.1605, 0/20 -> 0.0000-0.1611.
TEST(WilsonInterval95, MatchesNewcombesPublishedExamples) {
  auto [lo, hi] = WilsonInterval95(81, 263);
  EXPECT_NEAR(lo, 0.2553, 5e-5);
  EXPECT_NEAR(hi, 0.3662, 5e-5);
  std::tie(lo, hi) = WilsonInterval95(15, 148);
  EXPECT_NEAR(lo, 0.0624, 5e-5);
  EXPECT_NEAR(hi, 0.1605, 5e-5);
  std::tie(lo, hi) = WilsonInterval95(0, 20);
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.1611, 5e-5);
}

TEST(WilsonInterval95, EmptyIsNanAndImpossibleCountsThrow) {
  const auto [lo, hi] = WilsonInterval95(0, 0);
  EXPECT_TRUE(std::isnan(lo));
  EXPECT_TRUE(std::isnan(hi));
  EXPECT_THROW(WilsonInterval95(4, 3), ResultsError);
  EXPECT_THROW(WilsonInterval95(-1, 3), ResultsError);
}

TrialRecord Trial(std::string id, std::string split, std::string variant, TrialStatus status,
                  std::string outcome, std::map<std::string, double> metrics,
                  std::map<std::string, double> timings = {}, std::string object = "mug") {
  TrialRecord r;
  r.trial_id = std::move(id);
  r.benchmark = "dexgraspnet";
  r.split = std::move(split);
  r.hand = "shadow";
  r.method = "graspdreamer";
  r.variant = std::move(variant);
  r.object = std::move(object);
  r.task = "drink";
  r.status = status;
  r.outcome = std::move(outcome);
  r.metrics = std::move(metrics);
  r.timings = std::move(timings);
  return r;
}

std::vector<TrialRecord> Records() {
  using S = TrialStatus;
  std::vector<TrialRecord> records = {
      // Group (seen, full): clusters mug (t1, t4), cup (t2), pan (t3); the
      // error trial's success=1 must not count.
      Trial("t1", "seen", "full", S::kSuccess, "held",
            {{"success", 1}, {"pia", 1}, {"penetration_max_mm", 1.5}}, {{"total", 0.2}}, "mug"),
      Trial("t2", "seen", "full", S::kFailed, "slipped",
            {{"success", 0}, {"pia", 0}, {"penetration_max_mm", 2.5}}, {{"total", 0.4}}, "cup"),
      Trial("t3", "seen", "full", S::kError, "diverged", {{"success", 1}}, {{"total", 0.3}}, "pan"),
      Trial("t4", "seen", "full", S::kSuccess, "", {{"success", 1}}, {{"total", 0.1}}, "mug"),
      // Group (seen, hand_opt=off): intent only, no timings; clusters mug, cup.
      Trial("t5", "seen", "hand_opt=off", S::kFailed, "dropped", {{"success", 0}, {"intent", 4}},
            {}, "mug"),
      Trial("t6", "seen", "hand_opt=off", S::kSuccess, "held", {{"success", 1}, {"intent", 3}}, {},
            "cup"),
      // Group (unseen, full): only an error.
      Trial("t7", "unseen", "full", S::kError, "timeout", {}),
  };
  return records;
}

const SummaryMeta kMeta{"mini", "abc123", "cfg42"};

// The documented seed of a row: FNV-1a over each key's value and a '|'.
uint64_t RowSeed(const std::vector<std::string>& keys) {
  uint64_t hash = 14695981039346656037ull;
  for (const std::string& key : keys) {
    for (unsigned char c : key + "|") {
      hash ^= c;
      hash *= 1099511628211ull;
    }
  }
  return hash;
}

void ExpectInterval(const nlohmann::ordered_json& ci, std::pair<double, double> want) {
  ASSERT_TRUE(ci.is_array());
  EXPECT_NEAR(ci[0].get<double>(), want.first, 1e-6);
  EXPECT_NEAR(ci[1].get<double>(), want.second, 1e-6);
}

TEST(Summarize, EveryFieldAsComputedByHand) {
  using gd::results::ClusterBootstrapInterval95;
  const nlohmann::ordered_json summary = Summarize(Records(), kMeta);
  ASSERT_EQ(summary["rows"].size(), 3u);
  EXPECT_EQ(summary["schema"], 1);
  EXPECT_EQ(summary["git"], "abc123");
  EXPECT_EQ(summary["config_hash"], "cfg42");
  EXPECT_TRUE(summary["intent_alpha"].is_null());

  // Every trial counts: success 2/4 (t3 is in error, so a failure however it
  // recorded success); three clusters; the interval resamples the clusters.
  const auto& full = summary["rows"][0];
  EXPECT_EQ(full["n"], 4);
  EXPECT_EQ(full["n_failed"], 1);
  EXPECT_EQ(full["n_diverged"], 1);
  EXPECT_EQ(full["n_clusters"], 3);
  EXPECT_EQ(full["complete"], false);
  EXPECT_EQ(full["success"], 0.5);
  ExpectInterval(full["success_ci95"],
                 ClusterBootstrapInterval95(
                     {{"cup|drink", 0, 1}, {"mug|drink", 2, 2}, {"pan|drink", 0, 1}},
                     RowSeed({"dexgraspnet", "seen", "shadow", "graspdreamer", "full", ""})));
  EXPECT_EQ(full["pia"], 0.5);
  EXPECT_EQ(full["penetration_max_mm"], 2.0);
  EXPECT_EQ(full["seconds_per_trial"], 0.25);
  EXPECT_EQ(full["outcomes"].dump(), R"({"diverged":1,"held":1,"slipped":1,"success":1})");

  // success 1/2 over two clusters; intent (4+3)/2, its t interval 3.5 ± 12.706
  // · 0.5 clamped to the scale [1, 5].
  const auto& off = summary["rows"][1];
  EXPECT_EQ(off["variant"], "hand_opt=off");
  EXPECT_EQ(off["n"], 2);
  EXPECT_EQ(off["n_clusters"], 2);
  EXPECT_EQ(off["complete"], true);
  EXPECT_EQ(off["success"], 0.5);
  ExpectInterval(off["success_ci95"],
                 ClusterBootstrapInterval95({{"cup|drink", 1, 1}, {"mug|drink", 0, 1}},
                                            RowSeed({"dexgraspnet", "seen", "shadow",
                                                     "graspdreamer", "hand_opt=off", ""})));
  EXPECT_EQ(off["intent"], 3.5);
  EXPECT_EQ(off["intent_ci95"].dump(), "[1.0,5.0]");
  EXPECT_TRUE(off["pia"].is_null());
  EXPECT_TRUE(off["penetration_max_mm"].is_null());

  // A row of one error: success 0 of 1, incomplete, never silently empty.
  const auto& unseen = summary["rows"][2];
  EXPECT_EQ(unseen["n"], 1);
  EXPECT_EQ(unseen["n_failed"], 1);
  EXPECT_EQ(unseen["complete"], false);
  EXPECT_EQ(unseen["success"], 0.0);
  EXPECT_EQ(unseen["success_ci95"].dump(), "[0.0,0.0]");
  EXPECT_EQ(unseen["outcomes"].dump(), R"({"timeout":1})");
}

TEST(Summarize, CopiesOfAClusterDoNotNarrowItsInterval) {
  // 11 (object, task) pairs, the first 7 succeeding; then each pair tried
  // three times (three seeds) with the same outcome: the same rate, and the
  // interval does not narrow, as a Wilson interval over 33 trials would.
  std::vector<TrialRecord> once, thrice;
  for (int pair = 0; pair < 11; ++pair) {
    const bool ok = pair < 7;
    for (int seed = 0; seed < 3; ++seed) {
      TrialRecord r =
          Trial(fmt::format("p{}s{}", pair, seed), "seen", "full",
                ok ? TrialStatus::kSuccess : TrialStatus::kFailed, ok ? "held" : "dropped",
                {{"success", ok ? 1.0 : 0.0}}, {}, fmt::format("object{}", pair));
      if (seed == 0) once.push_back(r);
      thrice.push_back(r);
    }
  }
  const auto a = Summarize(once, kMeta)["rows"][0], b = Summarize(thrice, kMeta)["rows"][0];
  EXPECT_EQ(a["n_clusters"], 11);
  EXPECT_EQ(b["n_clusters"], 11);
  EXPECT_EQ(a["success"], b["success"]);
  EXPECT_EQ(a["success_ci95"], b["success_ci95"]);
  const auto [wilson_lo, wilson_hi] = WilsonInterval95(21, 33);
  EXPECT_GT(b["success_ci95"][1].get<double>() - b["success_ci95"][0].get<double>(),
            wilson_hi - wilson_lo);
}

TEST(Summarize, TextDoesNotDependOnRecordOrder) {
  std::vector<TrialRecord> records = Records();
  // A sum that depends on the order of addition: (1e16 - 1e16) + 1 = 1, but
  // (1 - 1e16) + 1e16 = 0. In trial_id order the mean is 1/3.
  for (const auto& [id, mm] :
       {std::pair{"p1", 1e16}, std::pair{"p2", -1e16}, std::pair{"p3", 1.0}}) {
    records.push_back(Trial(id, "unseen", "full", TrialStatus::kSuccess, "held",
                            {{"success", 1}, {"penetration_max_mm", mm}}));
  }
  const nlohmann::ordered_json forward = Summarize(records, kMeta);
  EXPECT_EQ(forward["rows"][2]["penetration_max_mm"], 0.333333);
  std::reverse(records.begin(), records.end());
  EXPECT_EQ(Summarize(records, kMeta).dump(), forward.dump());
  std::rotate(records.begin(), records.begin() + 4, records.end());
  EXPECT_EQ(Summarize(records, kMeta).dump(), forward.dump());
}

TEST(Summarize, GroupByPicksTheRowKeys) {
  const nlohmann::ordered_json summary = Summarize(Records(), kMeta, {"variant"});
  ASSERT_EQ(summary["rows"].size(), 2u);
  const auto& full = summary["rows"][0];
  EXPECT_EQ(full.begin().key(), "variant");
  EXPECT_EQ(full["variant"], "full");
  EXPECT_EQ(full["n"], 5);
  EXPECT_EQ(full["n_failed"], 2);
  EXPECT_FALSE(full.contains("split"));
  EXPECT_EQ(summary["rows"][1]["variant"], "hand_opt=off");

  EXPECT_EQ(Summarize(Records(), kMeta, {})["rows"][0]["n"], 7);
  EXPECT_THROW(Summarize(Records(), kMeta, {"colour"}), ResultsError);
  EXPECT_THROW(Summarize(Records(), kMeta, {"split", "split"}), ResultsError);
}

TEST(Summarize, SuccessOtherThanZeroOrOneNamesTheTrial) {
  std::vector<TrialRecord> records = Records();
  records[1].metrics["success"] = 0.5;
  try {
    Summarize(records, kMeta);
    FAIL() << "no error";
  } catch (const ResultsError& e) {
    EXPECT_NE(std::string(e.what()).find("trial t2"), std::string::npos) << e.what();
  }
}

TEST(Summarize, WithoutTimingsDropsOnlySecondsPerTrial) {
  std::vector<TrialRecord> slower = Records();
  for (TrialRecord& r : slower) r.timings["total"] = 9;
  const nlohmann::ordered_json a = Summarize(Records(), kMeta), b = Summarize(slower, kMeta);
  EXPECT_NE(a.dump(), b.dump());
  EXPECT_EQ(WithoutTimings(a).dump(), WithoutTimings(b).dump());
  const nlohmann::ordered_json stripped = WithoutTimings(a);
  EXPECT_FALSE(stripped["rows"][0].contains("seconds_per_trial"));
  EXPECT_EQ(stripped["rows"][0].size(), a["rows"][0].size() - 1);
}

}  // namespace

namespace {

TEST(FailedPhases, CountsEachTrialWhereItEnded) {
  auto trial = [](const std::string& id, const std::string& hand, TrialStatus status,
                  const std::string& details) {
    TrialRecord r;
    r.trial_id = id;
    r.benchmark = "mini";
    r.hand = hand;
    r.method = "m";
    r.status = status;
    r.details_json = details;
    return r;
  };
  const std::vector<TrialRecord> records = {
      trial("a", "allegro", TrialStatus::kSuccess, R"({"squeeze_delta":[],"failed_phase":""})"),
      trial("b", "allegro", TrialStatus::kFailed,
            R"({"squeeze_delta":[0.1],"failed_phase":"squeeze"})"),
      trial("c", "allegro", TrialStatus::kFailed,
            R"({"squeeze_delta":[0.1],"failed_phase":"pull +x"})"),
      trial("d", "allegro", TrialStatus::kFailed,
            R"({"squeeze_delta":[0.1],"failed_phase":"squeeze"})"),
      trial("e", "allegro", TrialStatus::kFailed, R"({"planner":"no plan"})"),
      trial("f", "shadow", TrialStatus::kError, ""),
      trial("g", "shadow", TrialStatus::kFailed, R"({"squeeze_delta":[]})")};
  const std::vector<std::string> keys = {"hand", "method"};
  const auto phases = gd::results::FailedPhases(records, keys);
  ASSERT_EQ(phases.size(), 2u);
  EXPECT_EQ(phases[0]["hand"], "allegro");
  EXPECT_EQ(phases[0]["n"], 5);
  EXPECT_EQ(phases[0]["phases"]["held"], 1);
  EXPECT_EQ(phases[0]["phases"]["squeeze"], 2);
  EXPECT_EQ(phases[0]["phases"]["pull +x"], 1);
  EXPECT_EQ(phases[0]["phases"]["not simulated"], 1);
  EXPECT_EQ(phases[1]["phases"]["error"], 1);
  EXPECT_EQ(phases[1]["phases"]["unknown"], 1);
  // Columns in the protocol's order, each reached by some trial.
  EXPECT_EQ(gd::results::FormatFailedPhases(phases, keys),
            "| hand | method | n | held | not simulated | squeeze | pull +x | unknown | error |\n"
            "| :--- | :--- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n"
            "| allegro | m | 5 | 1 | 1 | 2 | 1 | 0 | 0 |\n"
            "| shadow | m | 2 | 0 | 0 | 0 | 0 | 1 | 1 |\n");
}

}  // namespace

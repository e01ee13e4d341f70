#include "results/summary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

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
                  std::map<std::string, double> timings = {}) {
  TrialRecord r;
  r.trial_id = std::move(id);
  r.benchmark = "dexgraspnet";
  r.split = std::move(split);
  r.hand = "shadow";
  r.method = "graspdreamer";
  r.variant = std::move(variant);
  r.status = status;
  r.outcome = std::move(outcome);
  r.metrics = std::move(metrics);
  r.timings = std::move(timings);
  return r;
}

std::vector<TrialRecord> Records() {
  using S = TrialStatus;
  std::vector<TrialRecord> records = {
      // Group (seen, full): the error trial's success=1 must not count.
      Trial("t1", "seen", "full", S::kSuccess, "held",
            {{"success", 1}, {"pia", 1}, {"penetration_max_mm", 1.5}}, {{"total", 0.2}}),
      Trial("t2", "seen", "full", S::kFailed, "slipped",
            {{"success", 0}, {"pia", 0}, {"penetration_max_mm", 2.5}}, {{"total", 0.4}}),
      Trial("t3", "seen", "full", S::kError, "diverged", {{"success", 1}}, {{"total", 0.3}}),
      Trial("t4", "seen", "full", S::kSuccess, "", {{"success", 1}}, {{"total", 0.1}}),
      // Group (seen, hand_opt=off): intent only, no timings.
      Trial("t5", "seen", "hand_opt=off", S::kFailed, "dropped", {{"success", 0}, {"intent", 4}}),
      Trial("t6", "seen", "hand_opt=off", S::kSuccess, "held", {{"success", 1}, {"intent", 3}}),
      // Group (unseen, full): only an error.
      Trial("t7", "unseen", "full", S::kError, "timeout", {}),
  };
  return records;
}

const SummaryMeta kMeta{"mini", "abc123", "cfg42"};

TEST(Summarize, EveryFieldAsComputedByHand) {
  const nlohmann::ordered_json summary = Summarize(Records(), kMeta);
  EXPECT_EQ(
      summary.dump(),
      R"({"schema":1,"suite":"mini","git":"abc123","config_hash":"cfg42","intent_alpha":null,)"
      R"("pia_human_alpha":null,"rows":[)"
      // n=4, n_failed=1; success 2/3 over t1, t2, t4; Wilson(2, 3) = 0.2076596..,
      // 0.9385081..; pia (1+0)/2; penetration (1.5+2.5)/2; seconds (0.2+0.4+0.3+0.1)/4.
      R"({"benchmark":"dexgraspnet","split":"seen","hand":"shadow","method":"graspdreamer",)"
      R"("variant":"full","demos":"","n":4,"n_failed":1,"success":0.666667,)"
      R"("success_ci95":[0.20766,0.938508],"pia":0.5,"intent":null,"intent_ci95":null,)"
      R"("pia_human":null,"pia_human_ci95":null,)"
      R"("penetration_max_mm":2.0,"seconds_per_trial":0.25,)"
      R"("physics_success":null,"outcomes":{"diverged":1,"held":1,"slipped":1,"success":1}},)"
      // success 1/2, Wilson(1, 2) = 0.0945312.., 0.9054688..; intent (4+3)/2, its t
      // interval 3.5 ± 12.706 · 0.5 clamped to the scale [1, 5].
      R"({"benchmark":"dexgraspnet","split":"seen","hand":"shadow","method":"graspdreamer",)"
      R"("variant":"hand_opt=off","demos":"","n":2,"n_failed":0,"success":0.5,)"
      R"("success_ci95":[0.0945312,0.905469],"pia":null,"intent":3.5,"intent_ci95":[1.0,5.0],)"
      R"("pia_human":null,"pia_human_ci95":null,)"
      R"("penetration_max_mm":null,"seconds_per_trial":null,"physics_success":null,"outcomes":{"dropped":1,"held":1}},)"
      R"({"benchmark":"dexgraspnet","split":"unseen","hand":"shadow","method":"graspdreamer",)"
      R"("variant":"full","demos":"","n":1,"n_failed":1,"success":null,"success_ci95":null,)"
      R"("pia":null,"intent":null,"intent_ci95":null,"pia_human":null,"pia_human_ci95":null,)"
      R"("penetration_max_mm":null,"seconds_per_trial":null,)"
      R"("physics_success":null,"outcomes":{"timeout":1}}]})");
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

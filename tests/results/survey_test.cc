#include "results/survey.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "results/error.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "results/summary.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::results::IngestSurvey;
using gd::results::MakeSurvey;
using gd::results::ParseRatingsCsv;
using gd::results::PlanSurvey;
using gd::results::ResultsError;
using gd::results::RunStore;
using gd::results::SurveyKey;
using gd::results::SurveyOptions;
using gd::results::SurveyPlan;
using gd::results::TrialRecord;
using gd::results::TrialStatus;
using gd::testing::ReadFile;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::ordered_json;

TrialRecord Trial(const std::string& id, const std::string& method, const std::string& object,
                  const std::string& task, TrialStatus status = TrialStatus::kSuccess) {
  TrialRecord r;
  r.trial_id = id;
  r.config_hash = "h1";
  r.benchmark = "dexgraspnet";
  r.split = "seen";
  r.hand = "shadow";
  r.method = method;
  r.variant = "full";
  r.object = object;
  r.task = task;
  r.status = status;
  r.outcome = status == TrialStatus::kError ? "exception" : "held";
  if (status != TrialStatus::kError) r.metrics = {{"success", 1}};
  return r;
}

// Method "gdsecret" on t1-t3, method "baseline_x" on t4, and t5 an error.
std::vector<TrialRecord> Trials() {
  return {Trial("t1", "gdsecret", "mug_03", "pour"), Trial("t2", "gdsecret", "knife", "cut"),
          Trial("t3", "gdsecret", "bottle", "open"), Trial("t4", "baseline_x", "mug_03", "pour"),
          Trial("t5", "baseline_x", "knife", "cut", TrialStatus::kError)};
}

fs::path MakeRun(const ScratchDir& root) {
  const fs::path dir = root.path() / "run";
  fs::create_directories(dir);
  RunStore store = RunStore::Open(dir / "results.sqlite");
  store.PutBatch(Trials());
  store.SetMeta("suite", "mini");
  // Two views for t1, one for t2, none for t3 and t4.
  for (const auto& [trial, camera] :
       {std::pair{"t1", "front"}, std::pair{"t1", "side"}, std::pair{"t2", "front"}}) {
    fs::create_directories(dir / "renders" / trial);
    cv::imwrite((dir / "renders" / trial / (std::string(camera) + ".png")).string(),
                cv::Mat(24, 32, CV_8UC3, cv::Scalar(40, 120, 200)));
  }
  return dir;
}

std::string ItemOf(const SurveyPlan& plan, const std::string& trial) {
  for (const auto& item : plan.items) {
    if (item.trial_id == trial) return item.item;
  }
  ADD_FAILURE() << "no item for " << trial;
  return "";
}

TEST(SurveyInstruction, FromDetailsElseFromObjectAndTask) {
  TrialRecord t = Trial("t1", "m", "mug_03", "pour");
  EXPECT_EQ(gd::results::SurveyInstruction(t), "Grasp the mug 03 to pour.");
  t.details_json = R"({"instruction": "Hand me the mug, handle first"})";
  EXPECT_EQ(gd::results::SurveyInstruction(t), "Hand me the mug, handle first");
  t = Trial("t1", "m", "knife", "");
  EXPECT_EQ(gd::results::SurveyInstruction(t), "Grasp the knife.");
  t = Trial("t1", "m", "002_hammer", "hammer");
  EXPECT_EQ(gd::results::SurveyInstruction(t), "Grasp the hammer to hammer.");
}

TEST(PlanSurvey, BlindedShuffledPerRaterAndDeterministic) {
  std::vector<TrialRecord> trials;
  for (int i = 0; i < 12; ++i) trials.push_back(Trial("trial" + std::to_string(i), "m", "o", "t"));
  trials.push_back(Trial("bad", "m", "o", "t", TrialStatus::kError));
  const SurveyPlan plan = PlanSurvey(trials, {}, {3, 0, 7});
  ASSERT_EQ(plan.items.size(), 12u);  // the error trial is no item
  std::set<std::string> ids;
  for (const auto& item : plan.items) {
    EXPECT_EQ(item.item.size(), 8u);
    EXPECT_THAT(item.item, Not(HasSubstr("trial")));
    ids.insert(item.item);
  }
  EXPECT_EQ(ids.size(), 12u);
  ASSERT_EQ(plan.raters, (std::vector<std::string>{"r1", "r2", "r3"}));
  for (const auto& rater : plan.raters) {
    std::vector<std::string> mine = plan.assignments.at(rater);
    std::sort(mine.begin(), mine.end());
    EXPECT_EQ(std::set<std::string>(mine.begin(), mine.end()), ids) << rater;
  }
  EXPECT_NE(plan.assignments.at("r1"), plan.assignments.at("r2"));
  EXPECT_EQ(PlanSurvey(trials, {}, {3, 0, 7}).assignments, plan.assignments);
  EXPECT_NE(PlanSurvey(trials, {}, {3, 0, 8}).items[0].item, plan.items[0].item);
}

TEST(PlanSurvey, PerRaterSamplesAreBalanced) {
  std::vector<TrialRecord> trials;
  for (int i = 0; i < 6; ++i) trials.push_back(Trial("t" + std::to_string(i), "m", "o", "t"));
  // 3 raters × 4 items over 6 items: each item twice.
  const SurveyPlan plan = PlanSurvey(trials, {}, {3, 4, 1});
  std::map<std::string, int> count;
  for (const auto& [rater, items] : plan.assignments) {
    EXPECT_EQ(items.size(), 4u);
    EXPECT_EQ(std::set<std::string>(items.begin(), items.end()).size(), 4u) << rater;
    for (const auto& item : items) ++count[item];
  }
  ASSERT_EQ(count.size(), 6u);
  for (const auto& [item, n] : count) EXPECT_EQ(n, 2) << item;
  EXPECT_THROW(PlanSurvey(trials, {}, {3, 7, 1}), ResultsError);
  EXPECT_THROW(PlanSurvey(trials, {}, {0, 0, 1}), ResultsError);
  EXPECT_THROW(PlanSurvey({Trial("x", "m", "o", "t", TrialStatus::kError)}, {}, {}), ResultsError);
}

TEST(MakeSurvey, WritesABlindedSelfContainedPage) {
  ScratchDir root("survey-make");
  const fs::path dir = MakeRun(root);
  const SurveyPlan plan = MakeSurvey(dir, {2, 0, 5});
  ASSERT_EQ(plan.items.size(), 4u);
  const std::string page = ReadFile(dir / "survey" / "index.html");
  // Nothing names a trial, method, hand, variant or camera ("t1" and the like
  // only as JSON strings, being short).
  for (const char* secret : {"gdsecret", "baseline_x", "shadow", "front", "side", "renders",
                             "key.json", "dexgraspnet"}) {
    EXPECT_THAT(page, Not(HasSubstr(secret))) << secret;
  }
  for (const char* secret : {"t1", "t2", "t3", "t4", "full"}) {
    EXPECT_THAT(page, Not(HasSubstr(std::string("\"") + secret + "\""))) << secret;
  }
  EXPECT_THAT(page, Not(HasSubstr("http")));  // no network
  EXPECT_THAT(page, HasSubstr("Grasp the mug 03 to pour."));
  EXPECT_THAT(page, HasSubstr("Strongly Disagree"));
  EXPECT_THAT(page, HasSubstr("Strongly Agree"));
  EXPECT_THAT(page, HasSubstr("no render"));
  const std::string t1 = ItemOf(plan, "t1");
  EXPECT_THAT(page, HasSubstr("images/" + t1 + "-2.png"));
  EXPECT_FALSE(cv::imread((dir / "survey" / "images" / (t1 + "-2.png")).string()).empty());

  const Json key = Json::parse(ReadFile(dir / "survey" / "key.json"));
  EXPECT_EQ(key["items"][t1]["trial_id"], "t1");
  EXPECT_EQ(key["items"][t1]["method"], "gdsecret");
  EXPECT_EQ(key["items"][t1]["views"], (Json{"renders/t1/front.png", "renders/t1/side.png"}));
  for (const auto& [item, entry] : key["items"].items()) EXPECT_NE(entry["trial_id"], "t5");

  const std::string csv = ReadFile(dir / "survey" / "template.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "rater,item,intent,part_correct");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 4);
  EXPECT_THAT(csv, HasSubstr("r2," + plan.assignments.at("r2")[0] + ",,\n"));

  // A second make would orphan ratings collected with the first key.
  EXPECT_THROW(MakeSurvey(dir, {2, 0, 6}), ResultsError);
  EXPECT_NO_THROW(MakeSurvey(dir, {2, 0, 6}, /*overwrite=*/true));
}

SurveyKey SmallKey() {
  SurveyKey key;
  key.item_trials = {{"aaaa0001", "t1"}, {"aaaa0002", "t2"}};
  key.assignments = {{"r1", {"aaaa0001", "aaaa0002"}}, {"r2", {"aaaa0001"}}};
  return key;
}

TEST(ParseRatingsCsv, EveryProblemNamesFileAndLine) {
  const auto parsed = ParseRatingsCsv(
      "rater,item,intent,part_correct\n"
      "r1,aaaa0001,6,yes\n"         // 2: out of range
      "r1,zzzz9999,3,yes\n"         // 3: unknown item
      "r1,aaaa0002,3,maybe\n"       // 4: bad part_correct
      "r3,aaaa0001,3,no\n"          // 5: unknown rater
      "r2,aaaa0002,3,no\n"          // 6: not r2's item
      "r1,aaaa0002,3\n"             // 7: a field short
      "r2,aaaa0001,x,no\n"          // 8: not an integer
      "r2,aaaa0001,,\n"             // 9: unanswered, skipped
      "r1,aaaa0002,\"4\",YES\r\n",  // 10: sound (quoted, CRLF, upper case)
      "ratings.csv", SmallKey());
  EXPECT_THAT(parsed.errors,
              ::testing::ElementsAre(
                  "ratings.csv:2: intent: expected an integer 1-5 (or empty), found '6'",
                  "ratings.csv:3: item: 'zzzz9999' is not an item of this survey (key.json)",
                  "ratings.csv:4: part_correct: expected yes or no (or empty), found 'maybe'",
                  "ratings.csv:5: rater: expected one of r1, r2 (key.json), found 'r3'",
                  "ratings.csv:6: item 'aaaa0002' was not given to rater r2",
                  "ratings.csv:7: expected 4 fields as in the header, found 3",
                  "ratings.csv:8: intent: expected an integer 1-5 (or empty), found 'x'"));
  ASSERT_EQ(parsed.ratings.size(), 1u);
  EXPECT_EQ(parsed.ratings[0].trial_id, "t2");
  EXPECT_EQ(parsed.ratings[0].intent, 4);
  EXPECT_EQ(parsed.ratings[0].part_correct, true);
  EXPECT_EQ(parsed.ratings[0].source, "ratings.csv:10");
}

TEST(ParseRatingsCsv, MissingColumnsAndEmptyFiles) {
  EXPECT_THAT(ParseRatingsCsv("rater,item,score\nr1,aaaa0001,3\n", "a.csv", SmallKey()).errors,
              ::testing::ElementsAre("a.csv:1: expected the columns rater, item, intent, "
                                     "part_correct; missing intent, part_correct (found: "
                                     "rater,item,score)"));
  EXPECT_THAT(ParseRatingsCsv("", "b.csv", SmallKey()).errors[0], HasSubstr("b.csv:1: "));
  // Columns in another order, and an extra one, are fine.
  const auto parsed = ParseRatingsCsv("part_correct,note,intent,item,rater\nno,hm,2,aaaa0001,r2\n",
                                      "c.csv", SmallKey());
  EXPECT_TRUE(parsed.errors.empty());
  ASSERT_EQ(parsed.ratings.size(), 1u);
  EXPECT_EQ(parsed.ratings[0].rater, "r2");
  // Saved by a spreadsheet: a UTF-8 byte-order mark before the header.
  const auto bom = ParseRatingsCsv(
      "\xEF\xBB\xBFrater,item,intent,part_correct\r\nr1,aaaa0001,4,yes\r\n", "d.csv", SmallKey());
  EXPECT_TRUE(bom.errors.empty()) << bom.errors.front();
  ASSERT_EQ(bom.ratings.size(), 1u);
  EXPECT_EQ(bom.ratings[0].rater, "r1");
}

// A key whose fields have the wrong JSON types is refused as a key, naming
// the file (found by ratings_fuzz: "schema": "1" escaped as a JSON type error).
TEST(ParseSurveyKey, WrongTypesAreRefusedNamingTheFile) {
  for (const char* text :
       {R"({"schema": "1", "items": {}, "raters": {}})",
        R"({"schema": 1, "items": {"i": {"trial_id": 3}}, "raters": {}})",
        R"({"schema": 1, "items": {}, "raters": {"r": ["nope"]}})", "[1]", "not json"}) {
    try {
      gd::results::ParseSurveyKey(text, "survey_key.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const ResultsError& e) {
      EXPECT_THAT(e.what(), ::testing::StartsWith("survey_key.json: not a survey key: ")) << text;
    }
  }
  EXPECT_EQ(
      gd::results::ParseSurveyKey(
          R"({"schema": 1, "items": {"i": {"trial_id": "t"}}, "raters": {"r": ["i"]}})", "k.json")
          .item_trials.at("i"),
      "t");
}

TEST(IngestSurvey, IntentMeansAndHumanPiaAsComputedByHand) {
  ScratchDir root("survey-ingest");
  const fs::path dir = MakeRun(root);
  const SurveyPlan plan = MakeSurvey(dir, {2, 0, 5});
  auto line = [&](const std::string& rater, const std::string& trial, const std::string& intent,
                  const std::string& part) {
    return rater + "," + ItemOf(plan, trial) + "," + intent + "," + part + "\n";
  };
  const std::string header = "rater,item,intent,part_correct\n";
  WriteFile(root.path() / "r1.csv", header + line("r1", "t1", "5", "yes") +
                                        line("r1", "t2", "2", "no") + line("r1", "t3", "4", "yes") +
                                        line("r1", "t4", "1", "no"));
  WriteFile(root.path() / "r2.csv", header + line("r2", "t1", "4", "yes") +
                                        line("r2", "t2", "3", "yes") + line("r2", "t3", "4", "") +
                                        line("r2", "t4", "1", "no"));
  const auto report = IngestSurvey(dir, {root.path() / "r1.csv", root.path() / "r2.csv"});
  EXPECT_EQ(report.ratings, 8);

  const Json summary = Json::parse(ReadFile(dir / "summary.json"));
  ASSERT_EQ(summary["rows"].size(), 2u);
  // Rows sorted by method: baseline_x (t4; t5 is an error), then gdsecret.
  const Json& baseline = summary["rows"][0];
  const Json& gd = summary["rows"][1];
  ASSERT_EQ(gd["method"], "gdsecret");
  // Per-trial means t1 (5+4)/2 = 4.5, t2 (2+3)/2 = 2.5, t3 4; their mean 11/3.
  // s² = (0.8333² + 1.1667² + 0.3333²)/2 = 1.083333, se = 0.600925, t(0.975, 2) =
  // 4.302653: 3.666667 ± 2.585569 = [1.081098, 6.252236], the top clamped to 5.
  EXPECT_DOUBLE_EQ(gd["intent"].get<double>(), 3.66667);
  EXPECT_NEAR(gd["intent_ci95"][0].get<double>(), 1.081098, 1e-5);
  EXPECT_DOUBLE_EQ(gd["intent_ci95"][1].get<double>(), 5.0);
  // part_correct: yes, yes, no, yes, yes (r2 left t3's empty): 4 of 5.
  EXPECT_DOUBLE_EQ(gd["pia_human"].get<double>(), 0.8);
  const auto [lo, hi] = gd::results::WilsonInterval95(4, 5);
  EXPECT_NEAR(gd["pia_human_ci95"][0].get<double>(), lo, 1e-6);
  EXPECT_NEAR(gd["pia_human_ci95"][1].get<double>(), hi, 1e-6);
  // One trial: a mean, no interval; two no's.
  EXPECT_EQ(baseline["intent"], 1.0);
  EXPECT_TRUE(baseline["intent_ci95"].is_null());
  EXPECT_EQ(baseline["pia_human"], 0.0);
  EXPECT_EQ(baseline["n_failed"], 1);

  // Alpha (ordinal) over the four items, as KrippendorffAlpha computes it.
  const double alpha = gd::results::KrippendorffAlpha({{5, 4}, {2, 3}, {4, 4}, {1, 1}},
                                                      gd::results::AlphaMetric::kOrdinal)
                           .alpha;
  EXPECT_NEAR(report.intent_alpha.alpha, alpha, 1e-12);
  EXPECT_NEAR(summary["intent_alpha"].get<double>(), alpha, 1e-6);
  EXPECT_GT(alpha, 0.5);

  // `gdbench report` (SummarizeRun) reads the ratings back, and the tables show them.
  EXPECT_EQ(gd::results::SummarizeRun(dir), summary);
  EXPECT_THAT(ReadFile(dir / "tables" / "summary.md"), HasSubstr("| 3.67 (1.08–5.00) |"));
  EXPECT_THAT(ReadFile(dir / "tables" / "summary.md"), HasSubstr("Human PIA"));

  // Ingesting r1's corrected sheet replaces r1's answers, nothing else.
  WriteFile(root.path() / "r1b.csv", header + line("r1", "t4", "3", "no"));
  IngestSurvey(dir, {root.path() / "r1b.csv"});
  EXPECT_EQ(gd::results::SummarizeRun(dir)["rows"][0]["intent"], 2.0);  // (3+1)/2

  // Merged runs keep their ratings.
  gd::results::MergeRuns({dir}, root.path() / "merged");
  EXPECT_EQ(gd::results::SummarizeRun(root.path() / "merged")["rows"],
            gd::results::SummarizeRun(dir)["rows"]);
}

TEST(IngestSurvey, RejectsDuplicatesAcrossFilesAndStoresNothing) {
  ScratchDir root("survey-dup");
  const fs::path dir = MakeRun(root);
  const SurveyPlan plan = MakeSurvey(dir, {1, 0, 5});
  const std::string row = "r1," + ItemOf(plan, "t1") + ",3,yes\n";
  WriteFile(root.path() / "a.csv", "rater,item,intent,part_correct\n" + row);
  WriteFile(root.path() / "b.csv", "rater,item,intent,part_correct\n\n" + row);
  try {
    IngestSurvey(dir, {root.path() / "a.csv", root.path() / "b.csv"});
    ADD_FAILURE() << "no error";
  } catch (const ResultsError& e) {
    EXPECT_THAT(e.what(), HasSubstr((root.path() / "b.csv").string() + ":3: rater r1 × item " +
                                    ItemOf(plan, "t1") + " again (first at " +
                                    (root.path() / "a.csv").string() + ":2)"));
  }
  EXPECT_TRUE(RunStore::Open(dir / "results.sqlite").LoadRatings().empty());
}

TEST(MeanInterval95, MatchesStudentsT) {
  // 1..5: mean 3, s = 1.581139, se = 0.707107, t(0.975, 4) = 2.776445.
  const auto [lo, hi] = gd::results::MeanInterval95({1, 2, 3, 4, 5});
  EXPECT_NEAR(lo, 1.036757, 1e-6);
  EXPECT_NEAR(hi, 4.963243, 1e-6);
  // 41 values alternating 0, 1 (and one more 0): past the table, t(0.975, 40) = 2.021075.
  std::vector<double> values;
  for (int i = 0; i < 41; ++i) values.push_back(i % 2);
  double mean = 20.0 / 41, ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  const double half = 2.021075 * std::sqrt(ss / 40 / 41);
  const auto [lo41, hi41] = gd::results::MeanInterval95(values);
  EXPECT_NEAR(lo41, mean - half, 1e-6);
  EXPECT_NEAR(hi41, mean + half, 1e-6);
  EXPECT_TRUE(std::isnan(gd::results::MeanInterval95({3}).first));
}

}  // namespace

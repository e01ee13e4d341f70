// `gdbench survey make` and `survey ingest` through the real command line, and
// the page itself in Debian's headless Chromium (tests/harness/browser).

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "results/agreement.h"
#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::results::RunStore;
using gd::results::TrialRecord;
using gd::results::TrialStatus;
using gd::testing::ReadFile;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;
using ::testing::HasSubstr;
using Json = nlohmann::json;

constexpr char kChromium[] = "/usr/bin/chromium";

struct Trial {
  const char* id;
  const char* method;
  const char* object;
  const char* task;
  int intent_r1, intent_r2;  // the fixed answers the browser clicks
  const char* part_r1;
  const char* part_r2;
};

// Two methods; the means by hand: graspdreamer (t1, t2, t3): per-trial means
// 4.5, 2.5, 4.0, their mean 3.666667; parallel-jaw (t4, t5): 1.5, 3.0, mean 2.25.
constexpr Trial kTrials[] = {
    {"t1", "graspdreamer", "mug", "pour", 5, 4, "yes", "yes"},
    {"t2", "graspdreamer", "knife", "cut", 2, 3, "no", "yes"},
    {"t3", "graspdreamer", "bottle", "open", 4, 4, "yes", "yes"},
    {"t4", "parallel-jaw", "mug", "pour", 1, 2, "no", "no"},
    {"t5", "parallel-jaw", "knife", "cut", 3, 3, "yes", "no"},
};

// A run folder with the trials above (and an error trial that is no item),
// and a rendered-looking view or two per trial: a grey table, a coloured object
// and a dark "hand" box, so the screenshot shows images, not blanks.
fs::path MakeRun(const ScratchDir& root) {
  const fs::path dir = root.path() / "run";
  fs::create_directories(dir);
  RunStore store = RunStore::Open(dir / "results.sqlite");
  std::vector<TrialRecord> records;
  int k = 0;
  for (const Trial& t : kTrials) {
    TrialRecord r;
    r.trial_id = t.id;
    r.config_hash = "survey-test";
    r.benchmark = "dexgraspnet";
    r.split = "seen";
    r.hand = "shadow";
    r.method = t.method;
    r.variant = "full";
    r.object = t.object;
    r.task = t.task;
    r.status = TrialStatus::kSuccess;
    r.metrics = {{"success", 1}};
    records.push_back(r);
    for (const char* camera : {"front", "top"}) {
      if (k == 4 && std::string(camera) == "top") continue;  // t5: one view
      cv::Mat image(180, 240, CV_8UC3, cv::Scalar(225, 225, 225));
      cv::rectangle(image, {0, 130}, {240, 180}, cv::Scalar(150, 160, 170), cv::FILLED);
      cv::circle(image, {120 + (camera[0] == 't' ? 20 : 0), 100}, 35,
                 cv::Scalar(60 + 40 * k, 140, 220 - 30 * k), cv::FILLED);
      cv::rectangle(image, {140, 50}, {200, 90}, cv::Scalar(60, 60, 60), cv::FILLED);
      fs::create_directories(dir / "renders" / t.id);
      cv::imwrite((dir / "renders" / t.id / (std::string(camera) + ".png")).string(), image);
    }
    ++k;
  }
  TrialRecord error = records[0];
  error.trial_id = "t9";
  error.status = TrialStatus::kError;
  error.metrics.clear();
  records.push_back(error);
  store.PutBatch(records);
  return dir;
}

int Shell(const std::string& command, const fs::path& out, const fs::path& err) {
  const std::string line = fmt::format("{} > '{}' 2> '{}'", command, out.string(), err.string());
  const int status = std::system(line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SurveyCli, BadRatingsExitTwoNamingFileAndLine) {
  ScratchDir root("survey-cli");
  const fs::path dir = MakeRun(root);
  const fs::path out = root.path() / "out.txt", err = root.path() / "err.txt";
  ASSERT_EQ(Shell(fmt::format("'{}' survey make '{}' --raters 2 --per-rater 3 --seed 4", GD_GDBENCH,
                              dir.string()),
                  out, err),
            0)
      << ReadFile(err);
  EXPECT_THAT(ReadFile(out), HasSubstr("5 items, 2 raters × 3 items"));
  const Json key = Json::parse(ReadFile(dir / "survey" / "key.json"));
  const std::string item = key["raters"]["r1"][0];
  WriteFile(root.path() / "bad.csv",
            "rater,item,intent,part_correct\nr1," + item + ",9,yes\nr1,nosuchitem,3,no\n");
  WriteFile(root.path() / "short.csv", "rater,item,intent\n");
  EXPECT_EQ(
      Shell(fmt::format("'{}' survey ingest '{}' '{}' '{}'", GD_GDBENCH, dir.string(),
                        (root.path() / "bad.csv").string(), (root.path() / "short.csv").string()),
            out, err),
      2);
  const std::string log = ReadFile(err);
  EXPECT_THAT(log, HasSubstr("3 problems, nothing stored"));
  EXPECT_THAT(log, HasSubstr("bad.csv:2: intent: expected an integer 1-5 (or empty), found '9'"));
  EXPECT_THAT(log, HasSubstr("bad.csv:3: item: 'nosuchitem' is not an item"));
  EXPECT_THAT(log, HasSubstr("short.csv:1: expected the columns rater, item, intent, "
                             "part_correct; missing part_correct"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  // A second make without --force would orphan the key.
  EXPECT_EQ(Shell(fmt::format("'{}' survey make '{}'", GD_GDBENCH, dir.string()), out, err), 2);
  EXPECT_THAT(ReadFile(err), HasSubstr("--force"));
}

// The whole loop: make, rate in the browser, download, ingest, summary.
TEST(SurveyBrowser, RatingsClickedInChromiumReachTheSummary) {
  if (!fs::exists(kChromium)) {
    const std::string why =
        fmt::format("{} is absent: scripts/setup.sh installs Debian's chromium", kChromium);
    if (std::getenv("CI") != nullptr) FAIL() << why;
    GTEST_SKIP() << why;
  }
  const fs::path browser_dir = fs::path(GD_SOURCE_DIR) / "tests/harness/browser";
  ASSERT_TRUE(fs::exists(browser_dir / "node_modules/playwright-core/package.json"))
      << "playwright-core is not installed: the build runs `npm ci --prefix "
      << browser_dir.string()
      << "` (cmake/NpmCi.cmake); run it by hand when the build had no network";

  ScratchDir root("survey-browser");
  const fs::path dir = MakeRun(root);
  const fs::path out = root.path() / "out.txt", err = root.path() / "err.txt";
  ASSERT_EQ(
      Shell(fmt::format("'{}' survey make '{}' --raters 2 --seed 11", GD_GDBENCH, dir.string()),
            out, err),
      0)
      << ReadFile(err);

  // The fixed answers, by item, from the key the raters never see.
  const Json key = Json::parse(ReadFile(dir / "survey" / "key.json"));
  Json answers = {{"r1", Json::object()}, {"r2", Json::object()}};
  std::vector<std::vector<double>> units;
  for (const Trial& t : kTrials) {
    std::string item;
    for (const auto& [id, entry] : key["items"].items()) {
      if (entry["trial_id"] == t.id) item = id;
    }
    ASSERT_FALSE(item.empty()) << t.id;
    answers["r1"][item] = {{"intent", t.intent_r1}, {"part", t.part_r1}};
    answers["r2"][item] = {{"intent", t.intent_r2}, {"part", t.part_r2}};
    units.push_back({double(t.intent_r1), double(t.intent_r2)});
  }
  WriteFile(root.path() / "answers.json", answers.dump());

  const char* keep = std::getenv("GD_SURVEY_SCREENSHOT");
  const fs::path screenshot = keep ? fs::path(keep) : root.path() / "survey.png";
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(
      Shell(fmt::format("node '{}' '{}' '{}' '{}' '{}'", (browser_dir / "survey_test.mjs").string(),
                        (dir / "survey" / "index.html").string(),
                        (root.path() / "answers.json").string(), root.path().string(),
                        screenshot.string()),
            out, err),
      0)
      << ReadFile(out) << ReadFile(err);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << ReadFile(out) << fmt::format("browser step: {:.1f} s\n", seconds);
  EXPECT_THAT(ReadFile(out), HasSubstr("r1: 5 / 5 answered"));
  EXPECT_FALSE(cv::imread(screenshot.string()).empty());

  // The downloaded sheets are in the template's columns.
  const std::string r1 = ReadFile(root.path() / "ratings-r1.csv");
  EXPECT_EQ(r1.substr(0, r1.find('\n')), "rater,item,intent,part_correct");

  ASSERT_EQ(Shell(fmt::format("'{}' survey ingest '{}' '{}' '{}'", GD_GDBENCH, dir.string(),
                              (root.path() / "ratings-r1.csv").string(),
                              (root.path() / "ratings-r2.csv").string()),
                  out, err),
            0)
      << ReadFile(err);
  const double alpha =
      gd::results::KrippendorffAlpha(units, gd::results::AlphaMetric::kOrdinal).alpha;
  EXPECT_THAT(ReadFile(out),
              HasSubstr(fmt::format("intent: Krippendorff's alpha (ordinal) {:.3f} over 5 items, "
                                    "10 answers",
                                    alpha)));

  const Json summary = Json::parse(ReadFile(dir / "summary.json"));
  std::map<std::string, Json> rows;
  for (const Json& row : summary["rows"]) rows[row["method"]] = row;
  EXPECT_NEAR(rows["graspdreamer"]["intent"].get<double>(), (4.5 + 2.5 + 4.0) / 3, 1e-5);
  EXPECT_NEAR(rows["parallel-jaw"]["intent"].get<double>(), (1.5 + 3.0) / 2, 1e-5);
  // part_correct yes: 5 of 6 and 1 of 4.
  EXPECT_NEAR(rows["graspdreamer"]["pia_human"].get<double>(), 5.0 / 6, 1e-5);
  EXPECT_NEAR(rows["parallel-jaw"]["pia_human"].get<double>(), 0.25, 1e-5);
  EXPECT_NEAR(summary["intent_alpha"].get<double>(), alpha, 1e-5);

  // `gdbench report` keeps the ratings.
  ASSERT_EQ(Shell(fmt::format("'{}' report '{}' --format csv", GD_GDBENCH, dir.string()), out, err),
            0);
  EXPECT_THAT(ReadFile(out), HasSubstr(",3.66667,"));
}

}  // namespace

#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results/agreement.h"
#include "results/rating.h"
#include "results/trial_record.h"

namespace gd::results {

// The human Intent / part survey of a run (design: "survey sheets").
//
// `survey make` writes DIR/survey/:
//   index.html    one self-contained page (inline CSS and JS, no network; works
//                 from file://). A rater picks their id, sees their items in
//                 their own shuffled order, rates each, and downloads a CSV.
//   images/       the items' views, copied from DIR/renders/<trial_id>/*.png
//                 and renamed <item>-<k>.png, so that no path names the trial.
//   template.csv  rater,item,intent,part_correct: one empty line per assignment.
//   key.json      item -> trial (and its method, hand, variant, ...), and each
//                 rater's items. Not linked from the page: hand the raters
//                 index.html and images/ only.
// Blinding: an item id is a random 8-hex-digit name drawn from the seed, not
// derived from the trial id; method, variant, hand and run names appear only
// in key.json. Items are the trials that did not end in an error.
//
// `survey ingest` reads the raters' CSVs against key.json and stores the
// ratings in the run store (RunStore::PutRatings); Summarize turns them into
// intent, intent_ci95, pia_human, pia_human_ci95 and the alphas.

inline constexpr char kSurveyFolder[] = "survey";

struct SurveyOptions {
  int raters = 1;
  // Items per rater; 0 for every item. Fewer than all are dealt out balanced:
  // the items in one shuffled cycle, rater r taking the next M, so each item
  // is rated by ⌊KM/N⌋ or ⌈KM/N⌉ raters and raters overlap (for alpha).
  int per_rater = 0;
  uint64_t seed = 0;
};

struct SurveyItem {
  std::string item;      // the blinded id
  std::string trial_id;  // only ever written to key.json
  std::string instruction;
  // Views: files relative to the run folder (renders/<trial_id>/<camera>.png),
  // and their names under survey/ (images/<item>-<k>.png), in camera-name order.
  std::vector<std::string> sources, images;
};

struct SurveyPlan {
  std::vector<SurveyItem> items;                                // ordered by item id
  std::vector<std::string> raters;                              // r1, r2, ...
  std::map<std::string, std::vector<std::string>> assignments;  // rater -> items, shown order
};

// The instruction shown for a trial: details_json's "instruction" when it has
// one, else made from its object and task ("Grasp the mug to pour.", with
// '_' and '-' read as spaces and a leading number dropped: "002_hammer" is
// "hammer").
std::string SurveyInstruction(const TrialRecord& trial);

// Plans the survey of `trials` (the error ones left out); `views` maps a trial
// id to its view files relative to the run folder (a trial absent or with
// none shows a "no render" placeholder). Throws ResultsError for fewer than
// one rater, a negative per_rater or one above the number of items, or no items.
SurveyPlan PlanSurvey(const std::vector<TrialRecord>& trials,
                      const std::map<std::string, std::vector<std::string>>& views,
                      const SurveyOptions& options);

std::string SurveyPageHtml(const SurveyPlan& plan);
std::string SurveyTemplateCsv(const SurveyPlan& plan);
// {"schema": 1, "seed", "raters": {rater: [item, ...]}, "items": {item:
// {"trial_id", "benchmark", "split", "hand", "method", "variant", "demos",
// "object", "task", "instruction"}}}
nlohmann::ordered_json SurveyKeyJson(const SurveyPlan& plan, const std::vector<TrialRecord>& trials,
                                     const SurveyOptions& options);

// Writes DIR/survey/ for the trials of DIR/results.sqlite. Throws ResultsError
// when DIR has no store, or DIR/survey/key.json exists and !overwrite (its
// ratings would no longer match a new key).
SurveyPlan MakeSurvey(const std::filesystem::path& dir, const SurveyOptions& options,
                      bool overwrite = false);

// What ingest needs of key.json.
struct SurveyKey {
  std::map<std::string, std::string> item_trials;  // item -> trial id
  std::map<std::string, std::vector<std::string>> assignments;
};
// Throws ResultsError naming `path` when the text is not a survey key.
SurveyKey ParseSurveyKey(const std::string& text, const std::string& path);

// The ratings of one CSV (header with the columns rater, item, intent,
// part_correct in any order, other columns ignored; intent 1-5, part_correct
// yes/no, either may be empty for "not answered"; a line with both empty is
// skipped). Every problem becomes one entry of `errors`, "FILE:LINE: what was
// expected, what was found"; lines with problems give no rating.
struct ParsedRatings {
  std::vector<Rating> ratings;
  std::vector<std::string> errors;
};
ParsedRatings ParseRatingsCsv(const std::string& text, const std::string& file,
                              const SurveyKey& key);

struct IngestReport {
  int ratings = 0;  // stored by this ingest
  int files = 0;
  AlphaResult intent_alpha;  // ordinal, over every stored rating
  AlphaResult part_alpha;    // nominal
  nlohmann::ordered_json summary;
};

// Checks every file (also for a rater × item given twice across them), and
// only when all are sound stores their ratings in DIR/results.sqlite and
// rewrites DIR/summary.json and DIR/tables/. Throws ResultsError listing
// every problem, one per line, otherwise (nothing stored).
IngestReport IngestSurvey(const std::filesystem::path& dir,
                          const std::vector<std::filesystem::path>& files);

}  // namespace gd::results

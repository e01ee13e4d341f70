// The Intent survey's returns (first byte picks): a rater's ratings CSV
// against a fixed key, or the survey key itself.
#include "fuzz/fuzz_support.h"
#include "results/error.h"
#include "results/survey.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(gd::fuzz::Bytes(data + 1, size - 1));
  if (data[0] % 2) {
    gd::fuzz::Expecting<gd::results::ResultsError>(
        [&] { gd::results::ParseSurveyKey(text, "survey_key.json"); });
    return 0;
  }
  gd::results::SurveyKey key;
  key.item_trials = {{"item-001", "trial-a"}, {"item-002", "trial-b"}};
  key.assignments = {{"rater-1", {"item-001", "item-002"}}, {"rater-2", {"item-002"}}};
  gd::fuzz::Expecting<gd::results::ResultsError>(
      [&] { gd::results::ParseRatingsCsv(text, "ratings.csv", key); });
  return 0;
}

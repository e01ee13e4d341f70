#pragma once

#include <optional>
#include <string>

namespace gd::results {

// One rater's answers for one survey item (see results/survey.h), as stored
// in the run's `ratings` table. An unanswered question is absent.
struct Rating {
  std::string rater;
  std::string item;                  // the blinded item id shown to the rater
  std::string trial_id;              // the trial behind it, from the survey's key.json
  std::optional<int> intent;         // 1 (strongly disagree) .. 5 (strongly agree)
  std::optional<bool> part_correct;  // "is the grasp on the right part?"
  std::string source;                // "FILE:LINE" it was read from

  bool operator==(const Rating&) const = default;
};

}  // namespace gd::results

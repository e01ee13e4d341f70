#include "results/trial_record.h"

#include "results/error.h"

namespace gd::results {

std::string ToString(TrialStatus status) {
  switch (status) {
    case TrialStatus::kSuccess:
      return "success";
    case TrialStatus::kFailed:
      return "failed";
    case TrialStatus::kError:
      return "error";
  }
  throw ResultsError("TrialStatus " + std::to_string(static_cast<int>(status)) + " has no name");
}

TrialStatus ParseTrialStatus(std::string_view text) {
  if (text == "success") return TrialStatus::kSuccess;
  if (text == "failed") return TrialStatus::kFailed;
  if (text == "error") return TrialStatus::kError;
  throw ResultsError("trial status '" + std::string(text) +
                     "' is not one of success, failed, error");
}

}  // namespace gd::results

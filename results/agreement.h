#pragma once

#include <string>
#include <vector>

#include "results/rating.h"

namespace gd::results {

// Krippendorff's difference functions δ² (Krippendorff 2011, "Computing
// Krippendorff's Alpha-Reliability", section C): nominal (0 if equal, else 1),
// ordinal (from the marginal counts of the ranks between two values, so only
// the values' order matters, not their spacing), interval ((c − k)²).
enum class AlphaMetric { kNominal, kOrdinal, kInterval };

std::string ToString(AlphaMetric metric);

struct AlphaResult {
  // NaN when undefined: no unit has two values, or every value is the same
  // (no expected disagreement to compare with).
  double alpha = 0;
  int pairable_units = 0;            // units with at least two values
  int pairable_values = 0;           // n.., the values in those units
  double observed_disagreement = 0;  // D_o
  double expected_disagreement = 0;  // D_e
};

// Krippendorff's alpha = 1 − D_o / D_e over the coincidence matrix of the
// values. `units[u]` holds the values the coders gave unit u, missing ones
// left out (so any number of coders, each free to skip units); units with
// fewer than two values are not pairable and do not count.
AlphaResult KrippendorffAlpha(const std::vector<std::vector<double>>& units, AlphaMetric metric);

// The agreement of a survey's raters: units are the rated trials (one per
// item), values the answers. Intent: ordinal (a 1-5 Likert scale has an order
// but no known spacing); part_correct: nominal (yes/no).
AlphaResult IntentAgreement(const std::vector<Rating>& ratings);
AlphaResult PartAgreement(const std::vector<Rating>& ratings);

}  // namespace gd::results

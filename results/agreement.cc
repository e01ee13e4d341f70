#include "results/agreement.h"

#include <cmath>
#include <limits>
#include <map>

#include "results/error.h"

namespace gd::results {

std::string ToString(AlphaMetric metric) {
  switch (metric) {
    case AlphaMetric::kNominal:
      return "nominal";
    case AlphaMetric::kOrdinal:
      return "ordinal";
    case AlphaMetric::kInterval:
      return "interval";
  }
  throw ResultsError("AlphaMetric " + std::to_string(static_cast<int>(metric)) + " has no name");
}

AlphaResult KrippendorffAlpha(const std::vector<std::vector<double>>& units, AlphaMetric metric) {
  // The distinct values, in order: the rows and columns of the coincidence matrix.
  std::map<double, int> index;
  for (const std::vector<double>& unit : units) {
    if (unit.size() < 2) continue;
    for (double v : unit) {
      if (!std::isfinite(v))
        throw ResultsError("Krippendorff's alpha of a value that is not finite");
      index.emplace(v, 0);
    }
  }
  std::vector<double> values;
  for (auto& [value, i] : index) {
    i = static_cast<int>(values.size());
    values.push_back(value);
  }
  const size_t m = values.size();

  // o_ck = Σ_u (number of c-k pairs of values in u) / (m_u − 1), ordered pairs
  // of different coders, so the matrix is symmetric and sums to n...
  AlphaResult result;
  std::vector<std::vector<double>> o(m, std::vector<double>(m, 0.0));
  for (const std::vector<double>& unit : units) {
    if (unit.size() < 2) continue;
    ++result.pairable_units;
    result.pairable_values += static_cast<int>(unit.size());
    const double weight = 1.0 / static_cast<double>(unit.size() - 1);
    for (size_t a = 0; a < unit.size(); ++a) {
      for (size_t b = 0; b < unit.size(); ++b) {
        if (a != b) o[index[unit[a]]][index[unit[b]]] += weight;
      }
    }
  }
  std::vector<double> n_c(m, 0.0);
  for (size_t c = 0; c < m; ++c) {
    for (size_t k = 0; k < m; ++k) n_c[c] += o[c][k];
  }
  const double n = result.pairable_values;

  auto delta2 = [&](size_t c, size_t k) -> double {
    switch (metric) {
      case AlphaMetric::kNominal:
        return c == k ? 0.0 : 1.0;
      case AlphaMetric::kOrdinal: {
        // (Σ_{g=c..k} n_g − (n_c + n_k) / 2)²
        const size_t lo = std::min(c, k), hi = std::max(c, k);
        double sum = 0;
        for (size_t g = lo; g <= hi; ++g) sum += n_c[g];
        const double d = sum - (n_c[c] + n_c[k]) / 2;
        return d * d;
      }
      case AlphaMetric::kInterval:
        return (values[c] - values[k]) * (values[c] - values[k]);
    }
    return 0.0;
  };

  double observed = 0, expected = 0;
  for (size_t c = 0; c < m; ++c) {
    for (size_t k = 0; k < m; ++k) {
      const double d = delta2(c, k);
      observed += o[c][k] * d;
      expected += n_c[c] * n_c[k] * d;
    }
  }
  if (n < 2 || expected == 0) {
    result.alpha = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  result.observed_disagreement = observed / n;
  result.expected_disagreement = expected / (n * (n - 1));
  result.alpha = 1 - (n - 1) * observed / expected;
  return result;
}

namespace {

template <typename Field>
AlphaResult RatingsAlpha(const std::vector<Rating>& ratings, AlphaMetric metric, Field field) {
  std::map<std::string, std::vector<double>> by_trial;
  for (const Rating& r : ratings) {
    if (const auto& v = r.*field) by_trial[r.trial_id].push_back(static_cast<double>(*v));
  }
  std::vector<std::vector<double>> units;
  for (auto& [trial, values] : by_trial) units.push_back(std::move(values));
  return KrippendorffAlpha(units, metric);
}

}  // namespace

AlphaResult IntentAgreement(const std::vector<Rating>& ratings) {
  return RatingsAlpha(ratings, AlphaMetric::kOrdinal, &Rating::intent);
}

AlphaResult PartAgreement(const std::vector<Rating>& ratings) {
  return RatingsAlpha(ratings, AlphaMetric::kNominal, &Rating::part_correct);
}

}  // namespace gd::results
